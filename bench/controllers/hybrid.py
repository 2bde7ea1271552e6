"""`hybrid`: Wang and Li's hybrid impedance control with tactile-sensing feedback (after Anderson and
Spong), run on pushes on the link.

Task frame at the sensed contact point: n is the sensed push direction (the force the person applies,
F_e > 0 along n), b = link axis x n, and J_t = [n b]^T Jc (2 x 2 for this arm), inverted with damping
near singularities. S selects b as position-controlled and n as force-controlled with desired force 0:
along n the arm obeys M_d x_n'' + B_d x_n' = F_e,n (eq. 7: it yields), along b M_d e_b'' + B_d e_b' +
K_d e_b = F_e,b (eq. 6: it holds). The task acceleration that eqs. 5 and 8 ask for is mapped to joint
accelerations and the computed-torque inner loop (eq. 9) gives tau = M q'' + C q' + g - Jc^T F_e.
Without contact it holds its pose stiffly (joint-space computed torque); after a release the pose it
holds is where the arm came to rest (no spring back, like `admittance` with K = 0).

Tactile-sensing strategies (Wang and Li Table I), from the taxel array's frames: I contact detection
from the cell states switches the impedance behaviour on and off; II the contact point and normal from
the pressed cells' pressure-weighted centroid; III the contact force from pressures x cell area; IV a
large-pressure guard that yields faster (M_d and B_d scaled down) while any cell exceeds a limit. For
pushes on the link I-III are its only source of contact point, normal and force, so they are always on.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
import scipy.linalg
from pydantic import Field, field_validator

from bench.controllers.base import Command, Controller, ControllerParams, Dynamics, Observation
from bench.controllers.hybrid_contact import ContactLaw, contact_loop_radius, guard_active, ts_extras
from bench.sensors.contact import sheet_of
from bench.sensors.taxels import DEFAULT_TAXEL_PROFILE, TaxelGrid, read_contact
from bench.spec.kinds import CONTACT, PUSH
from bench.spec.robot import RobotDescriptor
from bench.spec.sensors import PAD_PROFILE, resolve_profile
from bench.spec.skin_body import resolve_skin
from bench.util.vectors import cross, dot

SETTLED_SPEED_RAD_S = 0.01  # after a release, the arm counts as at rest below this joint speed
LIMIT_ZONE_RAD = 0.05  # within this of a joint limit, motion toward the limit is stopped


class HybridParams(ControllerParams):
    # ASSUMPTION (the paper's values are lost in our copy): M_d and B_d match `admittance`'s M = 0.5 kg m^2
    # and D = 60 N m s/rad seen at the tip (M / l^2, D / l^2 with l = 0.41 m), so both yield alike there.
    inertia_kg: float = Field(3.0, gt=0, description="M_d of eqs. 2, 6-7, kg")
    damping_ns_m: float = Field(350.0, gt=0, description="B_d, N s/m")
    stiffness_n_m: float = Field(1500.0, ge=0, description="K_d of the position subspace b, N/m (ASSUMPTION)")
    hold_frequency_hz: float = Field(5.0, gt=0, le=20, description="joint-space hold without contact (ASSUMPTION)")
    hold_damping_ratio: float = Field(1.0, gt=0, le=2, description="of the joint-space hold")
    singularity_damping_m: float = Field(0.02, gt=0, description="damped inverse of J_t, m (ASSUMPTION)")
    pressure_limit_pa: float = Field(150e3, gt=0, description="strategy IV: a cell above this -> yield faster")
    guard_scale: float = Field(0.5, gt=0, le=1, description="strategy IV: M_d, B_d (pushes) or F_d (contact) x this")
    ts_strategies: list[Literal["I", "II", "III", "IV"]] = Field(
        ["I", "II", "III", "IV"],
        description="Table I strategies in use; on pushes I-III are always on (the taxels are the only contact sensor)",
    )
    # Contact tasks (bench.controllers.hybrid_contact). ASSUMPTIONS: the paper's M_d, B_d, K_d are lost in our copy.
    contact_inertia_kg: float = Field(1.0, gt=0, description="M_d of the contact task, kg")
    contact_damping_ns_m: float = Field(80.0, gt=0, description="B_d of the contact task, N s/m")
    contact_stiffness_n_m: float = Field(2000.0, gt=0, description="K_d along the path, N/m")
    approach_speed_m_s: float = Field(0.01, gt=0, le=0.1, description="strategy I: approach speed before contact")
    model_error: float = Field(
        0.0,
        ge=-0.5,
        le=1.0,
        description="an ablation: relative error of the model terms it receives, alike on the mass matrix and the "
        "bias/gravity torques (0.2: the model is 20% heavier than the arm; ASSUMPTION about how a real model errs)",
    )

    def task_problems(self, scenario) -> list[tuple[str, str]]:
        """In a contact task, the sampled contact loop (eq. 7 held by its zero-order-hold solution, the skin's force
        read each period) must be stable on the scenario's skin (bench.controllers.hybrid_contact)."""
        if scenario.kind != CONTACT:
            return []
        rate = HybridController.rate_hz
        delay = round(resolve_profile("ft", scenario.sensors.ft).delay_s * rate)
        radius = contact_loop_radius(self, resolve_skin(scenario.skin), rate, delay)
        if radius < 1.0:
            return []
        message = (
            f"with contact_inertia_kg {self.contact_inertia_kg:g} and contact_damping_ns_m "
            f"{self.contact_damping_ns_m:g} the sampled contact loop on this skin is unstable (spectral radius "
            f"{radius:.2f} >= 1 at {rate:g} Hz with the F/T sensor's {delay} period(s) of delay): raise the damping "
            "or the inertia"
        )
        return [("contact_damping_ns_m", message)]

    @field_validator("ts_strategies")
    @classmethod
    def _unique(cls, value: list[str]) -> list[str]:
        if len(set(value)) != len(value):
            raise ValueError("list each strategy once")
        return sorted(value, key=["I", "II", "III", "IV"].index)


class HybridController(Controller):
    name = "hybrid"
    command_kind = "joint_torque"
    observations = frozenset({"joint_state", "taxels", "dynamics"})
    scenario_kinds = frozenset({PUSH, CONTACT})
    Params = HybridParams
    rate_hz = 100.0  # the taxel frame rate: a frame per period (eqs. 6-7 discretised exactly: no faster rate needed)
    extra_channels = (
        "ts_contact", "ts_pressed_cells", "ts_area_m2", "ts_mean_pressure_pa", "ts_voltage_sum_v", "ts_force_n",
        "ts_guard",
    )  # fmt: skip

    def __init__(self, robot: RobotDescriptor, params: HybridParams | None = None, **kwargs):
        super().__init__(robot, params, **kwargs)
        # The array's nominal curve, threshold and pitch, as its datasheet gives them (not its per-cell spread).
        self.profile = self.sensor_profiles.get("taxels", DEFAULT_TAXEL_PROFILE)
        self.sheet = sheet_of(robot) if robot.skin_section_m is not None else None
        self.grid = TaxelGrid.of_sheet(self.sheet, self.profile.pitch_m) if self.sheet is not None else None
        p = self.params
        omega = 2.0 * np.pi * p.hold_frequency_hz
        self.kp, self.kd = omega**2, 2.0 * p.hold_damping_ratio * omega
        # Eqs. 6-7 held over one period by their exact zero-order-hold solution (the task acceleration that
        # takes the velocity to where the continuous target impedance would be after one period).
        dt = 1.0 / self.rate_hz
        self._decay_n = math.exp(-p.damping_ns_m / p.inertia_kg * dt)  # eq. 7; strategy IV scales M_d, B_d alike
        a = np.array([[0.0, 1.0], [-p.stiffness_n_m / p.inertia_kg, -p.damping_ns_m / p.inertia_kg]])
        self._phi_b = scipy.linalg.expm(a * dt)[1]  # eq. 6: e_b' after one period from (e_b, e_b')
        self._speed_limits = np.array([lim.velocity_rad_s for lim in robot.limits])
        self._lower = np.array([lim.lower_rad for lim in robot.limits])
        self._upper = np.array([lim.upper_rad for lim in robot.limits])
        self._speed_list, self._lower_list, self._upper_list = (
            a.tolist() for a in (self._speed_limits, self._lower, self._upper)
        )

    @classmethod
    def observations_for(cls, scenario_kind: str) -> frozenset[str]:
        return cls.observations | {"ft", "task"} if scenario_kind == CONTACT else cls.observations

    @classmethod
    def unsupported_reason(cls, robot: RobotDescriptor, scenario_kind: str) -> str | None:
        if robot.dof != 2:
            return f"hybrid's task frame [n b] is 2-D; robot {robot.name} has {robot.dof} joints"
        if scenario_kind == CONTACT:
            if robot.tool is None:
                return f"robot {robot.name} has no tool for contact tasks"
        elif robot.skin_section_m is None:
            return f"robot {robot.name} has no skin-covered section for the taxel array"
        return super().unsupported_reason(robot, scenario_kind)

    def reset(self, *, seed: int) -> None:
        self._hold: np.ndarray | None = None
        self._settling = False
        self._contact = None  # the latest taxel reading (frames come at 100 Hz, held between)
        self._in_contact = False
        self._e_b = 0.0  # displacement along b since the contact began, integrated along the turning b
        self._jt_previous: np.ndarray | None = None
        self._extras = dict.fromkeys(self.extra_channels, 0.0)
        self._contact_law = None

    def _modelled(self, dynamics: Dynamics | None) -> Dynamics | None:
        """The model terms as this controller's model has them: the true ones, or off by model_error."""
        error = self.params.model_error
        if dynamics is None or error == 0.0:
            return dynamics
        return dynamics._replace(
            mass_matrix=dynamics.mass_matrix * (1.0 + error), bias_nm=dynamics.bias_nm * (1.0 + error)
        )

    def step(self, t_s: float, observation: Observation) -> Command:
        if self.params.model_error != 0.0:
            observation = observation._replace(dynamics=self._modelled(observation.dynamics))
        if observation.task is not None:  # a contact task (bench.controllers.hybrid_contact)
            if self._contact_law is None:
                pad = self.sensor_profiles.get("pad", PAD_PROFILE)
                self._contact_law = ContactLaw(self.robot, self.params, self.rate_hz, pad)
            tau, tau_est, q_desired = self._contact_law.step(observation)
            extras = dict(self._contact_law.extras)
            return Command(self.command_kind, tau, tau_est_nm=tau_est, reference_rad=q_desired, extras=extras)
        q, qd, dyn = observation.q_rad, observation.qdot_rad_s, observation.dynamics
        if self._hold is None:
            self._hold = q.copy()
        if observation.taxel_frame_new:
            self._contact = read_contact(
                self.grid, observation.taxel_frame_v, self.profile, observation.taxel_frame_cells
            )
        contact = self._contact
        if contact is not None and contact.detected:  # strategy I
            qdd, tau_est = self._yield(q, qd, dyn, contact)
            qdd = self._within_limits(q, qd, qdd)
            tau = dyn.mass_matrix @ qdd + dyn.bias_nm - tau_est  # eq. 9: computed torque, F_e compensated
            self._settling = True
            self._hold = q.copy()
        else:
            self._in_contact = False
            if self._settling:  # released: brake to rest, then hold where the arm came to rest
                qdd = -self.kd * qd
                self._hold = q.copy()
                self._settling = bool(np.max(np.abs(qd)) > SETTLED_SPEED_RAD_S)
            else:
                qdd = self.kp * (self._hold - q) - self.kd * qd
            tau = dyn.mass_matrix @ qdd + dyn.bias_nm
            tau_est = np.zeros(self.robot.dof)
        self._extras = ts_extras(contact, guard_active(contact, self.params))  # a new dict and hold each period:
        return Command(self.command_kind, tau, tau_est, self._hold, self._extras)  # the command may keep both

    def contact_frame(self, contact, dyn) -> tuple[list[float], list[float], list[list[float]]]:
        """Strategy II: (n, b, the columns of Jc), world frame, from the pressed cells' centroid. Plain floats:
        3-vectors are too small for numpy to pay off on this per-period path."""
        location = self.sheet.start_m + contact.centroid_u_m
        angle = math.radians((contact.centroid_v_m / self.sheet.width_m * 360.0) % 360.0)  # side touched -> push
        n_local = (0.0, -math.sin(angle), math.cos(angle))  # bench.pushes.direction_in_link_frame
        radius = self.robot.link_radius_m
        r_local = (location, -radius * n_local[1], -radius * n_local[2])  # the contact point on the surface
        floats = dyn.floats
        rows = floats.link_rotation
        n = [row[1] * n_local[1] + row[2] * n_local[2] for row in rows]
        r = [row[0] * r_local[0] + row[1] * r_local[1] + row[2] * r_local[2] for row in rows]  # from the origin
        axis = [row[0] for row in rows]
        b = cross(axis, n)
        jv, jw = zip(*floats.link_jacobian_v, strict=True), zip(*floats.link_jacobian_w, strict=True)  # columns
        columns = [
            [v + c for v, c in zip(jv_j, cross(jw_j, r), strict=True)] for jv_j, jw_j in zip(jv, jw, strict=True)
        ]
        return n, b, columns  # Jc column j: v_o + w x (p - o) for unit q_j'

    def _within_limits(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """Safety, as the admittance law's clamping: a joint at its velocity limit is braked back to it,
        and a joint reaching a position limit is stopped there rather than driven into it (the joint-limit
        constraint would otherwise absorb what the task-space law asks of it, and the law wind up)."""
        if all(
            abs(v) <= vmax and lo + LIMIT_ZONE_RAD < x < hi - LIMIT_ZONE_RAD
            for x, v, vmax, lo, hi in zip(
                q.tolist(), qd.tolist(), self._speed_list, self._lower_list, self._upper_list, strict=True
            )
        ):
            return qdd  # the usual case: nowhere near a limit (plain floats: this runs every period)
        over = np.abs(qd) > self._speed_limits
        deadbeat = (np.sign(qd) * self._speed_limits - qd) * self.rate_hz  # back to the limit in one period
        qdd = np.where(over, np.minimum(qdd * np.sign(qd), deadbeat * np.sign(qd)) * np.sign(qd), qdd)
        at_lower = (q <= self._lower + LIMIT_ZONE_RAD) & (qd + qdd / self.rate_hz < 0)
        at_upper = (q >= self._upper - LIMIT_ZONE_RAD) & (qd + qdd / self.rate_hz > 0)
        return np.where(at_lower | at_upper, -qd * self.rate_hz, qdd)

    def _yield(self, q, qd, dyn, contact) -> tuple[np.ndarray, np.ndarray]:
        p = self.params
        n, b, (c0, c1) = self.contact_frame(contact, dyn)
        if not self._in_contact:
            self._in_contact, self._e_b = True, 0.0
            self._jt_previous = None
        b_n = p.damping_ns_m
        if guard_active(contact, p):  # strategy IV: yield faster along n
            b_n *= p.guard_scale  # and M_d alike: the decay B_d / M_d is unchanged, the final speed F / B_d rises
        jt = (dot(n, c0), dot(n, c1), dot(b, c0), dot(b, c1))  # task Jacobian [n b]^T Jc, row-major
        qd0, qd1 = qd.tolist()
        v_n, v_b = jt[0] * qd0 + jt[1] * qd1, jt[2] * qd0 + jt[3] * qd1
        # e_b integrates the velocity along the current b: the task frame turns with the link, and a fixed
        # anchor would read the yield along n (a long chord) as an error along b once the link has turned.
        v_final = contact.force_n / b_n  # eq. 7 (F_d = 0): the speed it settles to along n
        target_n = v_final + (v_n - v_final) * self._decay_n
        target_b = self._phi_b[0] * self._e_b + self._phi_b[1] * v_b  # eq. 6 with F_e,b = 0, state at t
        self._e_b += v_b / self.rate_hz
        a_n, a_b = (target_n - v_n) * self.rate_hz, (target_b - v_b) * self.rate_hz
        # J_t' q' by a backward difference of J_t over the control period (zero at the contact's start)
        if self._jt_previous is not None:
            d = [(now - before) * self.rate_hz for now, before in zip(jt, self._jt_previous, strict=True)]
            a_n, a_b = a_n - (d[0] * qd0 + d[1] * qd1), a_b - (d[2] * qd0 + d[3] * qd1)
        self._jt_previous = jt
        lam2 = p.singularity_damping_m**2
        m00, m01, m11 = jt[0] ** 2 + jt[1] ** 2 + lam2, jt[0] * jt[2] + jt[1] * jt[3], jt[2] ** 2 + jt[3] ** 2 + lam2
        det = m00 * m11 - m01 * m01  # (J_t J_t^T + lam^2 I) x = a by Cramer's rule: the damped inverse of J_t
        x0, x1 = (m11 * a_n - m01 * a_b) / det, (m00 * a_b - m01 * a_n) / det
        qdd = np.array([jt[0] * x0 + jt[2] * x1, jt[1] * x0 + jt[3] * x1])
        force = contact.force_n  # strategy III: the force the person applies, along n
        return qdd, np.array([force * jt[0], force * jt[1]])  # eqs. 5-8's q'', and Jc^T F_e = F (n . c_j)
