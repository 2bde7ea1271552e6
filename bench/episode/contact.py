"""The contact task (Wang and Li 2010): the arm in torque mode presses a human-skin body with its tool and follows
a path on it, sensed by the tool's F/T sensor and tactile pad.

The F/T sensor is read every control period; the pad's frames come at its own rate. Ground truth (normal force,
contact point, the skin's indentation and the contact patch) is read from the world at every sample; the F/T
and pad channels are nan where the controller declared no such sensor.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping
from typing import ClassVar

import numpy as np

from bench.episode.guards import Diverged
from bench.episode.loop import Task
from bench.sensors.pad import pad_grid, pad_patch
from bench.sim.contact_world import PATH_DIRECTION, SURFACE_NORMAL_UP, ContactWorld
from bench.sim.interface import Command, Observation
from bench.sim.physics import JointStates
from bench.sim.trace import Trace, contact_trace_columns
from bench.spec.contact import ContactPlan
from bench.spec.skin_body import resolve_skin

TOUCH_FORCE_N = 0.1  # below this normal force the pad sees no patch (numerical contact chatter)
# A contact law that oscillates is a failed run, not a result (the stability check at validation is a necessary
# condition only: it leaves the body's and the arm's own dynamics out). Judged after the first contact has had
# OSCILLATION_SETTLE_S to settle: over any OSCILLATION_WINDOW_S, the true force's error from the desired force
# swinging (max - min) by more than the desired force itself, at least OSCILLATION_MIN_N.
OSCILLATION_SETTLE_S = 1.0
OSCILLATION_WINDOW_S = 0.5
OSCILLATION_MIN_N = 1.0


class ContactTask(Task):
    """Wang and Li's contact experiments: press, hold a normal force, follow the path."""

    command_kinds = frozenset({"joint_torque"})
    sensor_for: ClassVar[Mapping[str, str]] = {"ft": "ft", "taxels": "pad"}

    def __init__(self, scenario, controller, **kwargs):
        super().__init__(scenario, controller, **kwargs)
        spec = scenario.spec
        self.tool = self.robot.tool
        self.grid = pad_grid(self.tool.pad)
        cells = self.grid.n_cells if "taxels" in self.observations else 0
        names = contact_trace_columns(self.robot.dof, controller.extra_channels, cells)
        self.trace = Trace.allocate(names, self.n_samples)
        self._column = {name: i for i, name in enumerate(names)}
        self._pad_columns = slice(len(names) - cells, len(names)) if cells else None
        self.skin_body = resolve_skin(spec.skin)
        self.world = ContactWorld(
            self.robot,
            self.skin_body,
            approach_gap_m=spec.task.approach_gap_m,
            path_length_m=spec.task.path_length_m,
            gui=self.gui,
        )
        try:
            self.build_sensors(tool_com_m=self.world.physics.com_offset_local(self.world.tool_link))
        except BaseException:
            self.world.close()
            raise
        self.ft = self.sensors.get("ft")
        self.pad = self.sensors.get("taxels")
        self._wants_dynamics = "dynamics" in self.observations
        self._wants_task = "task" in self.observations
        self.plan = ContactPlan(spec.task, self.world.path_start_m, PATH_DIRECTION, -SURFACE_NORMAL_UP)
        self._now: tuple = ()
        self._first_contact_s: float | None = None
        self._errors: deque[float] = deque(maxlen=max(2, round(OSCILLATION_WINDOW_S * controller.rate_hz)))

    def observe(self, k: int, t: float, state: JointStates) -> Observation:
        world = self.world
        origin, rotation = world.tool_pose()
        truth = world.contact_truth(origin, rotation)
        wrench = self.ft.read(t, (world.ft_reaction(), rotation))[0] if self.ft is not None else None
        patch = None
        if truth.normal_force_n >= TOUCH_FORCE_N:
            point_tool = rotation.T @ (truth.point_m - origin)
            patch = pad_patch(
                self.tool, point_tool, truth.normal_force_n, truth.indentation_m, self.grid, self.skin_body
            )
        frame, frame_new = (
            self.pad.read(t, [patch] if patch is not None else []) if self.pad is not None else (None, False)
        )
        reference = self.plan.at(t)
        self._now = (truth, wrench, rotation, reference, frame, patch)
        return Observation(
            t,
            state.q_rad,
            state.qdot_rad_s,
            taxel_frame_v=frame,
            taxel_frame_new=frame_new,
            taxel_frame_cells=self.pad.frame_cells if self.pad is not None else None,
            dynamics=world.tool_dynamics(state.q_rad, state.qdot_rad_s) if self._wants_dynamics else None,
            ft_wrench=wrench,
            task=reference if self._wants_task else None,
        )

    def apply(self, command: Command, state: JointStates) -> None:
        self.world.command_torques(command.values)

    def _check_oscillation(self, t: float, error_n: float, desired_n: float, touching: bool) -> None:
        """Raise Diverged when the force law oscillates (see OSCILLATION_SETTLE_S)."""
        if self._first_contact_s is None:
            if not touching:
                return
            self._first_contact_s = t
        if t - self._first_contact_s < OSCILLATION_SETTLE_S:
            return
        self._errors.append(error_n)
        if len(self._errors) < self._errors.maxlen:
            return
        swing = max(self._errors) - min(self._errors)
        if swing > max(desired_n, OSCILLATION_MIN_N):
            raise Diverged(
                f"the contact force law oscillates: the normal force's error swings {swing:.1f} N within "
                f"{OSCILLATION_WINDOW_S:g} s around a desired {desired_n:g} N, at t = {t:.2f} s"
            )

    def record(self, k: int, t: float, state: JointStates, command: Command) -> None:
        truth, wrench, rotation, reference, frame, patch = self._now
        self._check_oscillation(
            t, truth.normal_force_n - reference.force_n, reference.force_n, truth.normal_force_n >= TOUCH_FORCE_N
        )
        dof = self.robot.dof
        row = {"t": t, "fd_n": reference.force_n, "fn_true_n": truth.normal_force_n}
        applied = self.world.applied_torques_nm
        for i in range(dof):
            row[f"q{i + 1}"] = state.q_rad[i]
            row[f"qd{i + 1}"] = state.qdot_rad_s[i]
            row[f"tau{i + 1}_cmd"] = applied[i]
            if command.reference_rad is not None:
                row[f"q{i + 1}_ref"] = command.reference_rad[i]
            if command.tau_est_nm is not None:
                row[f"tau{i + 1}_est"] = command.tau_est_nm[i]
        row.update(zip(("tip_x", "tip_y", "tip_z"), truth.point_m.tolist(), strict=True))
        row.update(zip(("ref_x", "ref_y", "ref_z"), reference.point_m.tolist(), strict=True))
        row["path_s_m"] = float((truth.point_m - self.plan.start) @ self.plan.direction)
        row["path_error_m"] = float((truth.point_m - reference.point_m) @ self.plan.direction)
        if wrench is not None:
            force_world = rotation @ wrench[:3]
            row["fn_ft_n"] = float(-(force_world @ self.plan.normal))  # the skin pushes back against its inward normal
            row.update(zip(("ft_fx", "ft_fy", "ft_fz", "ft_mx", "ft_my", "ft_mz"), wrench.tolist(), strict=True))
        row["skin_indent_m"] = truth.indentation_m
        row["patch_radius_m"] = patch.radius_m if patch is not None else 0.0
        row["patch_pressure_pa"] = patch.pressure_pa if patch is not None else 0.0
        if frame is not None:
            pressed = frame > self.pad.profile.press_threshold_v
            row["pad_pressed_cells"] = float(np.count_nonzero(pressed))
            row["pad_voltage_sum_v"] = float(frame[pressed].sum())
            row["pad_max_cell_v"] = float(frame.max()) if frame.size else 0.0
        row.update(command.extras)
        values = self.trace.rows[k]
        for name, value in row.items():
            values[self._column[name]] = value
        if frame is not None and self._pad_columns is not None:
            values[self._pad_columns] = frame

    def advance(self, k: int) -> None:
        self.world.advance_contact(self.substeps)
