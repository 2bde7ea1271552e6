"""`skin`: the neural skin controller of Pugach et al. III-B / Experiment 3.

Every skin frame (40 Hz): dV from the no-touch baseline -> Kohonen SOM outputs (eq. 5) -> four LMS
neurons (eq. 7) -> torque estimate. As in the paper, the LMS neuron with the largest activation wins
and the estimate is 15 N m x its output on its joint, with its sign, zero on the other joint; with
`combine: true` it is ((y1 - y2), (y3 - y4)) x 15 N m. A frame whose dV stays within the noise
threshold gives zero: the skin's touch detection takes the place of the torque deadband. The estimate,
held between frames, drives the same admittance law (M, D, K) as `admittance`.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from pydantic import Field

from bench.controllers.admittance import AdmittanceDynamicsParams
from bench.controllers.base import Command, Controller, Observation
from bench.skin.model import frame_estimate
from bench.skin.store import TrainingConfig, load_skin_model, resolved_model_path, training_for
from bench.spec.robot import RobotDescriptor
from bench.spec.sensors import DEFAULT_SKIN_PROFILE


class SkinParams(AdmittanceDynamicsParams):
    combine: bool = Field(False, description="combine the four neurons instead of winner-take-all")
    model_path: str | None = Field(None, description="a trained model file (default: the cached default model)")
    training_torque: Literal["jaco", "run"] = Field(
        "jaco",
        description="the torque sensor the default model learned from: the `jaco` profile, or the run's own (a "
        "variant whose torque sensor differs, e.g. pugach-sensor-deadzone, trains its own model)",
    )


def skin_training(params: SkinParams, sensor_profiles) -> TrainingConfig:
    """The training whose model a run of these parameters and sensors loads."""
    return training_for(sensor_profiles.get("torque") if params.training_torque == "run" else None)


def skin_model_training(params: SkinParams, sensor_profiles) -> TrainingConfig | None:
    """The default model a run needs prepared (None: it names its own model file)."""
    return None if params.model_path is not None else skin_training(params, sensor_profiles)


class SkinController(Controller):
    name = "skin"
    command_kind = "joint_position"
    observations = frozenset({"joint_state", "eit_skin"})
    Params = SkinParams
    extra_channels = ("skin_touch", "skin_winner", "lms1", "lms2", "lms3", "lms4")
    skin_model_training = staticmethod(skin_model_training)  # what bench.execution.prepare trains before runs

    def __init__(self, robot: RobotDescriptor, params: SkinParams | None = None, **kwargs):
        super().__init__(robot, params, **kwargs)
        skin = self.sensor_profiles.get("skin", DEFAULT_SKIN_PROFILE)  # the model must be the run's skin's
        training = skin_training(self.params, self.sensor_profiles)
        self.model = load_skin_model(self.params.model_path, skin, training)
        self.model_path = resolved_model_path(self.params.model_path, skin, training)
        self.law = self.params.law(robot, self.rate_hz)

    def describe(self) -> dict[str, Any]:
        """The model it used: its file and training metadata (for reports: learning curves, SOM errors)."""
        keep = ("touches", "seed", "frames", "som_quantization_error", "som_topographic_error")
        meta = self.model.metadata
        metadata = {k: meta[k] for k in (*keep, "lms_rms_error_by_epoch", "ablation") if k in meta}
        return {"skin_model": {"path": self.model_path, "metadata": metadata}}

    def reset(self, *, seed: int) -> None:
        self._started = False
        self._estimate = [0.0] * self.robot.dof  # plain floats, a new list each frame
        self._extras = dict.fromkeys(self.extra_channels, 0.0)

    def step(self, t_s: float, observation: Observation) -> Command:
        if not self._started:
            self.law.reset(observation.q_rad)
            self._started = True
        if observation.skin_frame_new:
            self._estimate = self._read(observation.skin_frame_v)
        q_ref = self.law.step(self._estimate)
        return Command(self.command_kind, q_ref, self._estimate, None, self._extras)  # both replaced, never written

    def _read(self, frame_v: np.ndarray) -> list[float]:
        winner, outputs = self.model.lms_outputs(frame_v)
        y = outputs[0].tolist()
        touched = y != [0.0, 0.0, 0.0, 0.0]  # lms_outputs zeroes the frames without a touch
        self._extras = {
            "skin_touch": float(touched),
            "skin_winner": float(winner[0]) if touched else -1.0,
            "lms1": y[0],
            "lms2": y[1],
            "lms3": y[2],
            "lms4": y[3],
        }
        return frame_estimate(y, self.params.combine)  # combined's or winner_take_all's, one frame

    @classmethod
    def unsupported_reason(cls, robot: RobotDescriptor, scenario_kind: str) -> str | None:
        if robot.dof != 2:
            return f"skin drives two joints (four LMS neurons); robot {robot.name} has {robot.dof}"
        return super().unsupported_reason(robot, scenario_kind)
