"""The one episode loop: scenario -> world + sensors -> controller -> world -> trace, for every scenario kind.

A kind's Task (its entry in bench.spec.kinds) supplies what differs: the world, the observation, what a command
does, the trace row and the physics between samples; the loop owns what is the same: the rate check, the
controller's reset, the state guard, the command check and the timing contract. Physics runs at 1 kHz; the
controller runs every control period (10 ms at 100 Hz). Sample k of the trace is taken at t_k = k / rate: the
state read at t_k, the command the controller returned for it, and the truth (e.g. push forces) of the physics
step starting at t_k. `step()` is public, so benchmarks drive the real loop period by period.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from typing import ClassVar

import numpy as np

from bench.episode.guards import ControllerFailed, StateGuard, check_command
from bench.episode.seeds import seeds_for
from bench.sensors.base import Sensor, build_sensor
from bench.sim.interface import Command, CommandKind, Observation
from bench.sim.physics import JointStates
from bench.sim.trace import Trace
from bench.sim.world import World
from bench.spec.scenario import LoadedScenario
from bench.util.constants import PHYSICS_RATE_HZ


class Task(ABC):
    """What one scenario kind adds to the episode loop (dm_control's Task)."""

    # The command kinds this kind of task can apply (a contact task drives the arm in torque mode only).
    command_kinds: ClassVar[frozenset[CommandKind]] = frozenset({"joint_position", "joint_torque"})
    # Observation name -> the sensor (bench.sensors.base.SENSOR_FACTORIES) that serves it in this kind.
    sensor_for: ClassVar[Mapping[str, str]] = {}

    world: World
    trace: Trace

    def __init__(
        self,
        scenario: LoadedScenario,
        controller,
        *,
        observations: frozenset[str],
        seeds: Mapping[str, np.random.SeedSequence],
        n_samples: int,
        substeps: int,
        gui: bool,
    ):
        self.scenario = scenario
        self.controller = controller
        self.robot = scenario.robot
        self.observations = observations
        self.seeds = seeds
        self.n_samples = n_samples
        self.substeps = substeps
        self.gui = gui
        self.sensors: dict[str, Sensor] = {}

    def build_sensors(self, tool_com_m: np.ndarray | None = None) -> None:
        """The sensors of the observations the controller declared, and no others."""
        for observation in sorted(self.observations):
            name = self.sensor_for.get(observation)
            if name is not None:
                self.sensors[observation] = build_sensor(
                    name,
                    robot=self.robot,
                    profiles=self.scenario.sensor_profiles,
                    seeds=self.seeds,
                    tool_com_m=tool_com_m,
                )

    @abstractmethod
    def observe(self, k: int, t: float, state: JointStates) -> Observation:
        """The controller's observation at sample k (its declared sensors read here, at time t)."""

    @abstractmethod
    def apply(self, command: Command, state: JointStates) -> None:
        """Hand the command to the world for the coming control period."""

    @abstractmethod
    def record(self, k: int, t: float, state: JointStates, command: Command) -> None:
        """Write sample k of the trace."""

    @abstractmethod
    def advance(self, k: int) -> None:
        """The physics steps of control period k."""

    def recorded(self, n: int) -> Trace:
        """The trace's first n samples (a task that buffers some columns writes them here first)."""
        return self.trace.head(n)

    def speed_excused(self, state: JointStates) -> bool:
        """Whether a joint faster than the state guard's cap in this state is an outcome of the task (a person
        overpowering the arm), not a blown-up simulation."""
        return False

    def close(self) -> None:
        self.world.close()


class Episode:
    """One episode in a fresh world; `step()` advances it one control period, so a failure keeps the trace so far.

    `task_class` replaces the kind's Task (a subclass; the benchmarks replay recorded hand pushes with one).
    Raises ValueError for a controller rate that does not divide the physics rate and ControllerFailed when the
    controller cannot take this task's commands or fails in reset (the world is closed then)."""

    def __init__(
        self,
        scenario: LoadedScenario,
        controller,
        *,
        seed: int | np.random.SeedSequence,
        gui: bool = False,
        task_class=None,
    ):
        self.scenario = scenario
        self.controller = controller
        rate = controller.rate_hz
        self.substeps = round(PHYSICS_RATE_HZ / rate)
        if abs(self.substeps * rate - PHYSICS_RATE_HZ) > 1e-9:
            raise ValueError(f"{controller.name}: rate {rate} Hz does not divide the physics rate")
        self.n_samples = round(scenario.spec.duration * rate)
        self.samples_done = 0
        kind = scenario.kind_spec
        task_class = kind.entry("task") if task_class is None else task_class  # benchmarks substitute a subclass
        if controller.command_kind not in task_class.command_kinds:
            accepted = ", ".join(sorted(task_class.command_kinds))
            raise ControllerFailed(
                f"{controller.name} commands {controller.command_kind}; {kind.name} tasks take {accepted}"
            )
        for field, message in getattr(controller.params, "task_problems", lambda _: [])(scenario.spec):
            raise ControllerFailed(f"{controller.name}: {field}: {message}")
        seeds = seeds_for(seed)
        self.task: Task = task_class(
            scenario,
            controller,
            observations=controller.observations_for(kind.name),
            seeds=seeds,
            n_samples=self.n_samples,
            substeps=self.substeps,
            gui=gui,
        )
        self._guard = StateGuard(scenario.robot)
        try:
            controller.reset(seed=int(seeds["controller"].generate_state(1)[0]))
        except Exception as exc:
            self.task.close()
            raise ControllerFailed(f"controller {controller.name} failed in reset") from exc

    @property
    def sensors(self) -> dict[str, Sensor]:
        """The sensors built for this episode, by the observation they serve."""
        return self.task.sensors

    @property
    def trace(self) -> Trace:
        """The samples recorded so far."""
        return self.task.recorded(self.samples_done)

    @property
    def done(self) -> bool:
        return self.samples_done >= self.n_samples

    def step(self) -> None:
        """One control period: read, decide, act, record, advance the physics."""
        k = self.samples_done
        task, controller = self.task, self.controller
        t = k / controller.rate_hz
        state = task.world.joint_states()
        self._guard(state, t, speed_excused=lambda: task.speed_excused(state))
        observation = task.observe(k, t, state)
        try:
            command = controller.step(t, observation)
            check_command(command, controller.command_kind, self.scenario.robot.dof)
        except Exception as exc:
            raise ControllerFailed(f"controller {controller.name} failed at t = {t:.2f} s") from exc
        task.apply(command, state)
        task.record(k, t, state, command)
        task.advance(k)
        self.samples_done = k + 1

    def run(self) -> None:
        """Every remaining period, then the state guard once more on the final state."""
        while self.samples_done < self.n_samples:
            self.step()
        final_t = self.n_samples / self.controller.rate_hz
        state = self.task.world.joint_states()
        self._guard(state, final_t, speed_excused=lambda: self.task.speed_excused(state))

    def close(self) -> None:
        self.task.close()

    def __enter__(self) -> Episode:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
