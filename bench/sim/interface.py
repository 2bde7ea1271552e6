"""The interface types the world and the controllers share: what a controller observes and what it commands.

A controller sees an Observation and returns a Command; the episode builds the one and applies the other, so a
controller never touches the physics client and can be tested with no physics at all. They are NamedTuples:
immutable, and built every control period for a fraction of a frozen dataclass's cost (change a field with
`_replace`). They are not validated when built; the episode checks a controller's command (bench.episode.guards).
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Any, Literal, NamedTuple

import numpy as np

CommandKind = Literal["joint_position", "joint_torque"]
# Observation names a controller may ask for; the episode builds only the sensors of what is asked.
OBSERVATIONS = frozenset({"joint_state", "joint_torque", "eit_skin", "taxels", "dynamics", "ft", "task"})
SENSORS = frozenset({"joint_torque", "eit_skin", "taxels", "ft"})  # observations that need a sensor on the robot


class Dynamics(NamedTuple):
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


class Observation(NamedTuple):
    """What a controller may see at time t_s: joint state and the sensors it declared."""

    t_s: float
    q_rad: np.ndarray
    qdot_rad_s: np.ndarray
    joint_torque_nm: np.ndarray | None = None  # torque sensor reading (corrupted), if observed
    skin_frame_v: np.ndarray | None = None  # the EIT skin's latest frame (208 volts), if observed
    skin_frame_new: bool = False  # whether that frame arrived at this step (frames come at 40 Hz)
    taxel_frame_v: np.ndarray | None = None  # the taxel array's latest frame (volts per cell), if observed
    taxel_frame_new: bool = False
    taxel_frame_cells: np.ndarray | None = None  # that frame's support: the cells outside it read 0 (None: unknown)
    dynamics: Dynamics | None = None  # model terms at this state, if observed (contact tasks: the tool's frame)
    ft_wrench: np.ndarray | None = None  # F/T sensor: (Fx, Fy, Fz, Mx, My, Mz) the environment applies to the tool,
    #                                      in the tool frame (contact tasks)
    task: Any = None  # contact tasks: the task's ContactReference at t_s (bench.spec.contact)


NO_EXTRAS: MappingProxyType[str, float] = MappingProxyType({})  # a command's extras when it records none


class Command(NamedTuple):
    """A controller's output: joint references or torques, plus what it wants recorded."""

    kind: CommandKind
    values: np.ndarray
    tau_est_nm: np.ndarray | None = None  # its estimate of the external joint torque, if it makes one
    reference_rad: np.ndarray | None = None  # a torque controller's desired joint positions, for the trace
    extras: dict[str, float] | MappingProxyType[str, float] = NO_EXTRAS  # extra trace channels (see extra_channels)
