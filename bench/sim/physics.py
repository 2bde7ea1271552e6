"""The one thin wrapper around a PyBullet client: ids checked, vectors converted, client id on every call.

Nothing else in touchbench calls pybullet. It guards the memory-unsafe calls of pybullet 3.2.7 (see
docs/development.md, "PyBullet notes"): link indices are checked before applyExternalForce, and the model-term calls
get Python lists of the movable joints only (numpy arrays crash them, full-length lists corrupt M).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import ClassVar, NamedTuple

import numpy as np
import pybullet

from bench.util.constants import GRAVITY_M_S2, PHYSICS_RATE_HZ
from bench.util.stdio import stdout_to_stderr


class JointStates(NamedTuple):
    """The movable joints' state, as arrays and as the same values in plain floats (for the per-period paths)."""

    q_rad: np.ndarray
    qdot_rad_s: np.ndarray
    applied_torque_nm: np.ndarray  # the motor torque in POSITION/VELOCITY control (0 in TORQUE_CONTROL)
    q_list: list[float]
    qdot_list: list[float]
    applied_torque_list: list[float]


class _Client:
    """pybullet's functions with this client's id bound once (BulletClient re-wraps on every call)."""

    def __init__(self, client_id: int):
        self.id = client_id

    def __getattr__(self, name: str):
        function = functools.partial(getattr(pybullet, name), physicsClientId=self.id)
        setattr(self, name, function)
        return function


class Physics:
    """Owns one PyBullet client (DIRECT unless gui) with every engine parameter set explicitly."""

    ENGINE_PARAMETERS: ClassVar[dict[str, float]] = {
        "fixedTimeStep": 1.0 / PHYSICS_RATE_HZ,
        "numSubSteps": 0,
        "numSolverIterations": 50,
        "deterministicOverlappingPairs": 1,
        "enableConeFriction": 1,
        "erp": 0.2,
        "contactERP": 0.2,
        "frictionERP": 0.2,
    }

    def __init__(self, *, gui: bool = False):
        with stdout_to_stderr():  # pybullet prints `argv[0]=` on fd 1 at connect
            client_id = pybullet.connect(pybullet.GUI if gui else pybullet.DIRECT)
        if client_id < 0:
            raise RuntimeError("could not connect to a PyBullet physics server")
        self._client: _Client | None = _Client(client_id)
        self.gui = gui
        self._client.resetSimulation()
        self._client.setPhysicsEngineParameter(**self.ENGINE_PARAMETERS)
        self._client.setGravity(0.0, 0.0, -GRAVITY_M_S2)
        self._body: int | None = None
        self._num_joints = 0
        self._joints: list[int] = []

    @property
    def client_id(self) -> int:
        """The PyBullet client id (for oracles that query PyBullet themselves, e.g. tests)."""
        return self._client.id

    @property
    def body(self) -> int | None:
        """The robot's body id, once loaded."""
        return self._body

    # -- lifecycle -------------------------------------------------------------------------------
    def close(self) -> None:
        if self._client is not None:
            self._client.disconnect()
            self._client = None

    def __enter__(self) -> Physics:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- loading ---------------------------------------------------------------------------------
    def load_robot(self, urdf: str, joint_names: tuple[str, ...]) -> None:
        """Load a fixed-base robot and map its movable joints (in the given order) to indices."""
        c = self._client
        self._body = c.loadURDF(urdf, useFixedBase=True, flags=pybullet.URDF_USE_INERTIA_FROM_FILE)
        self._num_joints = c.getNumJoints(self._body)
        by_name = {c.getJointInfo(self._body, j)[1].decode(): j for j in range(self._num_joints)}
        missing = [n for n in joint_names if n not in by_name]
        if missing:
            raise ValueError(f"{urdf} has no joint(s) {missing} (it has {sorted(by_name)})")
        self._joints = [by_name[n] for n in joint_names]
        movable = [j for j in range(self._num_joints) if c.getJointInfo(self._body, j)[2] != pybullet.JOINT_FIXED]
        if movable != sorted(self._joints):
            raise ValueError(f"{urdf}: the descriptor must list every movable joint ({len(movable)})")

    def link_index(self, name: str) -> int:
        c = self._client
        for j in range(self._num_joints):
            if c.getJointInfo(self._body, j)[12].decode() == name:
                return j
        raise ValueError(f"robot has no link {name!r}")

    def joint_axis_local(self, joint: int) -> np.ndarray:
        return np.array(self._client.getJointInfo(self._body, self._joints[joint])[13], dtype=float)

    def com_offset_local(self, link: int) -> np.ndarray:
        """Position of the link's centre of mass in its URDF link frame (the inertial frame must not be
        rotated: LINK_FRAME forces are given in it)."""
        self._check_link(link)
        info = self._client.getDynamicsInfo(self._body, link)
        if max(abs(a - b) for a, b in zip(info[4], (0.0, 0.0, 0.0, 1.0), strict=True)) > 1e-9:
            raise ValueError(f"link {link}: its inertial frame is rotated (rpy must be 0 in the URDF)")
        return np.array(info[3], dtype=float)

    # -- state -----------------------------------------------------------------------------------
    def reset_joints(self, q_rad: np.ndarray) -> None:
        for j, q in zip(self._joints, np.asarray(q_rad, dtype=float).tolist(), strict=True):
            self._client.resetJointState(self._body, j, q, 0.0)

    def joint_states(self) -> JointStates:
        states = self._client.getJointStates(self._body, self._joints)
        q, qdot, torque = [s[0] for s in states], [s[1] for s in states], [s[3] for s in states]
        return JointStates(np.array(q), np.array(qdot), np.array(torque), q, qdot, torque)

    def link_poses(self, links: list[int]) -> list[tuple[tuple[float, ...], tuple[float, ...]]]:
        """(position, quaternion xyzw) of several links' URDF frames in the world, in one call."""
        for link in links:
            self._check_link(link)
        return [(s[4], s[5]) for s in self._client.getLinkStates(self._body, links, computeForwardKinematics=1)]

    def link_states_call(self, links: list[int]) -> Callable[[], list[tuple]]:
        """One batched frame query of fixed links, checked here once and bound for the per-period path: it returns
        getLinkStates' tuples (index 4 the URDF frame's position, 5 its quaternion xyzw), forward kinematics
        computed at the current state."""
        for link in links:
            self._check_link(link)
        return functools.partial(
            pybullet.getLinkStates, self._body, list(links), computeForwardKinematics=1, physicsClientId=self._client.id
        )

    def carriers(self, link: int) -> list[int]:
        """The movable joints (in q order's indices) that carry a link: those on its path from the base, base to
        tip (a joint carries its child link and everything below it). Raises ValueError for a non-revolute one."""
        self._check_link(link)
        path = []
        while link >= 0:
            path.append(link)
            link = self._client.getJointInfo(self._body, link)[16]  # the parent link's index (-1: the base)
        carriers = [self._joints.index(j) for j in reversed(path) if j in self._joints]
        for j in carriers:
            if self._client.getJointInfo(self._body, self._joints[j])[2] != pybullet.JOINT_REVOLUTE:
                raise ValueError(f"joint {j}: only revolute joints carry a link here (bench.sim.kinematics)")
        return carriers

    def joint_link(self, joint: int) -> int:
        """Link index whose URDF frame is movable joint `joint`'s frame (its child link)."""
        return self._joints[joint]

    # -- commands --------------------------------------------------------------------------------
    def configure_velocity_motors(self, max_torque_nm: list[float]) -> None:
        """Effort limits of the joints' velocity motors, for set_velocity_targets."""
        self._motor_kwargs = {"forces": list(max_torque_nm)}
        self._velocity_motors = functools.partial(  # bound once: it is called every control period
            pybullet.setJointMotorControlArray,
            self._body,
            self._joints,
            pybullet.VELOCITY_CONTROL,
            forces=self._motor_kwargs["forces"],
            physicsClientId=self._client.id,
        )

    def set_velocity_targets(self, qdot_rad_s: list[float]) -> None:
        """Velocity motor targets (they persist until changed), each motor limited to its effort."""
        self._velocity_motors(targetVelocities=qdot_rad_s)

    def set_torques(self, tau_nm: list[float]) -> None:
        """Joint torques for the next step only (TORQUE_CONTROL; velocity motors must be off)."""
        self._client.setJointMotorControlArray(self._body, self._joints, pybullet.TORQUE_CONTROL, forces=tau_nm)

    def engine_floor(self, link: int, steps: int, *, torque_mode: bool = False):
        """The least pybullet work of one control period, as a function (the benchmarks' floor): one
        getJointStates, then for a push period one velocity-motor command and steps x (applyExternalForce +
        stepSimulation); in torque mode steps x (applyExternalForce + a torque command + stepSimulation)."""
        c, body, joints = self._client, self._body, self._joints
        states, motors, push, step = (
            c.getJointStates,
            c.setJointMotorControlArray,
            c.applyExternalForce,
            c.stepSimulation,
        )
        force, point, frame = [0.0, 30.0, 0.0], [0.0, 0.0, 0.0], pybullet.LINK_FRAME
        zeros = [0.0] * len(joints)
        if torque_mode:
            torque = pybullet.TORQUE_CONTROL

            def period() -> None:
                states(body, joints)
                for _ in range(steps):
                    push(body, link, force, point, frame)
                    motors(body, joints, torque, forces=zeros)
                    step()

            return period
        velocity, efforts = pybullet.VELOCITY_CONTROL, self._motor_kwargs["forces"]

        def period() -> None:
            states(body, joints)
            motors(body, joints, velocity, targetVelocities=zeros, forces=efforts)
            for _ in range(steps):
                push(body, link, force, point, frame)
                step()

        return period

    def step_calls(self, link: int) -> tuple[Callable[..., None], Callable[[], None], Callable[..., None]]:
        """The per-step calls with their fixed arguments bound once, for the physics loop's hot path:
        `push(force_local, point_from_com_local)` (a LINK_FRAME force on `link`, checked here once),
        `step()` and `torques(forces=tau_nm)` (TORQUE_CONTROL of the movable joints for the next step)."""
        self._check_link(link)
        c = self._client
        push = functools.partial(
            pybullet.applyExternalForce, self._body, link, flags=pybullet.LINK_FRAME, physicsClientId=c.id
        )
        torques = functools.partial(
            pybullet.setJointMotorControlArray, self._body, self._joints, pybullet.TORQUE_CONTROL, physicsClientId=c.id
        )
        return push, c.stepSimulation, torques

    def apply_link_force(self, link: int, force_local: list[float], point_from_com_local: list[float]) -> None:
        """A force for the next step only, in the link's COM frame (LINK_FRAME: turns with the link)."""
        self._client.applyExternalForce(self._body, link, force_local, point_from_com_local, pybullet.LINK_FRAME)

    def step(self) -> None:
        self._client.stepSimulation()

    # -- contact tasks: the F/T sensor's joint and a second body on a prismatic joint ------------------
    def enable_reaction_sensor(self, joint_name: str) -> int:
        """Switch on PyBullet's reaction-wrench readout of a (fixed) joint of the robot; its joint index."""
        c = self._client
        for j in range(self._num_joints):
            if c.getJointInfo(self._body, j)[1].decode() == joint_name:
                c.enableJointForceTorqueSensor(self._body, j, True)
                return j
        raise ValueError(f"robot has no joint {joint_name!r}")

    def reaction_wrench(self, joint_index: int) -> tuple[float, ...]:
        """(Fx, Fy, Fz, Mx, My, Mz) the joint transmits, in its joint frame, as of the last step."""
        return self._client.getJointState(self._body, joint_index)[2]

    def add_slider_body(
        self, base_position: list[float], half_extents_m: list[float], mass_kg: float, lateral_friction: float
    ) -> int:
        """A box of mass_kg on a vertical prismatic joint above a fixed base (its motor off): the body a
        tool presses on. Returns its body id."""
        c = self._client
        box = c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half_extents_m)
        visual = c.createVisualShape(pybullet.GEOM_BOX, halfExtents=half_extents_m, rgbaColor=[0.9, 0.7, 0.6, 1])
        body = c.createMultiBody(
            baseMass=0.0,
            basePosition=base_position,
            linkMasses=[mass_kg],
            linkCollisionShapeIndices=[box],
            linkVisualShapeIndices=[visual],
            linkPositions=[[0.0, 0.0, 0.0]],
            linkOrientations=[[0.0, 0.0, 0.0, 1.0]],
            linkInertialFramePositions=[[0.0, 0.0, 0.0]],
            linkInertialFrameOrientations=[[0.0, 0.0, 0.0, 1.0]],
            linkParentIndices=[0],
            linkJointTypes=[pybullet.JOINT_PRISMATIC],
            linkJointAxis=[[0.0, 0.0, 1.0]],
        )
        # Separate calls: pybullet 3.2.7 drops a link's changeDynamics that also sets the damping arguments.
        c.changeDynamics(body, 0, linearDamping=0.0, angularDamping=0.0)
        c.changeDynamics(body, 0, lateralFriction=lateral_friction)
        c.setJointMotorControl2(body, 0, pybullet.VELOCITY_CONTROL, force=0.0)
        return body

    def lateral_friction(self, body: int | None, link: int) -> float:
        """A link's lateral friction coefficient as PyBullet holds it (body None: the robot)."""
        return self._client.getDynamicsInfo(self._body if body is None else body, link)[1]

    def slider_state(self, body: int) -> tuple[float, float]:
        """(position m, velocity m/s) of a slider body's prismatic joint."""
        state = self._client.getJointState(body, 0)
        return state[0], state[1]

    def set_slider_force(self, body: int, force_n: float) -> None:
        """A force along a slider body's joint for the next step only."""
        self._client.setJointMotorControl2(body, 0, pybullet.TORQUE_CONTROL, force=force_n)

    def set_link_friction(self, link: int, lateral_friction: float) -> None:
        self._check_link(link)
        self._client.changeDynamics(self._body, link, lateralFriction=lateral_friction)

    def contacts_with(self, body: int, link: int) -> list[tuple[tuple[float, ...], tuple[float, ...], float]]:
        """Contact points between a robot link and another body as of the last step: (position on the
        robot, normal from the other body toward the robot, normal force N) each."""
        points = self._client.getContactPoints(bodyA=self._body, bodyB=body, linkIndexA=link)
        return [(pt[5], pt[7], pt[9]) for pt in points]  # contactNormalOnB points from B toward A

    # -- rendering: bench.render's replays draw recorded joint angles with the software renderer ---------------
    def camera_image(
        self, width_px: int, height_px: int, view_matrix: list[float], projection_matrix: list[float]
    ) -> tuple[np.ndarray, np.ndarray]:
        """The scene as RGB, (height, width, 3) uint8 (a view of this call's fresh buffer), row 0 at the top, from
        TinyRenderer (no display, no GPU; it draws no debug lines), and which pixels show a body, (height, width)
        bool (depth short of the far plane). The matrices are OpenGL's, column-major, as computeViewMatrix returns
        them."""
        _, _, rgba, depth, _ = self._client.getCameraImage(
            width_px,
            height_px,
            viewMatrix=view_matrix,
            projectionMatrix=projection_matrix,
            renderer=pybullet.ER_TINY_RENDERER,
            flags=pybullet.ER_NO_SEGMENTATION_MASK,
            shadow=0,
        )
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(height_px, width_px, 4)[:, :, :3]
        return rgb, np.asarray(depth).reshape(height_px, width_px) < 1.0

    def add_visual_box(self, centre_m: list[float], half_extents_m: list[float], rgba: list[float]) -> int:
        """A box that is only seen (no collision, no mass): scenery for rendering, e.g. a floor."""
        c = self._client
        visual = c.createVisualShape(pybullet.GEOM_BOX, halfExtents=half_extents_m, rgbaColor=rgba)
        return c.createMultiBody(baseMass=0.0, baseVisualShapeIndex=visual, basePosition=centre_m)

    # -- model terms (movable joints only, Python lists) -------------------------------------------
    def gravity_torque(self, q: np.ndarray) -> np.ndarray:
        """Inverse dynamics at zero velocity and acceleration: the torque that holds q against gravity."""
        zero = [0.0] * len(self._joints)
        return np.array(self._client.calculateInverseDynamics(self._body, _dof_list(q, self._joints), zero, zero))

    def gravity_torque_floats(self, q: list[float]) -> list[float]:
        """gravity_torque for a list of the movable joints' angles, as a list (the per-period sensing path)."""
        if len(q) != len(self._joints):
            raise ValueError(f"expected {len(self._joints)} values (movable joints only), got {len(q)}")
        zero = [0.0] * len(self._joints)
        return self._client.calculateInverseDynamics(self._body, q, zero, zero)

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q), (dof, dof): movable joints only, a list (numpy crashes it, a long list corrupts M)."""
        return np.array(self._client.calculateMassMatrix(self._body, _dof_list(q, self._joints)))

    def bias_torque(self, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """C(q, q') q' + g(q): inverse dynamics at zero acceleration."""
        zero = [0.0] * len(self._joints)
        return np.array(
            self._client.calculateInverseDynamics(
                self._body, _dof_list(q, self._joints), _dof_list(qdot, self._joints), zero
            )
        )

    def model_terms(
        self, link: int, q: list[float], qdot: list[float]
    ) -> tuple[list[list[float]], list[float], list[list[float]], list[list[float]]]:
        """(M(q) rows, C(q, q') q' + g(q), Jv rows, Jw rows of the link frame's origin) as pybullet returns them: the
        three model-term calls a torque controller needs per period, for lists of the movable joints only (the
        per-period form of mass_matrix, bias_torque and jacobian)."""
        n = len(self._joints)
        if len(q) != n or len(qdot) != n:
            raise ValueError(f"expected {n} values (movable joints only), got {len(q)} and {len(qdot)}")
        self._check_link(link)
        c, body, zero = self._client, self._body, [0.0] * n
        jv, jw = c.calculateJacobian(body, link, [0.0, 0.0, 0.0], q, zero, zero)
        return c.calculateMassMatrix(body, q), c.calculateInverseDynamics(body, q, qdot, zero), jv, jw

    def jacobian(self, link: int, point_from_com: list[float], q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(Jv, Jw), each (3, dof), of a point given relative to the link's centre of mass."""
        self._check_link(link)
        zero = [0.0] * len(self._joints)
        jv, jw = self._client.calculateJacobian(
            self._body, link, point_from_com, _dof_list(q, self._joints), zero, zero
        )
        return np.array(jv), np.array(jw)

    def _check_link(self, link: int) -> None:
        if self._body is None or not 0 <= link < self._num_joints:
            raise IndexError(f"link index {link} out of range 0..{self._num_joints - 1} (heap safety)")


def _dof_list(values: np.ndarray, joints: list[int]) -> list[float]:
    """Plain floats, one per movable joint (what the model-term calls need: numpy arrays crash them)."""
    out = np.asarray(values, dtype=float).ravel().tolist()
    if len(out) != len(joints):
        raise ValueError(f"expected {len(joints)} values (movable joints only), got {len(out)}")
    return out


def pybullet_version() -> str:
    """pybullet exposes no __version__; read the installed distribution's."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("pybullet")
    except PackageNotFoundError:
        return "unknown"
