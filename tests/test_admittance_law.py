"""The discrete admittance law against python-control's simulation of the continuous eq. (2)."""

from __future__ import annotations

import control
import numpy as np
import pytest

from bench.controllers.admittance_law import AdmittanceLaw, soft_deadband

DT = 0.01


def law(m: float, d: float, k: float, lower: float = -10.0, upper: float = 10.0, vmax: float = 100.0):
    return AdmittanceLaw(
        inertia=m,
        damping=d,
        stiffness=k,
        dt_s=DT,
        lower_rad=np.array([lower]),
        upper_rad=np.array([upper]),
        velocity_limit_rad_s=np.array([vmax]),
    )


@pytest.mark.parametrize(("m", "d", "k"), [(0.5, 60.0, 0.0), (1.0, 4.0, 20.0), (0.2, 1.0, 50.0)])
def test_discrete_law_matches_continuous_simulation(m, d, k):
    rng = np.random.default_rng(3)
    tau = np.repeat(rng.uniform(-5, 5, 30), 10)  # piecewise-constant torque, held for 10 periods each
    discrete = law(m, d, k)
    discrete.reset(np.zeros(1))
    e_discrete = np.array([discrete.step(np.array([u]))[0] for u in tau])
    # python-control: continuous M e'' + D e' + K e = tau, input held (ZOH) over each period.
    system = control.tf([1.0], [m, d, k])
    fine = 100
    t_fine = np.arange(len(tau) * fine + 1) * (DT / fine)
    u_fine = np.append(np.repeat(tau, fine), tau[-1])
    response = control.forced_response(system, T=t_fine, U=u_fine)
    e_continuous = response.outputs[fine::fine]  # state at the end of each period
    peak = np.max(np.abs(e_continuous))
    assert np.max(np.abs(e_discrete - e_continuous)) <= 0.01 * peak


def test_clamped_at_a_limit_without_wind_up():
    discrete = law(0.5, 10.0, 0.0, lower=-0.1, upper=0.1)
    discrete.reset(np.zeros(1))
    for _ in range(200):
        ref = discrete.step(np.array([5.0]))
    assert ref[0] == pytest.approx(0.1)
    # Reversing the torque moves back inside at once: no stored excursion beyond the limit to unwind.
    ref_back = discrete.step(np.array([-5.0]))
    assert ref_back[0] < 0.1


def test_velocity_is_limited():
    discrete = law(0.01, 0.1, 0.0, vmax=0.5)
    discrete.reset(np.zeros(1))
    refs = [discrete.step(np.array([10.0]))[0] for _ in range(50)]
    assert np.max(np.diff(refs)) <= 0.5 * DT + 1e-9


def test_soft_deadband_is_continuous_and_zero_inside():
    tau = np.array([-5.0, -3.3, -1.0, 0.0, 2.0, 3.3, 3.31, 5.0])
    np.testing.assert_allclose(soft_deadband(tau, 3.3), [-1.7, 0.0, 0.0, 0.0, 0.0, 0.0, 0.01, 1.7], atol=1e-12)


def test_a_torque_per_joint_or_an_error():
    discrete = law(0.5, 10.0, 0.0)
    discrete.reset(np.zeros(1))
    with pytest.raises(ValueError, match="2 torques for 1 joints"):
        discrete.step(np.array([1.0, 2.0]))
