"""`admittance`: Pugach et al. III-A / Experiment 1, driven by the measured joint torque.

tau_meas (corrupted sensor reading) -> Kalman filter -> soft deadband -> eq. (2) per joint -> joint
reference for the arm's position loop. The deadband and Kalman tuning are a documented calibration to
the paper's Figs. 4-5 (docs/controllers.md, "Calibration"); everything else the bench reports is a prediction.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from bench.controllers.admittance_law import AdmittanceLaw, soft_deadband
from bench.controllers.base import Command, Controller, ControllerParams, Observation
from bench.estimators.kalman import ConvergedGainKalman, torque_kalman_filter
from bench.spec.robot import RobotDescriptor
from bench.spec.sensors import TORQUE_PROFILES, TorqueSensorProfile


class AdmittanceDynamicsParams(ControllerParams):
    """M, D, K of eq. (2): the same defaults for every admittance-type controller (no per-controller tuning)."""

    inertia_kgm2: float = Field(0.5, gt=0, description="M of eq. (2), ASSUMPTION")
    damping_nms_rad: float = Field(60.0, gt=0, description="D of eq. (2), ASSUMPTION")
    stiffness_nm_rad: float = Field(0.0, ge=0, description="K of eq. (2): 0, the arm stays where pushed")

    def law(self, robot: RobotDescriptor, rate_hz: float) -> AdmittanceLaw:
        """Eq. (2) per joint at the control rate, within the robot's joint and velocity limits."""
        return AdmittanceLaw(
            inertia=self.inertia_kgm2,
            damping=self.damping_nms_rad,
            stiffness=self.stiffness_nm_rad,
            dt_s=1.0 / rate_hz,
            lower_rad=np.array([lim.lower_rad for lim in robot.limits]),
            upper_rad=np.array([lim.upper_rad for lim in robot.limits]),
            velocity_limit_rad_s=np.array([lim.velocity_rad_s for lim in robot.limits]),
        )


# The Kalman filter's torque-acceleration noise is DERIVED, not calibrated (docs/controllers.md, "Calibration"): the
# paper's push (40 N at the tip, l = 0.41 m, Exp. 1) rising as a minimum-jerk profile over Fig. 5's rise (0.2 x
# 7.3 s = 1.46 s) peaks at a_M = 44 N m/s^2, and the discrete white-noise acceleration model takes sigma in
# [a_M / 2, a_M] = [22, 44] (Bar-Shalom et al. 2001); 30 lies in it. Over that range fig5's figures do not move.
PUSH_PEAK_N, PUSH_LEVER_M, PUSH_RISE_S = 40.0, 0.41, 1.46


class AdmittanceParams(AdmittanceDynamicsParams):
    estimate: Literal["kalman", "raw"] = Field(
        "kalman", description="the torque it acts on: Kalman-filtered, or raw as measured (an ablation)"
    )
    deadband_nm: float = Field(3.3, ge=0, description="CALIBRATED to Figs. 4-5 (docs/controllers.md)")
    kalman_accel_std_nm_s2: float = Field(
        30.0, gt=0, description="Kalman Q: torque acceleration, DERIVED from a human push (docs/controllers.md)"
    )


class AdmittanceController(Controller):
    name = "admittance"
    command_kind = "joint_position"
    observations = frozenset({"joint_state", "joint_torque"})
    Params = AdmittanceParams

    def __init__(self, robot: RobotDescriptor, params: AdmittanceParams | None = None, **kwargs):
        super().__init__(robot, params, **kwargs)
        self.sensor_profile: TorqueSensorProfile = self.sensor_profiles.get("torque", TORQUE_PROFILES["jaco"])
        self.law = self.params.law(robot, self.rate_hz)

    def reset(self, *, seed: int) -> None:
        self._started = False
        self.kalman = ConvergedGainKalman(
            torque_kalman_filter(
                self.sensor_profile, self.robot.dof, 1.0 / self.rate_hz, self.params.kalman_accel_std_nm_s2
            )
        )

    def step(self, t_s: float, observation: Observation) -> Command:
        if not self._started:
            self.law.reset(observation.q_rad)
            self._started = True
        # Plain floats from the reading to the reference (a few joints, every period).
        if self.params.estimate == "raw":
            tau_hat = np.asarray(observation.joint_torque_nm, dtype=float).tolist()
        else:
            tau_hat = self.kalman.step(observation.joint_torque_nm)[: self.robot.dof]
        q_ref = self.law.step(soft_deadband(tau_hat, self.params.deadband_nm))
        return Command(self.command_kind, q_ref, tau_hat)  # plain floats (bench.sim.interface.Command)
