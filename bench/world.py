"""World: one robot in one physics client, with scripted pushes applied at contact points on its link.

The person is an ideal force source: each push's force is applied every physics step, perpendicular to
the link, in the link frame (LINK_FRAME, so it turns with the link), at a point on the link's surface on
the side the hand comes from. Ground truth (world force, contact point, joint torque) is computed here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bench.physics import PHYSICS_RATE_HZ, JointStates, Physics
from bench.pushes import direction_in_link_frame
from bench.robot import RobotDescriptor


@dataclass(frozen=True)
class ContactGeometry:
    """Where and which way one push acts, in the pushed link's URDF frame."""

    direction_local: np.ndarray  # unit force direction
    point_local: np.ndarray  # contact point on the surface
    point_from_com: list[float]  # the same point relative to the link's COM (what LINK_FRAME wants)
    direction_list: list[float]  # direction_local as floats, for the per-step hot path
    point_list: list[float]  # point_local as floats


class World:
    """The robot, its position motors and the pushes; closed deterministically (a context manager)."""

    def __init__(self, robot: RobotDescriptor, *, gui: bool = False):
        self.robot = robot
        self.physics = Physics(gui=gui)
        self.physics.load_robot(str(robot.urdf_path), robot.joints)
        self.link = self.physics.link_index(robot.link)
        self._com_local = self.physics.com_offset_local(self.link)
        self._axes_local_lists = [self.physics.joint_axis_local(j).tolist() for j in range(robot.dof)]
        joint_links = [self.physics.joint_link(j) for j in range(robot.dof)]
        self._frame_links = sorted({*joint_links, self.link})  # one getLinkStates call serves both
        self._joint_frame_index = [self._frame_links.index(link) for link in joint_links]
        self._link_frame_index = self._frame_links.index(self.link)
        self.max_torque_nm = np.array([lim.effort_nm for lim in robot.limits])
        self.max_speed_rad_s = np.array([lim.velocity_rad_s for lim in robot.limits])
        initial = [float(q) for q in robot.initial_q]
        self.physics.reset_joints(np.array(initial))
        motor = robot.position_motor
        self.physics.configure_position_motors(self.max_torque_nm.tolist(), motor.position_gain, motor.velocity_gain)
        self._step_limit = (self.max_speed_rad_s / PHYSICS_RATE_HZ).tolist()
        self._target = list(initial)  # the motors' current (interpolated) reference
        self._increment = [0.0] * robot.dof
        self._landing: list[float] | None = None
        self._steps_left = 0
        self.physics.set_position_targets(self._target)

    def close(self) -> None:
        self.physics.close()

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- pushes ----------------------------------------------------------------------------------
    def contact_geometry(self, location_m: float, direction_deg: float) -> ContactGeometry:
        d = direction_in_link_frame(direction_deg)
        point = np.array([location_m, 0.0, 0.0]) - self.robot.link_radius_m * d
        return ContactGeometry(d, point, (point - self._com_local).tolist(), d.tolist(), point.tolist())

    def pushes_in_world(self, pushes: list[tuple[ContactGeometry, float]]) -> list[tuple[np.ndarray, ...]]:
        """Ground truth of acting pushes at the current pose: (force, contact point, joint torques) each,
        in world coordinates, from one batched frame query. Plain floats: 3-vectors are too small for
        numpy to pay off on this per-sample path."""
        poses = self.physics.link_poses(self._frame_links)
        rotations = [_rotation_rows(quaternion) for _, quaternion in poses]
        origins = [poses[i][0] for i in self._joint_frame_index]
        axes = [_rotate(rotations[i], a) for i, a in zip(self._joint_frame_index, self._axes_local_lists, strict=True)]
        link_position = poses[self._link_frame_index][0]
        link_rotation = rotations[self._link_frame_index]
        out = []
        for contact, force_n in pushes:
            force = _rotate(link_rotation, [force_n * d for d in contact.direction_list])
            offset = _rotate(link_rotation, contact.point_list)
            point = [p + o for p, o in zip(link_position, offset, strict=True)]
            tau = [
                _dot(axis, _cross([p - o for p, o in zip(point, origin, strict=True)], force))
                for origin, axis in zip(origins, axes, strict=True)
            ]
            out.append((np.array(force), np.array(point), np.array(tau)))
        return out

    # -- the arm ---------------------------------------------------------------------------------
    def joint_states(self) -> JointStates:
        return self.physics.joint_states()

    def gravity_torque(self, q_rad: np.ndarray) -> np.ndarray:
        """g(q): the torque that holds the arm still against gravity (inverse dynamics, zero motion)."""
        zero = np.zeros(self.robot.dof)
        return self.physics.inverse_dynamics(q_rad, zero, zero)

    def hold(self, q_ref_rad: np.ndarray, over_steps: int) -> None:
        """A new joint reference, reached by linear interpolation over the next physics steps.

        Like the Jaco firmware's 1 kHz joint loop under 10 ms references (paper II-A): the motor target
        moves smoothly (a 100 Hz staircase makes the motor torque, and so the torque sensor, jitter by
        several N m), and never faster than the joint's velocity limit.
        """
        steps = max(1, over_steps)
        reference = np.asarray(q_ref_rad, dtype=float).tolist()
        wanted = [(r - t) / steps for r, t in zip(reference, self._target, strict=True)]
        self._increment = [min(max(w, -lim), lim) for w, lim in zip(wanted, self._step_limit, strict=True)]
        # Land exactly on a reachable reference (no rounding drift); a speed-limited one is approached.
        self._landing = reference if self._increment == wanted else None
        # A held reference needs no motor update: the motors keep their target until changed.
        self._steps_left = 0 if reference == self._target else steps

    def advance(self, pushes: list[tuple[ContactGeometry, list[float]]], first_step: int, n_steps: int) -> None:
        """Run n_steps physics steps from physics step index first_step: each advances the motors'
        interpolated target, applies every acting push (its force list indexed by step), then steps."""
        physics = self.physics
        apply_force = physics.apply_link_force
        link = self.link
        for step in range(first_step, first_step + n_steps):
            if self._steps_left > 0:
                self._steps_left -= 1
                if self._steps_left == 0 and self._landing is not None:
                    self._target = self._landing
                else:
                    self._target = [t + i for t, i in zip(self._target, self._increment, strict=True)]
                physics.set_position_targets(self._target)
            for contact, forces in pushes:
                force_n = forces[step]
                if force_n != 0.0:
                    apply_force(link, [force_n * d for d in contact.direction_list], contact.point_from_com)
            physics.step()

    @property
    def motor_target_rad(self) -> np.ndarray:
        return np.array(self._target)


def _rotation_rows(q: tuple[float, float, float, float]) -> tuple[tuple[float, float, float], ...]:
    """Rows of the rotation matrix of a unit quaternion (x, y, z, w)."""
    x, y, z, w = q
    return (
        (1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
        (2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
        (2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)),
    )


def _rotate(rows: tuple[tuple[float, float, float], ...], v: list[float]) -> list[float]:
    return [r[0] * v[0] + r[1] * v[1] + r[2] * v[2] for r in rows]


def _cross(a: list[float], b: list[float]) -> list[float]:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _dot(a: list[float], b: list[float]) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
