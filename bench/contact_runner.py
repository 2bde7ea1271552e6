"""The episode loop of contact tasks: scenario -> contact world + F/T + tactile pad -> controller -> world -> trace.

Same timing contract as push episodes (bench.runner): physics at 1 kHz, sample k at t_k = k / rate holds
the state read at t_k, the command returned for it and the truth at t_k. The F/T sensor is read every
control period; the pad's frames come at its own rate.
"""

from __future__ import annotations

import numpy as np

from bench.contact_task import ContactPlan
from bench.contact_world import PATH_DIRECTION, SURFACE_NORMAL_UP, ContactWorld
from bench.controllers.base import Controller, Observation
from bench.physics import PHYSICS_RATE_HZ
from bench.scenario import LoadedScenario
from bench.sensors.ft import FTSensor
from bench.sensors.pad import pad_grid, pad_patch
from bench.sensors.taxels import DEFAULT_TAXEL_PROFILE, TaxelArray
from bench.trace import Trace

TOUCH_FORCE_N = 0.1  # below this normal force the pad sees no patch (numerical contact chatter)


def contact_trace_columns(dof: int, extra_channels: tuple[str, ...]) -> list[str]:
    """The columns of a contact-task trace, in order (README, "Contact tasks")."""
    j = range(1, dof + 1)
    names = ["t"] + [f"q{i}" for i in j] + [f"qd{i}" for i in j] + [f"q{i}_ref" for i in j]
    names += [f"tau{i}_est" for i in j] + [f"tau{i}_cmd" for i in j]
    names += ["tip_x", "tip_y", "tip_z", "ref_x", "ref_y", "ref_z", "path_s_m", "path_error_m"]
    names += ["fd_n", "fn_true_n", "fn_ft_n", "ft_fx", "ft_fy", "ft_fz", "ft_mx", "ft_my", "ft_mz"]
    names += ["skin_indent_m", "patch_radius_m", "patch_pressure_pa", "pad_pressed_cells", "pad_voltage_sum_v"]
    return names + [name for name in extra_channels if name not in names]


class ContactEpisodeLoop:
    """State of one contact-task episode; `run` advances it sample by sample (a failure keeps the trace)."""

    def __init__(self, scenario: LoadedScenario, controller: Controller, seed: int, gui: bool):
        from bench.runner import ControllerFailed, StateGuard, seeds_for

        self.scenario = scenario
        self.controller = controller
        self.robot = scenario.robot
        spec = scenario.spec
        rate = controller.rate_hz
        self.substeps = round(PHYSICS_RATE_HZ / rate)
        if abs(self.substeps * rate - PHYSICS_RATE_HZ) > 1e-9:
            raise ValueError(f"{controller.name}: rate {rate} Hz does not divide the physics rate")
        self.n_samples = round(spec.duration * rate)
        self.samples_done = 0
        self._guard = StateGuard(self.robot)
        seeds = seeds_for(seed)
        tool = self.robot.tool
        self.tool = tool
        self.grid = pad_grid(tool.pad)
        self.pad = TaxelArray(self.grid, DEFAULT_TAXEL_PROFILE, np.random.default_rng(seeds["taxels"]))

        names = contact_trace_columns(self.robot.dof, controller.extra_channels)
        self.trace = Trace.allocate(names, self.n_samples)
        self.world = ContactWorld(
            self.robot,
            scenario.skin_body,
            approach_gap_m=spec.task.approach_gap_m,
            path_length_m=spec.task.path_length_m,
            gui=gui,
        )
        com = self.world.physics.com_offset_local(self.world.tool_link)
        self.ft = FTSensor(spec.sensors.ft, tool.mass_kg, com, np.random.default_rng(seeds["ft"]))
        self.plan = ContactPlan(spec.task, self.world.path_start_m, PATH_DIRECTION, -SURFACE_NORMAL_UP)
        try:
            controller.reset(seed=int(seeds["controller"].generate_state(1)[0]))
        except Exception as exc:
            self.world.close()
            raise ControllerFailed(f"controller {controller.name} failed in reset") from exc

    def close(self) -> None:
        self.world.close()

    def run(self) -> None:
        for k in range(self.n_samples):
            self._tick(k)
            self.samples_done = k + 1

    def _tick(self, k: int) -> None:
        from bench.runner import ControllerFailed, check_command

        t = k / self.controller.rate_hz
        world = self.world
        state = world.joint_states()
        self._guard(state, t)
        origin, rotation = world.tool_pose()
        truth = world.contact_truth(origin, rotation)
        wrench = self.ft.read(world.ft_reaction(), rotation)
        patches = []
        patch = None
        if truth.normal_force_n >= TOUCH_FORCE_N:
            point_tool = rotation.T @ (truth.point_m - origin)
            patch = pad_patch(self.tool, point_tool, truth.normal_force_n, truth.indentation_m, self.grid)
            patches.append(patch)
        frame, frame_new = self.pad.read(t, patches)
        reference = self.plan.at(t)
        observation = Observation(
            t,
            state.q_rad,
            state.qdot_rad_s,
            taxel_frame_v=frame,
            taxel_frame_new=frame_new,
            dynamics=world.tool_dynamics(state.q_rad, state.qdot_rad_s),
            ft_wrench=wrench,
            task=reference,
        )
        try:
            command = self.controller.step(t, observation)
            check_command(command, "joint_torque", self.robot.dof)  # contact tasks run the arm in torque mode
        except Exception as exc:
            raise ControllerFailed(f"controller {self.controller.name} failed at t = {t:.2f} s") from exc
        world.command_torques(command.values)
        self._record(k, t, state, truth, wrench, rotation, reference, frame, patch, command)
        world.advance_contact(self.substeps)

    def _record(self, k, t, state, truth, wrench, rotation, reference, frame, patch, command) -> None:
        tr = self.trace
        dof = self.robot.dof
        row = {"t": t, "fd_n": reference.force_n, "fn_true_n": truth.normal_force_n}
        for i in range(dof):
            row[f"q{i + 1}"] = state.q_rad[i]
            row[f"qd{i + 1}"] = state.qdot_rad_s[i]
            row[f"tau{i + 1}_cmd"] = self.world.applied_torques_nm[i]
            if command.reference_rad is not None:
                row[f"q{i + 1}_ref"] = command.reference_rad[i]
            if command.tau_est_nm is not None:
                row[f"tau{i + 1}_est"] = command.tau_est_nm[i]
        row.update(zip(("tip_x", "tip_y", "tip_z"), truth.point_m.tolist(), strict=True))
        row.update(zip(("ref_x", "ref_y", "ref_z"), reference.point_m.tolist(), strict=True))
        row["path_s_m"] = float((truth.point_m - self.plan.start) @ self.plan.direction)
        row["path_error_m"] = float((truth.point_m - reference.point_m) @ self.plan.direction)
        force_world = rotation @ wrench[:3]
        row["fn_ft_n"] = float(-(force_world @ self.plan.normal))  # the skin pushes back against its inward normal
        row.update(zip(("ft_fx", "ft_fy", "ft_fz", "ft_mx", "ft_my", "ft_mz"), wrench.tolist(), strict=True))
        row["skin_indent_m"] = truth.indentation_m
        row["patch_radius_m"] = patch.radius_m if patch is not None else 0.0
        row["patch_pressure_pa"] = patch.pressure_pa if patch is not None else 0.0
        pressed = frame > self.pad.profile.press_threshold_v
        row["pad_pressed_cells"] = float(np.count_nonzero(pressed))
        row["pad_voltage_sum_v"] = float(frame[pressed].sum())
        for name, value in row.items():
            tr[name][k] = value
        for name, value in command.extras.items():
            tr[name][k] = value
