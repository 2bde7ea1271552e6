"""Metrics on hand-built traces with exact expected values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bench.scoring.push import (
    PushWindow,
    Thresholds,
    apparent_damping_ns_m,
    estimate_metrics,
    estimate_quality,
    false_motion_deg,
    overpowering,
    push_metrics,
)
from bench.sim.trace import Trace
from bench.sim.trace import push_trace_columns as trace_columns

DT = 0.01


def make_trace(n: int) -> Trace:
    trace = Trace.allocate(trace_columns(2, 1, ()), n)
    trace.columns["t"][:] = np.arange(n) * DT
    for name in (
        "q1",
        "q2",
        "qd1",
        "qd2",
        "f0x",
        "f0y",
        "f0z",
        "tau1_true",
        "tau2_true",
        "tau1_true_push0",
        "tau2_true_push0",
    ):
        trace.columns[name][:] = 0.0
    return trace


def test_onset_is_the_first_sample_at_half_a_newton():
    """A force rising 0.125 N a sample from sample 50: 0.5 N is first reached at sample 54 (exact in binary)."""
    trace = make_trace(200)
    window = (trace.t >= 0.5 - 1e-9) & (trace.t < 1.5 - 1e-9)
    trace.columns["f0y"][:] = np.where(window, (np.arange(200) - 50) * 0.125, 0.0)
    assert push_metrics(trace, PushWindow(0, 0.5, 1.0))["onset_time_s"] == pytest.approx(0.54)


def test_onset_response_delay_and_deadbands_are_read_at_samples():
    trace = make_trace(300)
    c = trace.columns
    window = (trace.t >= 0.5 - 1e-9) & (trace.t < 2.0 - 1e-9)
    # Force along +y ramps 1 N per sample from the push start (sample 50).
    ramp = np.where(window, (np.arange(300) - 50) * 1.0, 0.0)
    c["f0y"][:] = ramp
    c["tau1_true_push0"][:] = 0.4 * ramp
    c["tau1_true"][:] = 0.4 * ramp
    # Contact point moves along +y from sample 80 on; joint 1 moves 0.1 deg per sample from sample 81.
    c["p0x"][window], c["p0y"][window], c["p0z"][window] = 0.4, 0.0, 0.3
    c["p0y"][window] += np.where(np.arange(300) >= 80, 0.001 * (np.arange(300) - 80), 0.0)[window]
    c["q1"][:] = np.deg2rad(np.maximum(0, np.arange(300) - 80) * 0.1)
    m = push_metrics(trace, PushWindow(0, 0.5, 1.5))
    # First sample with force >= 0.5 N is sample 51 (1 N); moved >= 0.5 deg first at sample 85.
    assert m["onset_time_s"] == pytest.approx(0.51)
    assert m["response_time_s"] == pytest.approx(0.85)
    assert m["delay_s"] == pytest.approx(0.34)
    assert m["deadband_force_n"] == pytest.approx(35.0)
    assert m["deadband_torque_nm"] == pytest.approx(14.0)
    assert m["responded"] is True
    assert m["confounded"] is False
    assert m["direction_cosine"] == pytest.approx(1.0)
    assert m["direction_correct"] is True
    # Displacement from onset (sample 51) to the last push sample (199): 0.001 * (199 - 80).
    assert m["peak_displacement_m"] == pytest.approx(0.119)


def test_no_response_gives_nulls_and_false():
    trace = make_trace(300)
    window = (trace.t >= 0.5 - 1e-9) & (trace.t < 1.0 - 1e-9)
    trace.columns["f0z"][window] = 10.0
    trace.columns["p0x"][window] = 0.4
    trace.columns["p0y"][window] = 0.0
    trace.columns["p0z"][window] = 0.3
    m = push_metrics(trace, PushWindow(0, 0.5, 0.5))
    assert m["onset_time_s"] == pytest.approx(0.5)
    assert m["responded"] is False
    assert m["delay_s"] is None and m["deadband_force_n"] is None and m["direction_cosine"] is None
    assert m["peak_displacement_m"] == 0.0


def test_response_after_push_end_plus_grace_is_not_counted():
    trace = make_trace(300)
    window = (trace.t >= 0.5 - 1e-9) & (trace.t < 1.0 - 1e-9)
    trace.columns["f0z"][window] = 10.0
    trace.columns["q2"][:] = np.where(np.arange(300) >= 201, np.deg2rad(1.0), 0.0)  # moves at t = 2.01 s
    assert push_metrics(trace, PushWindow(0, 0.5, 0.5))["responded"] is False
    trace.columns["q2"][:] = np.where(np.arange(300) >= 199, np.deg2rad(1.0), 0.0)  # at 1.99 s < 1.0 + 1.0
    assert push_metrics(trace, PushWindow(0, 0.5, 0.5))["response_time_s"] == pytest.approx(1.99)


def test_confounded_when_moving_at_onset_and_wrong_direction():
    trace = make_trace(200)
    window = (trace.t >= 0.5 - 1e-9) & (trace.t < 1.5 - 1e-9)
    trace.columns["f0y"][window] = 5.0
    trace.columns["qd1"][:] = np.deg2rad(2.0)  # 2 deg/s > 1 deg/s
    trace.columns["q1"][:] = np.deg2rad(2.0) * trace.t
    trace.columns["p0x"][window] = 0.4
    trace.columns["p0z"][window] = 0.3
    trace.columns["p0y"][window] = -0.01 * (trace.t[window] - 0.5)  # moves against the force
    m = push_metrics(trace, PushWindow(0, 0.5, 1.0))
    assert m["confounded"] is True
    assert m["direction_cosine"] == pytest.approx(-1.0)
    assert m["direction_correct"] is False


def test_estimate_direction_accuracy_confusion_and_rms():
    trace = make_trace(7)
    c = trace.columns
    # tau_true classes: left, left, up, (tie: skipped), (too small: skipped), down, down
    c["tau1_true"][:] = [2.0, 3.0, 0.1, 1.0, 0.1, 0.0, 0.0]
    c["tau2_true"][:] = [0.0, 0.5, 2.0, 0.95, 0.0, -1.0, -2.0]
    c["tau1_est"][:] = [1.0, -3.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    c["tau2_est"][:] = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.5]
    m = estimate_metrics(trace, 0, 6)
    # Counted: samples 0, 1, 2, 5, 6. Correct: 0 (left), 2 (up), 6 (down). Wrong: 1 (right), 5 (none).
    assert m["estimate_direction_accuracy"] == pytest.approx(0.6)
    assert m["estimate_confusion"]["left"] == {"up": 0, "down": 0, "left": 1, "right": 1, "none": 0}
    assert m["estimate_confusion"]["up"]["up"] == 1
    assert m["estimate_confusion"]["down"]["none"] == 1 and m["estimate_confusion"]["down"]["down"] == 1
    errors = [1.0, math.hypot(6.0, 0.5), math.hypot(0.1, 1.0), 1.0, 0.5]
    assert m["torque_error_rms_nm"] == pytest.approx(math.sqrt(np.mean(np.square(errors))))


def test_estimate_metrics_null_without_estimate_or_counted_samples():
    trace = make_trace(5)
    trace.columns["tau1_true"][:] = 3.0
    assert estimate_metrics(trace, 0, 4)["estimate_direction_accuracy"] is None  # tau_est all nan
    trace.columns["tau1_est"][:] = 1.0
    trace.columns["tau2_est"][:] = 0.0
    trace.columns["tau1_true"][:] = 0.1  # below 0.2 N m everywhere
    assert estimate_metrics(trace, 0, 4)["estimate_direction_accuracy"] is None


def test_false_motion_before_first_push_and_whole_run_when_idle():
    trace = make_trace(100)
    trace.columns["q1"][:] = np.deg2rad(np.linspace(0.0, 0.99, 100))
    trace.columns["q2"][:] = 0.0
    assert false_motion_deg(trace, 0.5) == pytest.approx(0.49)  # samples before t = 0.5 s (index 49)
    assert false_motion_deg(trace, None) == pytest.approx(0.99)


def test_false_motion_is_measured_from_the_pose_at_t_0():
    """Out to 0.3 deg and back to 0.1 deg before the push: 0.3 deg from the start (not 0.2 from the last pose)."""
    trace = make_trace(100)
    trace.columns["q1"][:] = np.deg2rad(np.concatenate([np.linspace(0.0, 0.3, 30), np.linspace(0.3, 0.1, 70)]))
    trace.columns["q2"][:] = 0.0
    assert false_motion_deg(trace, 1.0) == pytest.approx(0.3)


def test_thresholds_are_configurable():
    trace = make_trace(100)
    window = trace.t >= 0.0
    trace.columns["f0x"][window] = 0.4
    assert push_metrics(trace, PushWindow(0, 0.0, 0.5))["onset_time_s"] is None
    assert push_metrics(trace, PushWindow(0, 0.0, 0.5), Thresholds(onset_force_n=0.3))["onset_time_s"] == 0.0


# --- metrics that separate sensing from control (estimate_quality, apparent damping, overpowering) ---


def test_estimate_quality_counts_near_ties_and_zero_estimates():
    """Counted where the push's own |tau_true| >= 0.2 N m; a diagonal (a near-tie) counts; a zero estimate is
    90 deg and gain 0."""
    trace = make_trace(6)
    c = trace.columns
    true = np.array([[1.0, 1.0], [2.0, 0.0], [0.0, 1.0], [0.1, 0.0], [0.0, 3.0], [1.0, 0.0]])
    est = np.array([[2.0, 0.0], [4.0, 0.0], [0.0, 0.0], [5.0, 5.0], [0.0, -1.5], [0.5, 0.5]])
    c["tau1_true"][:], c["tau2_true"][:] = true.T
    c["tau1_true_push0"][:], c["tau2_true_push0"][:] = true.T
    c["tau1_est"][:], c["tau2_est"][:] = est.T
    q = estimate_quality(trace, 0, 0, 5)
    # sample 3 (0.1 N m) is not counted. Angles: 45, 0, 90 (zero), 180, 45; gains: sqrt2, 2, 0, 0.5, sqrt(0.5)
    assert q["direction_error_deg"] == pytest.approx(45.0)
    assert q["estimate_gain"] == pytest.approx(math.sqrt(0.5))
    assert q["estimate_gain_error"] == pytest.approx(0.5)
    # only the push's own torque gates: another push's torque alone counts nothing
    c["tau1_true_push0"][:] = 0.0
    c["tau2_true_push0"][:] = 0.0
    assert estimate_quality(trace, 0, 0, 5)["direction_error_deg"] is None


def test_estimate_quality_null_without_an_estimate_and_gain_error_null_at_zero_gain():
    trace = make_trace(4)
    trace.columns["tau1_true"][:] = 1.0
    trace.columns["tau1_true_push0"][:] = 1.0
    assert estimate_quality(trace, 0, 0, 3) == {
        "direction_error_deg": None,
        "estimate_gain": None,
        "estimate_gain_error": None,
    }
    trace.columns["tau1_est"][:] = 0.0
    trace.columns["tau2_est"][:] = 0.0
    q = estimate_quality(trace, 0, 0, 3)
    assert q == {"direction_error_deg": 90.0, "estimate_gain": 0.0, "estimate_gain_error": None}


def plateau_trace(speed_m_s: float, plateau_samples: int) -> Trace:
    """A 20 N force along +y on samples 10..10+plateau (ramped 10 N on the sample before), the contact point
    moving along +y at speed_m_s throughout."""
    n = plateau_samples + 30
    trace = make_trace(n)
    c = trace.columns
    force = np.zeros(n)
    force[9] = 10.0
    force[10 : 10 + plateau_samples] = 20.0
    c["f0y"][:] = force
    c["p0x"][:], c["p0z"][:] = 0.4, 0.3
    c["p0y"][:] = speed_m_s * trace.t
    return trace


def test_apparent_damping_is_force_over_speed_on_the_plateau():
    trace = plateau_trace(0.05, 40)
    in_push = np.flatnonzero(trace.columns["f0y"] > 0)
    assert apparent_damping_ns_m(trace, 0, in_push) == pytest.approx(20.0 / 0.05)
    # 19.2 N is within 5% of the peak and counts, 18.9 N does not: the mean force of the plateau moves
    trace.columns["f0y"][10] = 19.2
    assert apparent_damping_ns_m(trace, 0, in_push) == pytest.approx((39 * 20.0 + 19.2) / 40 / 0.05)
    trace.columns["f0y"][10] = 18.9
    assert apparent_damping_ns_m(trace, 0, in_push) == pytest.approx(20.0 / 0.05)


def test_apparent_damping_null_when_the_arm_holds_or_the_plateau_is_short():
    slow = plateau_trace(0.0009, 40)
    assert apparent_damping_ns_m(slow, 0, np.flatnonzero(slow.columns["f0y"] > 0)) is None  # under 1 mm/s
    short = plateau_trace(0.05, 9)
    assert apparent_damping_ns_m(short, 0, np.flatnonzero(short.columns["f0y"] > 0)) is None  # 9 < 10 samples
    ten = plateau_trace(0.05, 10)
    assert apparent_damping_ns_m(ten, 0, np.flatnonzero(ten.columns["f0y"] > 0)) == pytest.approx(400.0)
    away = plateau_trace(-0.05, 40)  # moving against the force: no damping to feel
    assert apparent_damping_ns_m(away, 0, np.flatnonzero(away.columns["f0y"] > 0)) is None


def saturation_trace(motor_nm: list[float], qd: float = 1.0) -> Trace:
    """Push 0 acting on samples 10..39 with +5 N m on joint 1; joint 1's motor torque on samples 10.. as given."""
    trace = make_trace(50)
    c = trace.columns
    c["tau1_true_push0"][10:40] = 5.0
    c["f0y"][10:40] = 10.0
    c["qd1"][:] = qd
    c["tau1_motor"][:] = 0.0
    c["tau2_motor"][:] = 0.0
    c["tau1_motor"][10 : 10 + len(motor_nm)] = motor_nm
    return trace


def test_overpowered_needs_five_saturated_samples_moving_with_the_push():
    effort = [30.0, 30.0]
    four = saturation_trace([0.0, 29.7, -29.7, 30.0, 29.8, 10.0])  # 4 in a row (|tau| counts: either sign)
    assert overpowering(four, 0, 0.1, 0.3, effort) == (False, None)
    five = saturation_trace([0.0, 29.7, 29.7, 30.0, 29.8, 29.9, 10.0])
    overpowered, at_s = overpowering(five, 0, 0.1, 0.3, effort)
    assert overpowered is True and at_s == pytest.approx(0.11)
    below = saturation_trace([29.6] * 10)  # 29.6 < 0.99 x 30
    assert overpowering(below, 0, 0.1, 0.3, effort) == (False, None)
    against = saturation_trace([30.0] * 10, qd=-1.0)  # the motor wins: the joint moves against the push
    assert overpowering(against, 0, 0.1, 0.3, effort) == (False, None)
    after = saturation_trace([0.0] * 28 + [30.0] * 10)  # saturated from sample 38 on: only 2 while it acts
    assert overpowering(after, 0, 0.1, 0.3, effort) == (False, None)


def test_each_push_scored_on_its_own_samples_equals_scoring_on_the_whole_trace():
    """push_record_fields scores each push on push_samples (its window, the grace and a sample each side): every
    metric as on the whole trace (the mean's summation order may differ in the last bit)."""
    from bench import controllers
    from bench.episode.run import simulate
    from bench.execution.suite import load_scenario
    from bench.scoring.push import PushWindow, overpowering, push_metrics, push_samples
    from tests.conftest import SCENARIOS

    scenario = load_scenario(SCENARIOS / "ablations" / "ablation_pushes.yaml")
    trace = simulate(scenario, controllers.make("admittance", scenario.robot), seed=0).trace
    effort = [lim.effort_nm for lim in scenario.robot.limits]
    for k, push in enumerate(scenario.spec.pushes):
        near = push_samples(trace, push.start, push.end + 1.0)
        assert len(near) < len(trace)
        window = PushWindow(k, push.start, push.duration)
        whole, part = push_metrics(trace, window), push_metrics(near, window)
        assert whole.keys() == part.keys()
        for key, value in whole.items():
            assert part[key] == (pytest.approx(value, rel=1e-12) if isinstance(value, float) else value), key
        assert overpowering(near, k, push.start, push.duration, effort) == overpowering(
            trace, k, push.start, push.duration, effort
        )
