"""run_episode: the only simulation loop. Scenario -> world + sensors -> controller -> world -> trace.

Timing: physics at 1 kHz; the controller runs every control period (10 ms at 100 Hz). Sample k of the
trace is taken at t_k = k / rate: the state read at t_k, the command the controller returned for it,
and the push forces applied during the physics step that starts at t_k.
"""

from __future__ import annotations

import math
import time
import traceback
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bench import controllers
from bench.controllers.base import Command, Controller, Observation
from bench.physics import PHYSICS_RATE_HZ
from bench.pushes import force_magnitude
from bench.scenario import LoadedScenario
from bench.sensors.contact import Patch
from bench.sensors.torque import TorqueSensor
from bench.trace import Trace
from bench.world import World

# Divergence guard (checked every control period): margins beyond the robot's own limits.
LIMIT_MARGIN_RAD = 0.05
SPEED_FACTOR = 3.0


class Diverged(Exception):
    """The simulation left its physical envelope; the message says how."""


class ControllerFailed(Exception):
    """The controller raised or returned an invalid command."""


class StateGuard:
    """Ends a run as diverged on a non-finite state, a joint beyond its limits or far too fast."""

    def __init__(self, robot):
        self.names = robot.joints
        self.lower = [lim.lower_rad - LIMIT_MARGIN_RAD for lim in robot.limits]
        self.upper = [lim.upper_rad + LIMIT_MARGIN_RAD for lim in robot.limits]
        self.speed_cap = [SPEED_FACTOR * lim.velocity_rad_s for lim in robot.limits]

    def __call__(self, state, t: float) -> None:
        for j, (q, qd) in enumerate(zip(state.q_rad.tolist(), state.qdot_rad_s.tolist(), strict=True)):
            name = self.names[j]
            if not (math.isfinite(q) and math.isfinite(qd)):
                raise Diverged(f"non-finite state of joint {name} at t = {t:.2f} s")
            if not self.lower[j] <= q <= self.upper[j]:
                raise Diverged(f"joint {name} at {q:.3f} rad, beyond its limits, at t = {t:.2f} s")
            if abs(qd) > self.speed_cap[j]:
                raise Diverged(
                    f"joint {name} at {qd:.2f} rad/s, over {SPEED_FACTOR:g}x its speed limit, at t = {t:.2f} s"
                )


@dataclass
class EpisodeResult:
    scenario: str
    controller: str
    seed: int
    status: str  # ok | failed | diverged | crashed | skipped
    error: str | None
    trace: Trace | None
    wall_time_s: float
    sim_time_s: float
    controller_info: dict[str, Any] = field(default_factory=dict)  # Controller.describe(), for the run record

    @property
    def real_time_factor(self) -> float | None:
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else None


def trace_columns(dof: int, n_pushes: int, extra_channels: tuple[str, ...], skin: bool = False) -> list[str]:
    """The trace's columns, in order (README, "Results"); with the skin, each push's patch on the sheet."""
    j = range(1, dof + 1)
    names = ["t", "fx", "fy", "fz", "px", "py", "pz"]
    names += [f"q{i}" for i in j] + [f"qd{i}" for i in j] + [f"q{i}_ref" for i in j]
    names += [f"tau{i}_true" for i in j] + [f"tau{i}_meas" for i in j] + [f"tau{i}_est" for i in j]
    names += [f"tau{i}_cmd" for i in j]
    for k in range(n_pushes):
        names += [f"f{k}x", f"f{k}y", f"f{k}z", f"p{k}x", f"p{k}y", f"p{k}z"]
        names += [f"tau{i}_true_push{k}" for i in j]
        if skin:
            names += [f"u{k}", f"v{k}", f"pressure{k}"]
    return names + list(extra_channels)


def _push_force(push, n_steps: int) -> _PushForce:
    """A push's force magnitudes on the physics grid, over its window only."""
    first = max(0, int(np.ceil(push.start * PHYSICS_RATE_HZ - 1e-6)))
    last = min(n_steps, int(np.ceil(push.end * PHYSICS_RATE_HZ - 1e-6)))
    t = np.arange(first, max(first, last)) / PHYSICS_RATE_HZ
    forces = force_magnitude(
        t,
        start=push.start,
        duration=push.duration,
        peak=push.peak,
        profile=push.profile,
        rise=push.rise_fraction,
        fall=push.fall_fraction,
    )
    return _PushForce(first, forces.tolist())


def seeds_for(seed: int) -> dict[str, np.random.SeedSequence]:
    """One independent seed sequence per random object of a run, derived from the scenario seed."""
    torque_sensor, controller, skin, taxels, ft = np.random.SeedSequence(seed).spawn(5)  # the first 4 as before
    return {"torque_sensor": torque_sensor, "controller": controller, "eit_skin": skin, "taxels": taxels, "ft": ft}


def run_episode(
    scenario: LoadedScenario,
    controller_name: str,
    *,
    seed: int | None = None,
    gui: bool = False,
    options: Mapping[str, Mapping[str, Any]] | None = None,
) -> EpisodeResult:
    """Run one scenario with one registered controller in a fresh world; never raises for a bad run.

    options: per-controller parameter overrides from the command line, applied over the scenario's own.
    """
    seed = scenario.spec.seed if seed is None else seed
    cls = controllers.get(controller_name)
    reason = cls.unsupported_reason(scenario.robot, scenario.kind)
    if reason is not None:
        return EpisodeResult(scenario.name, controller_name, seed, "skipped", reason, None, 0.0, 0.0)
    overrides = {**scenario.spec.controllers.get(controller_name, {}), **(options or {}).get(controller_name, {})}
    try:
        controller = controllers.make(controller_name, scenario.robot, overrides, scenario.sensor_profiles)
    except Exception as exc:
        error = f"controller {controller_name} could not be built: {exc}"
        return EpisodeResult(scenario.name, controller_name, seed, "failed", error, None, 0.0, 0.0)
    result = simulate(scenario, controller, seed=seed, gui=gui)
    result.controller_info = controller.describe()
    return result


def simulate(scenario: LoadedScenario, controller: Controller, *, seed: int, gui: bool = False) -> EpisodeResult:
    """Run one scenario with a controller instance (registered or not) in a fresh world."""
    start = time.perf_counter()
    loop = None
    status, error = "ok", None
    try:
        loop = _episode_loop_class(scenario.kind)(scenario, controller, seed, gui)
        loop.run()
    except Diverged as exc:
        status, error = "diverged", str(exc)
    except ControllerFailed as exc:
        status, error = "failed", f"{exc}: {exc.__cause__!r}" if exc.__cause__ else str(exc)
    except Exception as exc:  # a bench bug must not take the suite down; it is reported as crashed
        status, error = "crashed", "".join(traceback.format_exception_only(exc)).strip()
    finally:
        if loop is not None:
            loop.close()
    wall = time.perf_counter() - start
    if loop is None:
        return EpisodeResult(scenario.name, controller.name, seed, status, error, None, wall, 0.0)
    trace = loop.trace.head(loop.samples_done)
    return EpisodeResult(
        scenario.name, controller.name, seed, status, error, trace, wall, loop.samples_done / controller.rate_hz
    )


def check_command(command: Command, declared_kind: str, dof: int) -> None:
    """Reject a command of another kind than declared, or not dof finite numbers (the controller failed)."""
    if command.kind != declared_kind:
        raise TypeError(f"command kind {command.kind!r}, declared {declared_kind!r}")
    values = command.values
    if values.shape != (dof,) or not all(math.isfinite(v) for v in values.tolist()):
        raise ValueError(f"command values must be {dof} finite numbers, got {command.values!r}")


def _episode_loop_class(kind: str) -> type:
    """The episode loop of a scenario kind."""
    if kind == "contact":
        from bench.contact_runner import ContactEpisodeLoop

        return ContactEpisodeLoop
    return _EpisodeLoop


@dataclass(frozen=True)
class _PushForce:
    """One push on the physics grid: its first step and its force magnitudes (N) over its window."""

    first_step: int
    forces: list[float]

    def at(self, step: int) -> float:
        j = step - self.first_step
        return self.forces[j] if 0 <= j < len(self.forces) else 0.0

    def window(self, first_step: int, n_steps: int) -> list[float]:
        """The forces of steps first_step .. first_step + n_steps - 1 (0 outside the push)."""
        j = first_step - self.first_step
        if j >= 0 and j + n_steps <= len(self.forces):
            return self.forces[j : j + n_steps]
        return [self.at(step) for step in range(first_step, first_step + n_steps)]


class _EpisodeLoop:
    """State of one episode; `run` advances it sample by sample so a failure keeps the trace so far."""

    def __init__(self, scenario: LoadedScenario, controller: Controller, seed: int, gui: bool):
        self.scenario = scenario
        self.controller = controller
        self.robot = scenario.robot
        self.samples_done = 0
        rate = controller.rate_hz
        self.substeps = round(PHYSICS_RATE_HZ / rate)
        if abs(self.substeps * rate - PHYSICS_RATE_HZ) > 1e-9:
            raise ValueError(f"{controller.name}: rate {rate} Hz does not divide the physics rate")
        self.n_samples = round(scenario.spec.duration * rate)
        pushes = scenario.spec.pushes
        seeds = seeds_for(seed)
        self.skin = None
        if "eit_skin" in controller.observations:
            from bench.sensors.eit_skin import EITSkin, skin_model_for

            self.skin = EITSkin(skin_model_for(self.robot), np.random.default_rng(seeds["eit_skin"]))
        self.taxels = None
        if "taxels" in controller.observations:
            from bench.sensors.taxels import taxel_array_for

            self.taxels = taxel_array_for(self.robot, np.random.default_rng(seeds["taxels"]))
        self.sheet = None
        if self.skin is not None or self.taxels is not None:
            from bench.sensors.eit_skin import sheet_of

            self.sheet = sheet_of(self.robot)
        self._wants_dynamics = "dynamics" in controller.observations
        self.torque_sensor = None
        if "joint_torque" in controller.observations:
            rng = np.random.default_rng(seeds["torque_sensor"])
            self.torque_sensor = TorqueSensor(scenario.torque_profile, self.robot.dof, rng)
        self.pushes = [_push_force(p, self.n_samples * self.substeps) for p in pushes]
        # The pushes acting at some physics step of each control period, found once.
        self._acting: list[list[int]] = [[] for _ in range(self.n_samples)]
        for i, push in enumerate(self.pushes):
            last = push.first_step + len(push.forces) - 1
            for k in range(push.first_step // self.substeps, min(last // self.substeps + 1, self.n_samples)):
                self._acting[k].append(i)
        self._guard = StateGuard(self.robot)
        self._allocate_trace(len(pushes))
        self.world = World(self.robot, gui=gui, torque_control=controller.command_kind == "joint_torque")
        self.contacts = [self.world.contact_geometry(p.location, p.direction_deg) for p in pushes]
        try:
            controller.reset(seed=int(seeds["controller"].generate_state(1)[0]))
        except Exception as exc:
            self.world.close()
            raise ControllerFailed(f"controller {controller.name} failed in reset") from exc

    def _allocate_trace(self, n_pushes: int) -> None:
        """One matrix, a row per sample; the trace's columns are views of it, written by column groups."""
        dof = self.robot.dof
        names = trace_columns(dof, n_pushes, self.controller.extra_channels, skin=self.sheet is not None)
        self._rows = np.full((self.n_samples, len(names)), np.nan)
        self.trace = Trace({name: self._rows[:, i] for i, name in enumerate(names)})
        first_of = {name: i for i, name in enumerate(names)}
        self._slices = {
            key: slice(first_of[first], first_of[first] + dof)
            for key, first in (
                ("q", "q1"),
                ("qd", "qd1"),
                ("q_ref", "q1_ref"),
                ("tau_true", "tau1_true"),
                ("tau_meas", "tau1_meas"),
                ("tau_est", "tau1_est"),
                ("tau_cmd", "tau1_cmd"),
            )
        }
        self._push_slices = [slice(first_of[f"f{i}x"], first_of[f"f{i}x"] + 6 + dof) for i in range(n_pushes)]
        self._extra_index = {name: first_of[name] for name in self.controller.extra_channels}
        if self.sheet is not None:
            self._skin_index = [[first_of[f"{c}{i}"] for c in ("u", "v", "pressure")] for i in range(n_pushes)]
        for columns in self._push_slices:  # forces and torques are 0 where a push does not act; points nan
            self._rows[:, columns.start : columns.start + 3] = 0.0
            self._rows[:, columns.start + 6 : columns.stop] = 0.0
        self._rows[:, 1:4] = 0.0

    def close(self) -> None:
        self.world.close()

    def run(self) -> None:
        for k in range(self.n_samples):
            self._tick(k)
            self.samples_done = k + 1
        self._guard(self.world.joint_states(), self.n_samples / self.controller.rate_hz)

    def _tick(self, k: int) -> None:
        t = k / self.controller.rate_hz
        state = self.world.joint_states()
        self._guard(state, t)
        tau_meas = None
        if self.torque_sensor is not None:
            raw = self.world.gravity_torque(state.q_rad) - state.applied_torque_nm
            tau_meas = self.torque_sensor.read(t, raw)
        skin_frame, skin_new, taxel_frame, taxel_new = None, False, None, False
        if self.sheet is not None:
            patches = self._patches(k)
            if self.skin is not None:
                skin_frame, skin_new = self.skin.read(t, patches)
            if self.taxels is not None:
                taxel_frame, taxel_new = self.taxels.read(t, patches)
        dynamics = self.world.dynamics(state.q_rad, state.qdot_rad_s) if self._wants_dynamics else None
        observation = Observation(
            t,
            state.q_rad,
            state.qdot_rad_s,
            joint_torque_nm=tau_meas,
            skin_frame_v=skin_frame,
            skin_frame_new=skin_new,
            taxel_frame_v=taxel_frame,
            taxel_frame_new=taxel_new,
            dynamics=dynamics,
        )
        try:
            command = self.controller.step(t, observation)
            self._check_command(command)
        except Exception as exc:
            raise ControllerFailed(f"controller {self.controller.name} failed at t = {t:.2f} s") from exc
        if command.kind == "joint_torque":
            self.world.command_torques(command.values)
        else:
            self.world.hold(command.values, state.q_rad, 1.0 / self.controller.rate_hz)
        self._record(k, t, state, tau_meas, command)
        pushes = [(self.contacts[i], self.pushes[i]) for i in self._acting[k]]
        self.world.advance(pushes, k * self.substeps, self.substeps)

    def _patches(self, k: int) -> list:
        """The contact patches on the skin-covered section of the pushes acting at sample k (seen by the EIT
        skin and the taxel array alike); their truth is recorded."""
        step = k * self.substeps
        patches = []
        row = self._rows[k]
        for i in self._acting[k]:
            force_n = self.pushes[i].at(step)
            if force_n == 0.0:
                continue
            push = self.scenario.spec.pushes[i]
            patch = Patch.of_push(self.sheet, push.location, push.direction_deg, force_n, push.contact_radius)
            patches.append(patch)
            row[self._skin_index[i]] = (patch.u_m, patch.v_m, patch.pressure_pa)
        return patches

    def _check_command(self, command: Command) -> None:
        check_command(command, self.controller.command_kind, self.robot.dof)

    def _record(self, k: int, t: float, state, tau_meas, command: Command) -> None:
        """Write sample k: one row of the trace matrix, by contiguous column groups."""
        row = self._rows[k]
        row[0] = t
        step = k * self.substeps
        active = [i for i in self._acting[k] if self.pushes[i].at(step) != 0.0]
        if active:
            truths = self.world.pushes_in_world([(self.contacts[i], self.pushes[i].at(step)) for i in active])
            for i, (force, point, tau) in zip(active, truths, strict=True):
                row[self._push_slices[i]] = [*force, *point, *tau]
            if len(truths) == 1:
                row[1:4] = truths[0][0]
                row[self._slices["tau_true"]] = truths[0][2]
            else:
                row[1:4] = np.sum([force for force, _, _ in truths], axis=0)
                row[self._slices["tau_true"]] = np.sum([tau for _, _, tau in truths], axis=0)
            row[4:7] = truths[0][1]  # where several act, the lowest index's contact point
        else:
            row[self._slices["tau_true"]] = 0.0
        row[self._slices["q"]] = state.q_rad
        row[self._slices["qd"]] = state.qdot_rad_s
        if command.kind == "joint_torque":
            row[self._slices["tau_cmd"]] = self.world.applied_torques_nm  # as clipped and issued
            if command.reference_rad is not None:
                row[self._slices["q_ref"]] = command.reference_rad
        else:
            row[self._slices["q_ref"]] = command.values
        if tau_meas is not None:
            row[self._slices["tau_meas"]] = tau_meas
        if command.tau_est_nm is not None:
            row[self._slices["tau_est"]] = command.tau_est_nm
        for name, value in command.extras.items():
            row[self._extra_index[name]] = value
