"""`position`: holds the initial pose (the paper's Fig. 4 baseline: the stiff arm rejects the push)."""

from __future__ import annotations

from bench.controllers.base import Command, Controller, Observation


class PositionController(Controller):
    name = "position"
    command_kind = "joint_position"
    observations = frozenset({"joint_state"})
    yields = False  # it holds its pose against every push (Fig. 4)

    def reset(self, *, seed: int) -> None:
        self._hold: list[float] | None = None

    def step(self, t_s: float, observation: Observation) -> Command:
        if self._hold is None:
            self._hold = observation.q_rad.tolist()  # plain floats, never written: every command may share it
        return Command(self.command_kind, self._hold)
