"""How an episode ends early: a simulation that left its physical envelope (Diverged), or a controller that
raised or returned an invalid command (ControllerFailed)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from bench.sim.interface import Command

# Divergence guard (checked every control period): margins beyond the robot's own limits.
LIMIT_MARGIN_RAD = 0.05
SPEED_FACTOR = 3.0


class Diverged(Exception):
    """The simulation left its physical envelope; the message says how."""


class ControllerFailed(Exception):
    """The controller raised or returned an invalid command."""


class StateGuard:
    """Ends a run as diverged on a non-finite state, a joint beyond its limits or far too fast (unless the speed
    is excused: a person overpowering the arm is an outcome, bench.episode.push)."""

    def __init__(self, robot):
        self.names = robot.joints
        self.lower = [lim.lower_rad - LIMIT_MARGIN_RAD for lim in robot.limits]
        self.upper = [lim.upper_rad + LIMIT_MARGIN_RAD for lim in robot.limits]
        self.speed_cap = [SPEED_FACTOR * lim.velocity_rad_s for lim in robot.limits]
        self._bounds = list(zip(self.lower, self.upper, self.speed_cap, strict=True))

    def __call__(self, state, t: float, *, speed_excused: Callable[[], bool] | None = None) -> None:
        """Raise Diverged if the state left the envelope; speed_excused is asked only of a joint over its cap.
        One pass over the plain floats for the usual state (every joint finite, within its limits and its speed
        cap: a nan fails these comparisons); any other state is judged joint by joint (judge)."""
        for q, qd, (lower, upper, cap) in zip(state.q_list, state.qdot_list, self._bounds, strict=True):
            if not (lower <= q <= upper and -cap <= qd <= cap):
                self.judge(state.q_list, state.qdot_list, t, speed_excused)
                return

    def judge(
        self, q_rad: list[float], qdot_rad_s: list[float], t: float, speed_excused: Callable[[], bool] | None
    ) -> None:
        """The guard joint by joint, in joint order: the first joint out of its envelope raises."""
        for j, (q, qd) in enumerate(zip(q_rad, qdot_rad_s, strict=True)):
            name = self.names[j]
            if not (math.isfinite(q) and math.isfinite(qd)):
                raise Diverged(f"non-finite state of joint {name} at t = {t:.2f} s")
            if not self.lower[j] <= q <= self.upper[j]:
                raise Diverged(f"joint {name} at {q:.3f} rad, beyond its limits, at t = {t:.2f} s")
            if abs(qd) > self.speed_cap[j] and not (speed_excused is not None and speed_excused()):
                raise Diverged(
                    f"joint {name} at {qd:.2f} rad/s, over {SPEED_FACTOR:g}x its speed limit, at t = {t:.2f} s"
                )


def check_command(command: Command, declared_kind: str, dof: int) -> None:
    """Reject a command of another kind than declared, or not dof finite numbers (the controller failed)."""
    if command.kind != declared_kind:
        raise TypeError(f"command kind {command.kind!r}, declared {declared_kind!r}")
    values = command.values
    if isinstance(values, np.ndarray):
        ok = values.shape == (dof,) and all(map(math.isfinite, values.tolist()))
    else:  # a list of plain floats (ints and numpy scalars pass too; bool does not)
        try:
            ok = type(values) is list and len(values) == dof and all(map(math.isfinite, values))
        except TypeError:  # not numbers
            ok = False
        ok = ok and bool not in map(type, values)
    if not ok:
        raise ValueError(f"command values must be {dof} finite numbers, got {command.values!r}")
