"""World: one robot in one physics client, with scripted pushes applied at contact points on its link.

The person is an ideal force source: each push's force is applied every physics step, perpendicular to
the link, in the link frame (LINK_FRAME, so it turns with the link), at a point on the link's surface on
the side the hand comes from. Ground truth (world force, contact point, joint torque) is computed here.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from bench.sim.interface import Dynamics
from bench.sim.kinematics import ChainKinematics, push_truth
from bench.sim.physics import JointStates, Physics
from bench.spec.pushes import direction_in_link_frame
from bench.spec.robot import RobotDescriptor
from bench.util.vectors import rotate


class ContactGeometry(NamedTuple):
    """Where and which way one push acts, in the pushed link's URDF frame (a NamedTuple: a hand's contact is
    rebuilt with its new direction every period)."""

    point_local: np.ndarray  # contact point on the surface
    point_from_com: list[float]  # the same point relative to the link's COM (what LINK_FRAME wants)
    direction_list: list[float]  # the unit force direction, as floats for the per-step hot path
    point_list: list[float]  # point_local as floats

    @property
    def direction_local(self) -> np.ndarray:
        """The unit force direction."""
        return np.array(self.direction_list)


class World:
    """The robot, its motors (a position loop, or torque mode) and the pushes; closed deterministically."""

    def __init__(
        self,
        robot: RobotDescriptor,
        *,
        gui: bool = False,
        torque_control: bool = False,
        initial_q_rad: np.ndarray | None = None,
    ):
        self.robot = robot
        self.torque_control = torque_control
        self.physics = Physics(gui=gui)
        self._initial_q = robot.initial_q if initial_q_rad is None else initial_q_rad
        try:
            self._setup(robot)
        except BaseException:
            self.physics.close()
            raise

    def _setup(self, robot: RobotDescriptor) -> None:
        self.physics.load_robot(str(robot.urdf_path), robot.joints)
        self.link = self.physics.link_index(robot.link)
        self._com_local = self.physics.com_offset_local(self.link)
        self._axes_local_lists = [self.physics.joint_axis_local(j).tolist() for j in range(robot.dof)]
        self._frames_now = None  # the frames at the current pose (World._frames), until the next step or state read
        self._bind_frame_query(fixed={})
        self.max_torque_nm = np.array([lim.effort_nm for lim in robot.limits])
        self.max_speed_rad_s = np.array([lim.velocity_rad_s for lim in robot.limits])
        initial = [float(q) for q in self._initial_q]
        self.physics.reset_joints(np.array(initial))
        self._speed_limits = self.max_speed_rad_s.tolist()
        self._torque_limits = self.max_torque_nm.tolist()  # command_torques clips to these in plain floats
        self._torques = [0.0] * robot.dof
        self.step_calls = self.physics.step_calls(self.link)  # (push, step, torques): World.advance's per-step calls
        self.kinematics = self._chain_kinematics(initial)
        # a joint no other joint carries keeps its frame: the per-pose query asks only for the links that move
        k = self.kinematics
        self._bind_frame_query(
            fixed={j: (k.origins0[j].tolist(), k.axes0[j].tolist()) for j, m in enumerate(k.joint_movers) if not m}
        )
        if self.torque_control:
            # Every joint starts with a velocity motor; switched off, the joints obey the torques alone.
            self.physics.configure_velocity_motors([0.0] * robot.dof)
        else:
            self.physics.configure_velocity_motors(self.max_torque_nm.tolist())
        self.physics.set_velocity_targets([0.0] * robot.dof)  # holds still until the first reference

    def _bind_frame_query(self, fixed: dict[int, tuple[list[float], list[float]]]) -> None:
        """One getLinkStates call, bound, for the pushed link and the joints' frames but the `fixed` ones
        (joint -> its constant origin and axis)."""
        joint_links = [self.physics.joint_link(j) for j in range(self.robot.dof)]
        links = sorted({self.link, *(joint_links[j] for j in range(self.robot.dof) if j not in fixed)})
        self._frame_states = self.physics.link_states_call(links)
        self._fixed_frames = fixed
        self._joint_frame_index = [None if j in fixed else links.index(joint_links[j]) for j in range(self.robot.dof)]
        self._link_frame_index = links.index(self.link)

    def _chain_kinematics(self, q0: list[float]) -> ChainKinematics:
        """The frames' product of exponentials from PyBullet's frames at the pose q0 (bench.sim.kinematics)."""
        origins, axes, link_origin, rows = self._frames()
        self._frames_now = None  # kept for this pose only (a reset_joints may follow)
        joint_movers = [self.physics.carriers(self.physics.joint_link(j))[:-1] for j in range(self.robot.dof)]
        return ChainKinematics(
            q0, origins, axes, list(link_origin), rows, joint_movers, self.physics.carriers(self.link)
        )

    def close(self) -> None:
        self.physics.close()

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- pushes ----------------------------------------------------------------------------------
    def contact_geometry(
        self, location_m: float, direction_deg: float, shear_deg: float = 0.0, tilt_deg: float = 0.0
    ) -> ContactGeometry:
        """Where a push touches the link (on the side the hand comes from) and which way its force acts: along
        the surface normal n of `direction`, turned by shear about the link's axis (toward the clockwise
        circumferential c) and tilted toward the link's axis x: cos(tilt) (cos(shear) n + sin(shear) c) +
        sin(tilt) x. The contact point stays where `direction` puts it."""
        n = direction_in_link_frame(direction_deg)
        point = np.array([location_m, 0.0, 0.0]) - self.robot.link_radius_m * n
        d = oblique_direction(direction_deg, shear_deg, tilt_deg)
        return ContactGeometry(point, (point - self._com_local).tolist(), d.tolist(), point.tolist())

    def pushes_in_world(self, pushes: list[tuple[ContactGeometry, float]]) -> list[list[float]]:
        """Ground truth of pushes at the current pose: per push the row (force x, y, z, contact point x, y, z, joint
        torques tau_1..tau_n), world, with tau_j = a_j . ((p - o_j) x F) (a_j, o_j joint j's axis and origin), from
        the chain's kinematics (bench.sim.kinematics.push_truth, as an episode's trace records it)."""
        frames = self.kinematics.frames(np.array([self.physics.joint_states().q_list]))
        rows = []
        for contact, force_n in pushes:
            force, point, torque = push_truth(frames, np.array([force_n]), contact.direction_list, contact.point_list)
            rows.append([*force[0].tolist(), *point[0].tolist(), *torque[0].tolist()])
        return rows

    def _frames(self) -> tuple[list, list, tuple[float, ...], tuple]:
        """(joint origins, joint axes, the pushed link's origin, its rotation rows), world, at the current pose:
        one batched frame query per pose (kept until the next physics step)."""
        if self._frames_now is None:
            states = self._frame_states()
            rotations = [_rotation_rows(s[5]) for s in states]
            origins, axes = [], []
            for j, (i, axis) in enumerate(zip(self._joint_frame_index, self._axes_local_lists, strict=True)):
                origin, world_axis = self._fixed_frames[j] if i is None else (states[i][4], rotate(rotations[i], axis))
                origins.append(origin)
                axes.append(world_axis)
            link = self._link_frame_index
            self._frames_now = (origins, axes, states[link][4], rotations[link])
        return self._frames_now

    def link_pose(self, link: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(origin, rotation) of a link's URDF frame in the world (default: the pushed link)."""
        ((position, quaternion),) = self.physics.link_poses([self.link if link is None else link])
        return np.array(position), np.array(_rotation_rows(quaternion))

    def dynamics(self, q_rad: np.ndarray, qdot_rad_s: np.ndarray, link: int | None = None) -> Dynamics:
        """The model terms a torque controller needs, from PyBullet through the wrapper, with the frame
        and Jacobians of a link (default: the pushed link)."""
        if link is None or link == self.link:  # the pushed link's frame is in the per-pose frame query already
            link = self.link
            _, _, origin, rotation = self._frames()
        else:
            origin, rotation = self.link_pose(link)
        q = q_rad.tolist() if isinstance(q_rad, np.ndarray) else list(q_rad)
        qdot = qdot_rad_s.tolist() if isinstance(qdot_rad_s, np.ndarray) else list(qdot_rad_s)
        mass, bias, jv, jw = self.physics.model_terms(link, q, qdot)  # the Jacobians at the link frame's origin
        return Dynamics(mass, bias, origin, rotation, jv, jw)  # plain floats; arrays built when read

    # -- the arm ---------------------------------------------------------------------------------
    def joint_states(self) -> JointStates:
        """The joints' state now; the frames of the pose before are forgotten (a new period's pose)."""
        self._frames_now = None
        return self.physics.joint_states()

    def gravity_torque(self, q_rad: np.ndarray) -> np.ndarray:
        """g(q): the torque that holds the arm still against gravity (inverse dynamics, zero motion)."""
        return self.physics.gravity_torque(q_rad)

    def joint_torque_stimulus(self, state: JointStates) -> np.ndarray:
        """What a joint-torque sensor measures of the held arm: g(q) - the motor torque, which is +J^T F of the
        external forces (pybullet 3.2.7 reports the motor torque with the opposite sign)."""
        return self.physics.gravity_torque(state.q_rad) - state.applied_torque_nm

    def joint_torque_stimulus_floats(self, q_rad: list[float], applied_torque_nm: list[float]) -> list[float]:
        """joint_torque_stimulus in plain floats, for the per-period sensing path (the same g(q) - motor torque)."""
        gravity = self.physics.gravity_torque_floats(q_rad)
        return [g - motor for g, motor in zip(gravity, applied_torque_nm, strict=True)]

    def hold(self, q_ref_rad: np.ndarray | list[float], q_now_rad: np.ndarray | list[float], period_s: float) -> None:
        """Hold a joint reference for the next control period, as the Jaco firmware does (paper II-A:
        position control every 10 ms, the motor speeds set by the arm's own controller): each motor's
        speed becomes gain * (q_ref - q) / period, within the velocity limit, the motor limited to its
        effort. PyBullet's velocity motor is stiff, so the reference is held against pushes and gravity,
        and the motor torque is smooth over the period (a position-motor target stepped every 10 ms
        makes it jerk, and the torque sensor read ~10% high)."""
        gain = self.robot.position_loop.gain / period_s
        q_ref = q_ref_rad.tolist() if isinstance(q_ref_rad, np.ndarray) else q_ref_rad
        q_now = q_now_rad.tolist() if isinstance(q_now_rad, np.ndarray) else q_now_rad
        speeds = [
            min(max(gain * (r - q), -limit), limit)
            for r, q, limit in zip(q_ref, q_now, self._speed_limits, strict=True)
        ]
        self.physics.set_velocity_targets(speeds)

    def command_torques(self, tau_nm: np.ndarray) -> None:
        """Joint torques for the next control period (torque mode), clipped to the effort limits; they
        are re-issued before every physics step (TORQUE_CONTROL lasts one step)."""
        tau = tau_nm.tolist() if isinstance(tau_nm, np.ndarray) else [float(t) for t in tau_nm]
        self._torques = [min(max(t, -limit), limit) for t, limit in zip(tau, self._torque_limits, strict=True)]

    @property
    def applied_torques_nm(self) -> np.ndarray:
        """The torques issued in torque mode (PyBullet reports no motor torque there)."""
        return np.array(self._torques)

    @property
    def applied_torques(self) -> list[float]:
        """applied_torques_nm as the plain floats issued (read only), for the per-period path."""
        return self._torques

    def advance(self, pushes: list, first_step: int, n_steps: int) -> None:
        """Run n_steps physics steps from physics step index first_step, applying every acting push
        (`(contact, push)` with `push.window(first_step, n_steps)` its forces in N over these steps), and in
        torque mode the torques, before each. Per step nothing but the force, torque and step calls, their
        fixed arguments bound once (Physics.step_calls); a zero force is not applied."""
        self._frames_now = None
        push, step, set_torques = self.step_calls
        torques = self._torques if self.torque_control else None
        if len(pushes) == 1:  # the usual period: one push acting
            contact, forces = pushes[0]
            dx, dy, dz = contact.direction_list
            point = contact.point_from_com
            for force_n in forces.window(first_step, n_steps):
                if force_n != 0.0:
                    push([force_n * dx, force_n * dy, force_n * dz], point)
                if torques is not None:
                    set_torques(forces=torques)
                step()
            return
        acting = [(*c.direction_list, c.point_from_com, p.window(first_step, n_steps)) for c, p in pushes]
        for i in range(n_steps):
            for dx, dy, dz, point, forces in acting:
                force_n = forces[i]
                if force_n != 0.0:
                    push([force_n * dx, force_n * dy, force_n * dz], point)
            if torques is not None:
                set_torques(forces=torques)
            step()


def _rotation_rows(q: tuple[float, float, float, float]) -> tuple[tuple[float, float, float], ...]:
    """Rows of the rotation matrix of a unit quaternion (x, y, z, w)."""
    x, y, z, w = q
    return (
        (1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
        (2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
        (2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)),
    )


def oblique_direction(direction_deg: float, shear_deg: float = 0.0, tilt_deg: float = 0.0) -> np.ndarray:
    """A push's unit force direction in the link frame: the normal n of `direction` (into the surface), turned by
    shear toward the clockwise circumferential unit vector c and tilted by tilt toward the link's axis x (the
    tip): cos(tilt) (cos(shear) n + sin(shear) c) + sin(tilt) x."""
    angle = np.deg2rad(direction_deg % 360.0)
    n = direction_in_link_frame(direction_deg)
    c = np.array([0.0, -np.cos(angle), -np.sin(angle)])  # d n / d angle: clockwise, as direction runs
    shear, tilt = np.deg2rad(shear_deg), np.deg2rad(tilt_deg)
    return np.cos(tilt) * (np.cos(shear) * n + np.sin(shear) * c) + np.sin(tilt) * np.array([1.0, 0.0, 0.0])
