"""`hybrid` in Wang and Li's own contact tasks: hybrid impedance control of the tool on the skin.

Task frame at the contact point: n, the normal into the skin, force-controlled (S = 0) toward the desired
force F_d: M_d x_n'' + B_d x_n' = F_d - F_c (eq. 7 with (I - S) F_d, Anderson and Spong's form: at rest
F_c = F_d); t, along the path, position-controlled (S = 1) about the moving reference x_d:
M_d e_t'' + B_d e_t' + K_d e_t = F_e,t (eq. 6, F_e,t the tangential force the F/T sensor measures: the arm
is compliant to friction). Eqs. 5 and 8 give the task acceleration; J_t = [n t]^T Jc (damped inverse) maps it
to joint accelerations; eq. 9's computed-torque loop gives tau = M q'' + C q' + g - Jc^T F_e, F_e the
sensed force of the skin on the tool.

Tactile-sensing strategies (Table I), each switchable as in the paper's with/without-TS experiment:
- I contact detection: before the pad detects contact the tool approaches along n at a set slow speed (a
  velocity servo, no force law); on detection the force law takes over. Without I the force law runs from
  the start on the F/T reading alone, and the tool hits the skin at the speed the force error drives it to.
- II contact point and normal from the pressed cells' centroid on the arc-like pad; without II the contact
  is taken on the tool's approach axis and the normal is the task's nominal one.
- III the contact area from the number of pressed cells (the paper's "to know the contact area from the number
  of tactile sensing cells"), A = cells x cell area, and the mean pressure F / A with F the F/T sensor's
  normal force. The force fed back is the F/T sensor's, with TS and without (as in the paper: both runs of
  Exp. I plot the force sensor's reading).
- IV large-pressure guard: while the pressure exceeds the limit, the desired force is scaled down (the force
  is capped). The pressure is III's mean pressure when III is on, else the highest cell's.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg

from bench.controllers.base import Dynamics, Observation
from bench.sensors.pad import normal_from_pad, pad_grid
from bench.sensors.taxels import DEFAULT_TAXEL_PROFILE, TaxelProfile, read_contact


class ContactLaw:
    """The contact-task law of `hybrid`, state and all, for one episode."""

    def __init__(self, robot, params, rate_hz: float, pad_profile: TaxelProfile = DEFAULT_TAXEL_PROFILE):
        self.robot = robot
        self.tool = robot.tool
        self.params = params
        self.rate_hz = rate_hz
        self.strategies = frozenset(params.ts_strategies)
        self.grid = pad_grid(self.tool.pad)
        self.profile = pad_profile  # the pad's nominal curve and threshold, as its datasheet gives them
        # Eqs. 6-7 held over each period by their exact zero-order-hold solution, as in push mode: stable for any
        # M_d, B_d, K_d (an explicit step rings at B_d dt / M_d > 2 and was recorded ok while it oscillated).
        m_d, b_d, k_d, dt = (
            params.contact_inertia_kg,
            params.contact_damping_ns_m,
            params.contact_stiffness_n_m,
            1 / rate_hz,
        )
        self._decay_n = math.exp(-b_d / m_d * dt)  # eq. 7: M_d v' + B_d v = F  ->  v -> F / B_d
        block = np.zeros((3, 3))
        block[:2, :2] = [[0.0, 1.0], [-k_d / m_d, -b_d / m_d]]
        block[1, 2] = 1.0 / m_d
        self._phi_t = scipy.linalg.expm(block * dt)[1]  # eq. 6: e_t' after one period from (e_t, e_t', F_t)
        self._contact = None
        self._jt_previous: np.ndarray | None = None
        self.extras: dict[str, float] = {}

    def step(self, observation: Observation) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(joint torques, estimated external joint torque, desired joint positions) for one period."""
        p = self.params
        q, qd, dyn, ref = observation.q_rad, observation.qdot_rad_s, observation.dynamics, observation.task
        if observation.taxel_frame_new:
            self._contact = read_contact(
                self.grid, observation.taxel_frame_v, self.profile, observation.taxel_frame_cells
            )
        contact = self._contact
        touching = bool(contact is not None and contact.detected)
        point, n = self._contact_frame(dyn, ref, contact if touching and "II" in self.strategies else None)
        t_dir = ref.path_direction - (ref.path_direction @ n) * n
        t_dir /= np.linalg.norm(t_dir)
        jc = dyn.point_jacobian(point)
        jt = np.vstack([n, t_dir]) @ jc
        v = jt @ qd
        force_world = dyn.link_rotation @ observation.ft_wrench[:3]
        f_normal = float(-(force_world @ n))  # the skin pushes back against n: the F/T sensor's, always
        f_tangential = float(force_world @ t_dir)
        mean_pressure = f_normal / contact.area_m2 if touching and "III" in self.strategies else None
        guard = guard_active(contact, p, mean_pressure)
        f_desired = ref.force_n * (p.guard_scale if guard else 1.0)
        b_d = p.contact_damping_ns_m
        if "I" in self.strategies and not touching:
            v_final = p.approach_speed_m_s  # strategy I: approach until the pad feels contact
            f_normal_used = 0.0
        else:
            v_final = (f_desired - f_normal) / b_d  # eq. 7 with (I - S) F_d: the speed it settles to along n
            f_normal_used = f_normal
        a_n = (v_final + (v[0] - v_final) * self._decay_n - v[0]) * self.rate_hz
        e_t = float((point - ref.point_m) @ t_dir)
        ed_t = float(v[1] - ref.velocity_m_s @ t_dir)
        target_t = self._phi_t[0] * e_t + self._phi_t[1] * ed_t + self._phi_t[2] * f_tangential  # eq. 6 about x_d
        a_t = (target_t - ed_t) * self.rate_hz
        jt_dot = (jt - self._jt_previous) * self.rate_hz if self._jt_previous is not None else np.zeros_like(jt)
        self._jt_previous = jt
        lam2 = p.singularity_damping_m**2
        qdd = jt.T @ solve_2x2(jt @ jt.T + lam2 * np.eye(2), np.array([a_n, a_t]) - jt_dot @ qd)
        f_env = -f_normal_used * n + f_tangential * t_dir  # the sensed force of the skin on the tool
        tau_est = jc.T @ f_env
        tau = dyn.mass_matrix @ qdd + dyn.bias_nm - tau_est  # eq. 9
        self.extras = ts_extras(contact, guard, mean_pressure)
        q_desired = q + np.linalg.lstsq(jc[[0, 2]], ref.point_m[[0, 2]] - point[[0, 2]], rcond=None)[0]
        return tau, tau_est, q_desired

    def _contact_frame(self, dyn: Dynamics, ref, contact) -> tuple[np.ndarray, np.ndarray]:
        """(contact point, normal into the skin), world frame: from the pad (II) or nominal."""
        rotation = dyn.link_rotation
        centre = dyn.link_origin_m + rotation @ np.asarray(self.tool.tip_centre_m, dtype=float)
        if contact is not None:
            n = rotation @ normal_from_pad(self.tool, contact.centroid_u_m, self.grid)
        else:
            n = ref.normal_into_skin
            axis = rotation @ np.asarray(self.tool.approach_axis, dtype=float)
            return centre + self.tool.tip_radius_m * axis, n
        return centre + self.tool.tip_radius_m * n, n


def contact_loop_radius(params, skin, rate_hz: float, delay_samples: int = 0) -> float:
    """The spectral radius of the sampled contact loop along the normal: eq. 7 held over each period by its
    zero-order-hold solution, v -> (F_d - F) / B_d with decay a = exp(-B_d dt / M_d), the skin's force F = K_k x +
    D_k x' as the F/T sensor read it delay_samples periods ago (the skin's mass and the arm's tracking error left
    out). At least 1: the loop rings up. An explicit step fails earlier (B_d dt / M_d > 2); this is what remains
    with the exact one. State: (x, v) now and at each delayed period; x' = x + g v + (dt - g) u, v' = a v +
    (1 - a) u, with u = -(K_k x_d + D_k v_d) / B_d the final speed of the delayed force and g = (1 - a) M_d / B_d."""
    m, b, dt = params.contact_inertia_kg, params.contact_damping_ns_m, 1.0 / rate_hz
    a = math.exp(-b * dt / m)
    cx, cv, g = -skin.stiffness_n_m / b, -skin.damping_ns_m / b, (1.0 - a) * m / b
    n = 2 * (delay_samples + 1)
    loop = np.zeros((n, n))
    loop[0, :2] = [1.0, g]
    loop[1, :2] = [0.0, a]
    loop[0, n - 2 : n] += [(dt - g) * cx, (dt - g) * cv]  # the force of delay_samples periods ago
    loop[1, n - 2 : n] += [(1.0 - a) * cx, (1.0 - a) * cv]
    for i in range(2, n):  # shift the history
        loop[i, i - 2] = 1.0
    return float(np.max(np.abs(np.linalg.eigvals(loop))))


def solve_2x2(m: np.ndarray, y: np.ndarray) -> np.ndarray:
    """x with m x = y for a 2 x 2 m, by Cramer's rule (np.linalg.solve costs ~20 us of overhead here)."""
    (a, b), (c, d) = m.tolist()
    y0, y1 = y.tolist()
    det = a * d - b * c
    return np.array([(d * y0 - b * y1) / det, (a * y1 - c * y0) / det])


def guard_active(contact, params, mean_pressure_pa: float | None = None) -> bool:
    """Strategy IV: IV in use and the pressure over its limit: III's mean pressure if given, else the highest cell's
    of the latest frame."""
    if contact is None or not contact.detected or "IV" not in params.ts_strategies:
        return False
    pressure = contact.max_pressure_pa if mean_pressure_pa is None else mean_pressure_pa
    return bool(pressure > params.pressure_limit_pa)


def ts_extras(contact, guard: bool, mean_pressure_pa: float | None = None) -> dict[str, float]:
    """`hybrid`'s trace channels from the latest taxel reading (None before the first frame)."""
    return {
        "ts_contact": float(bool(contact is not None and contact.detected)),
        "ts_pressed_cells": float(contact.n_pressed if contact else 0),
        "ts_area_m2": float(contact.area_m2 if contact else 0.0),
        "ts_mean_pressure_pa": float(mean_pressure_pa if mean_pressure_pa is not None else 0.0),
        "ts_voltage_sum_v": float(contact.voltage_sum_v if contact else 0.0),
        "ts_force_n": float(contact.force_n if contact else 0.0),
        "ts_guard": float(guard),
    }
