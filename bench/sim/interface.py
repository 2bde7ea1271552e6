"""The interface types the world and the controllers share: what a controller observes and what it commands.

A controller sees an Observation and returns a Command; the episode builds the one and applies the other, so a
controller never touches the physics client and can be tested with no physics at all. Observation and Command
are NamedTuples: immutable, and built every control period for a fraction of a frozen dataclass's cost (change a
field with `_replace`); Dynamics builds its arrays only when read. They are not validated when built; the episode
checks a controller's command (bench.episode.guards).
"""

from __future__ import annotations

from collections.abc import Sequence
from types import MappingProxyType
from typing import Any, Literal, NamedTuple

import numpy as np

CommandKind = Literal["joint_position", "joint_torque"]
# Observation names a controller may ask for; the episode builds only the sensors of what is asked.
OBSERVATIONS = frozenset({"joint_state", "joint_torque", "eit_skin", "taxels", "dynamics", "ft", "task"})
SENSORS = frozenset({"joint_torque", "eit_skin", "taxels", "ft"})  # observations that need a sensor on the robot


class DynamicsFloats(NamedTuple):
    """Dynamics' fields as the plain floats the physics returns (sequences, matrices as sequences of rows), for
    per-period paths that compute in plain floats: a 2-joint arm's products are too small for numpy to pay off."""

    mass_matrix: Sequence[Sequence[float]]
    bias_nm: Sequence[float]
    link_origin_m: Sequence[float]
    link_rotation: Sequence[Sequence[float]]
    link_jacobian_v: Sequence[Sequence[float]]
    link_jacobian_w: Sequence[Sequence[float]]


class _ArrayField:
    """A Dynamics field read as an array, built from its plain floats on first read (then kept)."""

    def __set_name__(self, owner, name: str) -> None:
        self.name = name
        self.index = DynamicsFloats._fields.index(name)

    def __get__(self, obj, owner=None):
        if obj is None:
            return self
        array = obj._arrays[self.index]
        if array is None:
            array = obj._arrays[self.index] = np.array(obj.floats[self.index], dtype=float)
        return array


class Dynamics:
    """Model terms at the current state: M q'' + bias = tau + J^T F, and the pushed link's frame.

    Each field reads as an array, built on first read: a controller pays only for the arrays it reads, and
    `floats` gives the same values as plain floats (the physics' own lists). Immutable by convention, like the
    NamedTuples here: change a field with `_replace`."""

    __slots__ = ("_arrays", "floats")

    mass_matrix = _ArrayField()  # (dof, dof)
    bias_nm = _ArrayField()  # C(q, q') q' + g(q), (dof,)
    link_origin_m = _ArrayField()  # (3,) world position of the pushed link's frame
    link_rotation = _ArrayField()  # (3, 3) its axes in world coordinates
    link_jacobian_v = _ArrayField()  # (3, dof) linear Jacobian of the link frame's origin
    link_jacobian_w = _ArrayField()  # (3, dof) angular Jacobian of the link

    def __init__(self, mass_matrix, bias_nm, link_origin_m, link_rotation, link_jacobian_v, link_jacobian_w):
        """Each field as an array or as plain floats (nested lists, rows first)."""
        values = (mass_matrix, bias_nm, link_origin_m, link_rotation, link_jacobian_v, link_jacobian_w)
        self.floats = DynamicsFloats(*(v.tolist() if isinstance(v, np.ndarray) else v for v in values))
        self._arrays: list[np.ndarray | None] = [None] * len(values)

    def _replace(self, **changes) -> Dynamics:
        """A copy with these fields changed (arrays or plain floats)."""
        return Dynamics(**{**self.floats._asdict(), **changes})

    def __repr__(self) -> str:
        return f"Dynamics({', '.join(f'{k}={v!r}' for k, v in self.floats._asdict().items())})"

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


def floats_of(vector: np.ndarray | list[float]) -> list[float]:
    """A command's vector as plain floats (a list is taken as it is)."""
    return vector if type(vector) is list else vector.tolist()


NO_EXTRAS: MappingProxyType[str, float] = MappingProxyType({})  # a command's extras when it records none


class Command(NamedTuple):
    """A controller's output: joint references or torques, plus what it wants recorded. Each vector is an array
    or a list of plain floats (dof,): a controller that computes in plain floats need not build an array."""

    kind: CommandKind
    values: np.ndarray | list[float]
    tau_est_nm: np.ndarray | list[float] | None = None  # its estimate of the external joint torque, if it makes one
    reference_rad: np.ndarray | list[float] | None = None  # a torque controller's desired joint positions
    extras: dict[str, float] | MappingProxyType[str, float] = NO_EXTRAS  # extra trace channels (see extra_channels)
