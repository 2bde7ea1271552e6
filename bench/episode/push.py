"""The push task: scripted human pushes on the robot's link, sensed by the sensors the controller declared.

A scripted push is an ideal force source (bench.sim.world): its force magnitudes are laid out once on the
physics grid, over its window only, and applied every physics step. A hand push (bench.episode.hand) fills its
window period by period from the contact point's state. The EIT skin and the taxel array see the
same contact patches (bench.sensors.contact); the joint-torque sensor sees g(q) minus the motor torque, which is
+J^T F for the held arm. Ground truth (force, contact point, joint torque per push and in total) is written
for every sample after the fact, all samples at once, from the recorded poses and the chain's kinematics
(bench.sim.kinematics), when the trace is read: nothing of it runs per period.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from bench.episode.hand import HandPush
from bench.episode.loop import Task
from bench.sensors.contact import Patch, PatchSite, sheet_of
from bench.sim.interface import Command, Observation, floats_of
from bench.sim.kinematics import ChainFrames, push_truth
from bench.sim.physics import JointStates
from bench.sim.trace import Trace, push_trace_columns
from bench.sim.world import ContactGeometry, World
from bench.spec.pushes import force_magnitude
from bench.util.constants import PHYSICS_RATE_HZ, SATURATED_SAMPLES, SATURATION_SHARE

MAX_PREPARED_GROUP = 4  # pushes pressing together whose every part the skin builds at setup (15 sets at most)

# The per-joint column groups of a push trace: key -> the first joint's column.
JOINT_GROUPS = (
    ("q", "q1"),
    ("qd", "qd1"),
    ("q_ref", "q1_ref"),
    ("tau_true", "tau1_true"),
    ("tau_meas", "tau1_meas"),
    ("tau_est", "tau1_est"),
    ("tau_cmd", "tau1_cmd"),
    ("tau_motor", "tau1_motor"),
)


@dataclass(frozen=True)
class PushForce:
    """One push on the physics grid: its first step and its force magnitudes (N) over its window."""

    first_step: int
    forces: list[float]

    @classmethod
    def of(cls, push, n_steps: int) -> PushForce:
        """The push's scripted force magnitudes at the physics steps of its window (within n_steps); a hand
        push's are 0 until each period sets them (`hold`)."""
        first = max(0, int(np.ceil(push.start * PHYSICS_RATE_HZ - 1e-6)))
        last = min(n_steps, int(np.ceil(push.end * PHYSICS_RATE_HZ - 1e-6)))
        if push.is_hand:
            return cls(first, [0.0] * max(0, last - first))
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
        return cls(first, forces.tolist())

    def at(self, step: int) -> float:
        j = step - self.first_step
        return self.forces[j] if 0 <= j < len(self.forces) else 0.0

    def hold(self, first_step: int, n_steps: int, force_n: float) -> None:
        """Set the force of steps first_step .. first_step + n_steps - 1 within the window (a zero-order hold)."""
        j = first_step - self.first_step
        lo, hi = max(0, j), min(len(self.forces), j + n_steps)
        if hi > lo:
            self.forces[lo:hi] = [force_n] * (hi - lo)

    def window(self, first_step: int, n_steps: int) -> list[float]:
        """The forces of steps first_step .. first_step + n_steps - 1 (0 outside the push)."""
        j = first_step - self.first_step
        if j >= 0 and j + n_steps <= len(self.forces):
            return self.forces[j : j + n_steps]
        return [self.at(step) for step in range(first_step, first_step + n_steps)]


class PushTask(Task):
    """Pushes on the link; the arm position-controlled (a joint reference per period) or torque-controlled."""

    sensor_for: ClassVar[Mapping[str, str]] = {
        "joint_torque": "joint_torque",
        "eit_skin": "eit_skin",
        "taxels": "taxels",
    }

    def __init__(self, scenario, controller, **kwargs):
        super().__init__(scenario, controller, **kwargs)
        pushes = scenario.spec.pushes
        self.build_sensors()
        self.torque_sensor = self.sensors.get("joint_torque")
        self.skin = self.sensors.get("eit_skin")
        self.taxels = self.sensors.get("taxels")
        self.sheet = sheet_of(self.robot) if self.skin is not None or self.taxels is not None else None
        self._wants_dynamics = "dynamics" in self.observations
        self.pushes = [PushForce.of(p, self.n_samples * self.substeps) for p in pushes]
        # The pushes acting at some physics step of each control period, found once.
        self._acting: list[list[int]] = [[] for _ in range(self.n_samples)]
        periods = []  # per push, the periods it acts in
        for i, push in enumerate(self.pushes):
            last = push.first_step + len(push.forces) - 1
            periods.append(range(push.first_step // self.substeps, min(last // self.substeps + 1, self.n_samples)))
            for k in periods[i]:
                self._acting[k].append(i)
        self.hands = {i: HandPush(p, periods[i], controller.rate_hz) for i, p in enumerate(pushes) if p.is_hand}
        self._acting_hands = [[(i, self.hands[i]) for i in acting if i in self.hands] for acting in self._acting]
        self._allocate_trace(len(pushes))
        pose = scenario.spec.initial_pose_deg
        self.world = World(
            self.robot,
            gui=self.gui,
            torque_control=controller.command_kind == "joint_torque",
            initial_q_rad=None if pose is None else np.deg2rad(pose),
        )
        self.contacts = [
            self.world.contact_geometry(p.location, p.direction_deg, p.shear_deg, p.tilt_deg) for p in pushes
        ]
        self._normal = [p.normal_fraction for p in pushes]
        self._period_s = 1.0 / controller.rate_hz
        self._tau_meas = None
        self._patches: list[tuple[int, Patch]] = []
        self._patch_of: dict[int, tuple[float, Patch]] = {}  # push -> (its normal force, its patch), the latest
        self._sites: dict[int, PatchSite] = {}  # push -> where its patch lies (bench.sensors.contact.PatchSite)
        self._effort = [SATURATION_SHARE * lim.effort_nm for lim in self.robot.limits]
        self._effort_limit = [lim.effort_nm for lim in self.robot.limits]  # a push beyond it no motor can hold
        self._least_effort = min(self._effort)
        self._least_effort_limit = min(self._effort_limit)
        self._speed_cap = [lim.velocity_rad_s for lim in self.robot.limits]
        self._saturated = [0] * self.robot.dof  # consecutive samples each joint's motor was overpowered
        self._coasting = False  # overpowered, until every joint is back under its speed limit
        # the latest sample's pose and acting pushes (index, force); their contacts stay in self.contacts until the
        # next period's hands turn them, after the state guard that may ask for these pushes' torques
        self._drive: tuple[list[float], list[tuple[int, float]]] | None = None
        self._truth_done = 0  # samples before it have their ground truth written (_write_truth)
        self._periods = periods
        self._levers = self._lever_bounds()
        if self.skin is not None:
            self.skin.prepare(self._skin_patch_sets())
        if self.hands:  # numba's import and the hand kernel's load: at setup, not in the hands' first period
            from bench.episode.hand_kernel import prepare

            prepare(self.world.kinematics)

    def _allocate_trace(self, n_pushes: int) -> None:
        """The trace over one matrix, a row per sample, written by contiguous column groups."""
        dof = self.robot.dof
        names = push_trace_columns(
            dof, n_pushes, self.controller.extra_channels, skin=self.sheet is not None, hands=tuple(self.hands)
        )
        self.trace = Trace.allocate(names, self.n_samples)
        self._rows = self.trace.rows
        first_of = {name: i for i, name in enumerate(names)}
        self._slices = {key: slice(first_of[first], first_of[first] + dof) for key, first in JOINT_GROUPS}
        self._push_slices = [slice(first_of[f"f{i}x"], first_of[f"f{i}x"] + 6 + dof) for i in range(n_pushes)]
        self._extra_index = {name: first_of[name] for name in self.controller.extra_channels}
        self._hand_first = {i: first_of[f"hand{i}_target_m"] for i in self.hands}  # its four columns in a row
        if self.sheet is not None:
            self._skin_index = [[first_of[f"{c}{i}"] for c in ("u", "v", "pressure")] for i in range(n_pushes)]
        # The per-period columns t, f, p and the joint groups are contiguous, in this order: one slice a sample.
        expected = ["t", "fx", "fy", "fz", "px", "py", "pz"]
        for _, first in JOINT_GROUPS:
            expected += [first.replace("1", str(j), 1) for j in range(1, dof + 1)]
        if names[: len(expected)] != expected:
            raise AssertionError(f"push trace columns out of the per-period order: {names[: len(expected)]}")
        self._period_columns = len(expected)
        self._no_force, self._no_point, self._no_torque = [0.0] * 3, [np.nan] * 3, [0.0] * dof
        self._no_joints = [np.nan] * dof  # a group the sample does not have (e.g. tau_meas without the sensor)
        for columns in self._push_slices:  # forces and torques are 0 where a push does not act; points nan
            self._rows[:, columns.start : columns.start + 3] = 0.0
            self._rows[:, columns.start + 6 : columns.stop] = 0.0
        self._rows[:, 1:4] = 0.0

    def observe(self, k: int, t: float, state: JointStates) -> Observation:
        if self.hands:
            self._drive_hands(k, state)
        tau_meas = self._tau_meas = None
        if self.torque_sensor is not None:
            raw = self.world.joint_torque_stimulus_floats(state.q_list, state.applied_torque_list)
            tau_meas, _ = self.torque_sensor.read(t, raw)
            self._tau_meas = self.torque_sensor.reading_floats
        skin_frame, skin_new, taxel_frame, taxel_new, taxel_cells = None, False, None, False, None
        if self.sheet is not None:
            patches = self._patches_at(k)
            if self.skin is not None:
                skin_frame, skin_new = self.skin.read(t, patches)
            if self.taxels is not None:
                taxel_frame, taxel_new = self.taxels.read(t, patches)
                taxel_cells = self.taxels.frame_cells
        dynamics = self.world.dynamics(state.q_rad, state.qdot_rad_s) if self._wants_dynamics else None
        # positional, in Observation's field order (t_s .. dynamics): a third cheaper than by keyword, per period
        return Observation(
            t, state.q_rad, state.qdot_rad_s, tau_meas, skin_frame, skin_new,
            taxel_frame, taxel_new, taxel_cells, dynamics,
        )  # fmt: skip

    def _drive_hands(self, k: int, state: JointStates) -> None:
        """Each acting hand's force for period k, from its contact point's state now, held over the period's
        steps along the hand's world direction d0 (its link-frame direction turned to the pose now)."""
        contacts, first_step = self.contacts, k * self.substeps
        q, qdot = tuple(state.q_list), tuple(state.qdot_list)
        for i, hand in self._acting_hands[k]:
            contact = contacts[i]
            if hand.chain is None:  # p0 and d0: the contact point and its direction at the hand's first sample
                hand.start(self.world.kinematics, contact.point_list, contact.direction_list, q)
            force, direction = hand.sample(k, q, qdot)
            contacts[i] = ContactGeometry(contact.point_local, contact.point_from_com, direction, contact.point_list)
            hand.directions.append(direction)  # the link-frame direction of d0 this period
            self.pushes[i].hold(first_step, self.substeps, force)

    def _patches_at(self, k: int) -> list[Patch]:
        """The contact patches on the skin-covered section of the pushes acting at sample k (seen by the EIT
        skin and the taxel array alike); their truth is recorded with the sample."""
        step = k * self.substeps
        self._patches = []
        for i in self._acting[k]:
            force_n = self.pushes[i].at(step)
            if force_n == 0.0:
                continue
            normal_n = force_n * self._normal[i]  # a pressure sensor sees the force's normal part only
            cached = self._patch_of.get(i)
            if cached is None or cached[0] != normal_n:  # within a push's plateau the patch stays the same
                cached = self._patch_of[i] = (normal_n, self._patch_site(i).patch(normal_n))
            self._patches.append((i, cached[1]))
        return [patch for _, patch in self._patches]

    def _skin_patch_sets(self) -> list[list[Patch]]:
        """The sets of patches the skin's frames may see, for the skin to build ahead (EITSkin.prepare): per
        distinct group of pushes with a force at some period's first step (a hand's always counts), the group and
        each part of it (a push whose film response is still zero, or a hand that lets go, leaves the others
        pressing); a group of more than MAX_PREPARED_GROUP pushes, itself and each push alone."""
        seen: dict[tuple[int, ...], None] = {}
        for k, acting in enumerate(self._acting):
            step = k * self.substeps
            pressing = tuple(
                i for i in acting if self._normal[i] > 0.0 and (i in self.hands or self.pushes[i].at(step) != 0.0)
            )
            if len(pressing) <= MAX_PREPARED_GROUP:
                sizes = range(1, len(pressing) + 1)
                seen.update(dict.fromkeys(part for size in sizes for part in itertools.combinations(pressing, size)))
            else:
                seen.update(dict.fromkeys([pressing, *((i,) for i in pressing)]))
        return [[self._patch_site(i).patch(1.0) for i in pressing] for pressing in seen]

    def _patch_site(self, i: int) -> PatchSite:
        """Push i's patch site on the sheet, found once (its place and size do not change, only its force)."""
        site = self._sites.get(i)
        if site is None:
            push = self.scenario.spec.pushes[i]
            site = self._sites[i] = PatchSite.of_push(
                self.sheet, push.location, push.direction_deg, push.contact_radius, i
            )
        return site

    def apply(self, command: Command, state: JointStates) -> None:
        if command.kind == "joint_torque":
            self.world.command_torques(command.values)
        else:
            self.world.hold(command.values, state.q_list, self._period_s)

    def record(self, k: int, t: float, state: JointStates, command: Command) -> None:
        """Write sample k: one row of the trace matrix, its per-period columns (t to tau_motor) as one slice."""
        row = self._rows[k]
        step = k * self.substeps
        active = []
        for i in self._acting[k]:
            force_n = self.pushes[i].at(step)
            if force_n != 0.0:
                active.append((i, force_n))
        q, qdot = state.q_list, state.qdot_list
        if command.kind == "joint_torque":
            motor = self.world.applied_torques  # as clipped and issued
            tau_cmd = motor
            q_ref = self._no_joints if command.reference_rad is None else floats_of(command.reference_rad)
        else:
            motor = state.applied_torque_list  # the velocity motor's torque, as PyBullet applied it
            tau_cmd = self._no_joints
            q_ref = floats_of(command.values)
        tau_meas = self._no_joints if self._tau_meas is None else self._tau_meas
        tau_est = self._no_joints if command.tau_est_nm is None else floats_of(command.tau_est_nm)
        # the ground truth's columns (force, point, tau_true) are written after the fact (_write_truth)
        row[: self._period_columns] = [
            t, *self._no_force, *self._no_point, *q, *qdot, *q_ref, *self._no_torque, *tau_meas, *tau_est, *tau_cmd,
            *motor,
        ]  # fmt: skip
        if self.sheet is not None:
            for i, patch in self._patches:
                u, v, pressure = self._skin_index[i]
                row[u], row[v], row[pressure] = patch.u_m, patch.v_m, patch.pressure_pa
        self._drive = (q, active) if active else None
        self._track_overpowering(motor, qdot, self._drive_torque(motor) if active else None)
        for name, value in command.extras.items():
            row[self._extra_index[name]] = value

    def recorded(self, n: int) -> Trace:
        """The first n samples, their ground truth (_write_truth) and the hands' columns (target, its speed, the
        contact point's displacement and speed) written from their samples in one pass: off the per-period path."""
        self._write_truth(n)
        for i, hand in self.hands.items():
            if hand.samples:
                a, k = self._hand_first[i], hand.first_period
                self._rows[k : k + len(hand.samples), a : a + 4] = np.array(hand.samples)[:, 1:]
        return super().recorded(n)

    def _track_overpowering(self, motor: list[float], qdot: list[float], tau_push: list[float] | None) -> None:
        """Online: a joint whose motor stays saturated for SATURATED_SAMPLES samples while it moves the way the
        pushes drive it is overpowered, and so is one driven by a push torque beyond its motor's effort limit
        (which no command could hold, e.g. while a torque controller has not sensed it yet); from then until every
        joint is back under its speed limit the state guard lets its speed pass (the person overpowers the arm: an
        outcome, not a blown-up simulation). The `overpowered` metric counts the motor's saturation only."""
        if tau_push is None or max(map(abs, motor)) < self._least_effort:  # the usual sample: nothing to count
            if any(self._saturated):
                self._saturated = [0] * len(motor)
            unholdable = tau_push is not None and self._unholdable(qdot, tau_push)
        else:
            for j, (tau, qd, drive) in enumerate(zip(motor, qdot, tau_push, strict=True)):
                driven = qd * drive > 0.0
                self._saturated[j] = self._saturated[j] + 1 if driven and abs(tau) >= self._effort[j] else 0
            unholdable = self._unholdable(qdot, tau_push)
        if unholdable or max(self._saturated) >= SATURATED_SAMPLES:
            self._coasting = True
        elif self._coasting and all(abs(qd) <= cap for qd, cap in zip(qdot, self._speed_cap, strict=True)):
            self._coasting = False

    def _unholdable(self, qdot: list[float], tau_push: list[float]) -> bool:
        """Some joint driven by a push torque beyond its motor's effort limit, moving with it."""
        if max(map(abs, tau_push)) < self._least_effort_limit:  # the usual sample: no push torque near a limit
            return False
        return any(
            qd * drive > 0.0 and abs(drive) >= limit
            for qd, drive, limit in zip(qdot, tau_push, self._effort_limit, strict=True)
        )

    def speed_excused(self, state: JointStates) -> bool:
        """Asked only when a joint is over the guard's cap: overpowered (coasting), or becoming so, some joint's
        motor saturated now while the push of the last period drives that joint the way it moves. A stretch that
        does not reach SATURATED_SAMPLES ends the excuse, and a joint still too fast then is a blown-up run."""
        if self._coasting:
            return True
        if self._drive is None:
            return False
        tau_push = self._torque_of(*self._drive)
        motor = self.world.applied_torques if self.world.torque_control else state.applied_torque_list
        return any(
            qd * drive > 0.0 and (abs(tau) >= effort or abs(drive) >= limit)
            for tau, qd, drive, effort, limit in zip(
                motor, state.qdot_list, tau_push, self._effort, self._effort_limit, strict=True
            )
        )

    # -- the ground truth ----------------------------------------------------------------------------------------
    def _lever_bounds(self) -> list[float]:
        """Per push, a bound on |p - o_j| for every joint j over all poses: the chain's joint-to-joint distances
        from the first joint carrying the link, then to the contact point, each fixed on a rigid arm; so the acting
        pushes' joint torques are at most sum(force x bound) (inf where a joint does not carry the pushed link)."""
        kin = self.world.kinematics
        carriers = kin.link_movers
        if sorted(carriers) != list(range(self.robot.dof)):
            return [math.inf] * len(self.contacts)
        origins = kin.origins0[carriers]
        chain = float(np.sum(np.linalg.norm(np.diff(origins, axis=0), axis=1)))
        points = [kin.link_origin0 + kin.link_rotation0 @ c.point_local for c in self.contacts]
        return [chain + float(np.linalg.norm(point - origins[-1])) for point in points]

    def _drive_torque(self, motor: list[float]) -> list[float] | None:
        """The latest sample's push torques if the overpowering tracker needs them (a motor near its effort, or
        pushes whose torque bound reaches the least effort limit); None on the usual sample, where it does not."""
        q, acting = self._drive
        bound = sum(force_n * self._levers[i] for i, force_n in acting)
        if bound < self._least_effort_limit and max(map(abs, motor)) < self._least_effort:
            return None
        return self._torque_of(q, acting)

    def _torque_of(self, q: list[float], acting: list) -> list[float]:
        """The joint torques of pushes (index, force) at the pose q, as the trace's truth records them."""
        frames = self.world.kinematics.frames(np.array([q]))
        total = np.zeros(self.robot.dof)
        for i, force_n in acting:
            contact = self.contacts[i]
            total = total + push_truth(frames, np.array([force_n]), contact.direction_list, contact.point_list)[2][0]
        return total.tolist()

    def _write_truth(self, stop: int) -> None:
        """The ground truth of samples _truth_done .. stop - 1, all at once from the recorded poses: per acting
        push (a non-zero force at the period's first step) its force, contact point and joint torques; in the
        per-period columns their sums (in push order) and the lowest acting push's contact point."""
        first = self._truth_done
        if stop <= first:
            return
        self._truth_done = stop
        rows, kin = self._rows, self.world.kinematics
        acting = []  # per push: (its samples here, their forces, their link-frame directions)
        for i, push in enumerate(self.pushes):
            periods = self._periods[i]
            ks = np.arange(max(first, periods.start), min(stop, periods.stop))
            at = ks * self.substeps - push.first_step
            inside = (at >= 0) & (at < len(push.forces))
            forces = np.zeros(ks.size)
            forces[inside] = np.asarray(push.forces)[at[inside]]
            on = forces != 0.0
            if on.any():
                hand = self.hands.get(i)
                direction = (
                    np.asarray(hand.directions)[ks[on] - hand.first_period]
                    if hand is not None
                    else self.contacts[i].direction_list
                )
                acting.append((i, ks[on], forces[on], direction))
        if not acting:
            return
        samples = np.unique(np.concatenate([ks for _, ks, _, _ in acting]))
        frames = kin.frames(rows[samples, self._slices["q"]])
        tau_true = self._slices["tau_true"]
        for i, ks, forces, direction in acting:
            where = np.searchsorted(samples, ks)
            part = ChainFrames(*(f[where] for f in frames))
            force, point, torque = push_truth(part, forces, direction, self.contacts[i].point_list)
            rows[ks, self._push_slices[i]] = np.hstack([force, point, torque])
            rows[ks, 1:4] += force  # the per-period columns of these samples were written as 0 (and the point nan)
            rows[ks, tau_true] += torque
            unset = np.isnan(rows[ks, 4])
            rows[ks[unset], 4:7] = point[unset]

    def advance(self, k: int) -> None:
        pushes = [(self.contacts[i], self.pushes[i]) for i in self._acting[k]]
        self.world.advance(pushes, k * self.substeps, self.substeps)
