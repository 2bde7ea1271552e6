"""The controller interface every family implements, and the observations and commands it trades.

A controller sees an Observation and returns a Command; it never touches the physics client, so it can
be tested with no physics at all. It declares what it commands, at what rate, what it observes and which
robots and scenario kinds it supports.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import BaseModel

from bench.robot import RobotDescriptor
from bench.strict import StrictModel

CommandKind = Literal["joint_position", "joint_torque"]
# Observation names a controller may ask for; the runner computes only what is asked.
OBSERVATIONS = frozenset({"joint_state", "joint_torque", "eit_skin", "taxels", "dynamics", "ft", "task"})
SENSORS = frozenset({"joint_torque", "eit_skin", "taxels", "ft"})  # observations that need a sensor on the robot


class ControllerParams(StrictModel):
    """Base of every controller's parameters: strict, unknown keys rejected."""


@dataclass(frozen=True)
class Dynamics:
    """Model terms at the current state: M q'' + bias = tau + J^T F, and the pushed link's frame."""

    mass_matrix: np.ndarray  # (dof, dof)
    bias_nm: np.ndarray  # C(q, q') q' + g(q), (dof,)
    link_origin_m: np.ndarray  # (3,) world position of the pushed link's frame
    link_rotation: np.ndarray  # (3, 3) its axes in world coordinates
    link_jacobian_v: np.ndarray  # (3, dof) linear Jacobian of the link frame's origin
    link_jacobian_w: np.ndarray  # (3, dof) angular Jacobian of the link

    def point_jacobian(self, point_m: np.ndarray) -> np.ndarray:
        """Jc (3, dof) of a world point fixed on the link: v_p = v_o + w x (p - o)."""
        rx, ry, rz = (np.asarray(point_m) - self.link_origin_m).tolist()
        skew = np.array([[0.0, -rz, ry], [rz, 0.0, -rx], [-ry, rx, 0.0]])
        return self.link_jacobian_v - skew @ self.link_jacobian_w


@dataclass(frozen=True)
class Observation:
    """What a controller may see at time t_s: joint state and the sensors it declared."""

    t_s: float
    q_rad: np.ndarray
    qdot_rad_s: np.ndarray
    joint_torque_nm: np.ndarray | None = None  # torque sensor reading (corrupted), if observed
    skin_frame_v: np.ndarray | None = None  # the EIT skin's latest frame (208 volts), if observed
    skin_frame_new: bool = False  # whether that frame arrived at this step (frames come at 40 Hz)
    taxel_frame_v: np.ndarray | None = None  # the taxel array's latest frame (volts per cell), if observed
    taxel_frame_new: bool = False
    dynamics: Dynamics | None = None  # model terms at this state, if observed (contact tasks: the tool's frame)
    ft_wrench: np.ndarray | None = None  # F/T sensor: (Fx, Fy, Fz, Mx, My, Mz) the environment applies to the tool,
    #                                      in the tool frame (contact tasks)
    task: Any = None  # contact tasks: the task's ContactReference at t_s (bench.contact_task)


@dataclass(frozen=True)
class Command:
    """A controller's output: joint references or torques, plus what it wants recorded."""

    kind: CommandKind
    values: np.ndarray
    tau_est_nm: np.ndarray | None = None  # its estimate of the external joint torque, if it makes one
    reference_rad: np.ndarray | None = None  # a torque controller's desired joint positions, for the trace
    extras: dict[str, float] = field(default_factory=dict)  # extra trace channels (see extra_channels)


class Controller(ABC):
    """Base class of touchbench controllers. Subclasses set the class attributes and implement step."""

    name: ClassVar[str]
    command_kind: ClassVar[CommandKind]
    observations: ClassVar[frozenset[str]]
    Params: ClassVar[type[ControllerParams]] = ControllerParams
    scenario_kinds: ClassVar[frozenset[str]] = frozenset({"push"})
    extra_channels: ClassVar[tuple[str, ...]] = ()
    rate_hz: float = 100.0
    # Whether `touchbench run` includes it when no --controllers are given.
    in_default_runs: ClassVar[bool] = True

    def __init__(
        self,
        robot: RobotDescriptor,
        params: ControllerParams | None = None,
        *,
        sensor_profiles: Mapping[str, BaseModel] | None = None,
    ):
        self.robot = robot
        self.params = params if params is not None else self.Params()
        # The scenario's sensor profiles, for controllers whose filters are tuned from them.
        self.sensor_profiles = dict(sensor_profiles or {})

    @classmethod
    def observations_for(cls, scenario_kind: str) -> frozenset[str]:
        """What it observes in a scenario of this kind (by default the same in every kind)."""
        return cls.observations

    @classmethod
    def unsupported_reason(cls, robot: RobotDescriptor, scenario_kind: str) -> str | None:
        """None if this controller can run on the robot and scenario kind, else why not."""
        if scenario_kind not in cls.scenario_kinds:
            return f"{cls.name} does not support {scenario_kind!r} scenarios"
        needed = SENSORS & cls.observations_for(scenario_kind)
        missing = sorted(needed - set(robot.sensors))
        if missing:
            return f"robot {robot.name} has no {', '.join(missing)} sensor"
        return None

    def describe(self) -> dict[str, Any]:
        """What the run record should say about this controller beyond its name (e.g. a trained model)."""
        return {}

    @abstractmethod
    def reset(self, *, seed: int) -> None:
        """Start a new episode; the first step's observation gives the initial pose."""

    @abstractmethod
    def step(self, t_s: float, observation: Observation) -> Command:
        """One control period: observation in, command out."""
