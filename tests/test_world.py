"""The robot files, the sign convention, and pushes against ((p - o) x F) . axis on a held arm."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pybullet
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bench.episode.run import run_episode
from bench.execution.suite import load_scenario
from bench.sim.world import World
from bench.spec.pushes import direction_in_link_frame
from bench.spec.robot import load_robot

SHOULDER = np.array([0.0, 0.0, 0.30])  # from the URDF: joint origins
AXES = np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])  # at q = 0


def test_descriptor_geometry_matches_the_urdf():
    robot = load_robot("jaco2dof")
    root = ET.parse(robot.urdf_path).getroot()
    link = next(x for x in root.iter("link") if x.get("name") == robot.link)
    cylinder = link.find("collision/geometry/cylinder")
    assert float(cylinder.get("length")) == pytest.approx(robot.link_length_m)
    assert float(cylinder.get("radius")) == pytest.approx(robot.link_radius_m)
    assert robot.skin_section_m[1] - robot.skin_section_m[0] == pytest.approx(0.32)  # the 320 mm sheet side
    assert 2 * np.pi * robot.link_radius_m == pytest.approx(0.25, abs=0.002)  # the 250 mm side
    assert [lim.effort_nm for lim in robot.limits] == [30.0, 30.0]


@pytest.mark.parametrize(("q", "expect"), [((0.3, 0.0), "left"), ((-0.3, 0.0), "right"), ((0.0, 0.3), "up")])
def test_sign_convention(q, expect):
    robot = load_robot("jaco2dof")
    with World(robot) as world:
        world.physics.reset_joints(np.array(q))
        contact = world.contact_geometry(robot.link_length_m, 0.0)
        (truth,) = world.pushes_in_world([(contact, 1.0)])
        tip = truth[3:6]  # a point on the underside at the tip
    if expect == "left":
        assert tip[1] > 0.05
    elif expect == "right":
        assert tip[1] < -0.05
    else:
        assert tip[2] > SHOULDER[2] + 0.05


def test_direction_degrees_clockwise_from_up_seen_from_the_shoulder():
    np.testing.assert_allclose(direction_in_link_frame(0), [0, 0, 1], atol=1e-12)  # up
    np.testing.assert_allclose(direction_in_link_frame(90), [0, -1, 0], atol=1e-12)  # right (-y)
    np.testing.assert_allclose(direction_in_link_frame(180), [0, 0, -1], atol=1e-12)  # down
    np.testing.assert_allclose(direction_in_link_frame(270), [0, 1, 0], atol=1e-12)  # left (+y)
    np.testing.assert_allclose(direction_in_link_frame(-90), direction_in_link_frame(270), atol=1e-12)


def analytic_torque(location: float, direction_deg: float, force_n: float, radius: float) -> np.ndarray:
    """Independent of touchbench's code: held arm at q = 0, where the link frame is the world frame."""
    d = direction_in_link_frame(direction_deg)
    p = SHOULDER + np.array([location, 0.0, 0.0]) - radius * d
    return np.array([np.dot(np.cross(p - SHOULDER, force_n * d), axis) for axis in AXES])


@pytest.mark.parametrize(("location", "direction"), [(0.41, 270), (0.41, 90), (0.25, 0), (0.11, 180), (0.3, 45)])
def test_measured_and_true_torque_match_the_cross_product(write_scenario, location, direction):
    path = write_scenario(
        f"""duration: 1.5
sensors: {{torque: ideal}}
controllers: {{admittance: {{deadband_nm: 1000.0}}}}
pushes:
  - {{start: 0.2, duration: 1.3, peak: 20.0, profile: step, location: {location}, direction: {direction}}}
"""
    )
    scenario = load_scenario(path)
    result = run_episode(scenario, "admittance")
    assert result.status == "ok", result.error
    trace = result.trace
    expected = analytic_torque(location, direction, 20.0, scenario.robot.link_radius_m)
    k = int(np.searchsorted(trace.t, 1.0))  # well inside the push, the arm settled
    tau_true = np.array([trace["tau1_true"][k], trace["tau2_true"][k]])
    tau_meas = np.array([trace["tau1_meas"][k], trace["tau2_meas"][k]])
    scale = np.linalg.norm(expected)
    assert np.linalg.norm(tau_true - expected) <= 0.01 * scale
    assert np.linalg.norm(tau_meas - expected) <= 0.01 * scale
    assert np.rad2deg(np.hypot(trace["q1"][k], trace["q2"][k])) < 0.1  # the arm is held


def test_contact_point_is_on_the_side_the_hand_comes_from():
    robot = load_robot("jaco2dof")
    with World(robot) as world:
        contact = world.contact_geometry(0.3, 90.0)  # a push to the right touches the left side
        (truth,) = world.pushes_in_world([(contact, 10.0)])
        force, point = truth[0:3], truth[3:6]
    assert force[1] == pytest.approx(-10.0)
    assert point[1] == pytest.approx(robot.link_radius_m)


def test_torque_reading_stays_honest_while_the_arm_yields(write_scenario):
    """The position loop must not corrupt the motor-torque reading when the reference moves."""
    path = write_scenario(
        """duration: 3.0
sensors: {torque: ideal}
pushes:
  - {start: 0.2, duration: 2.8, peak: 30.0, profile: step, location: 0.41, direction: right}
"""
    )
    result = run_episode(load_scenario(path), "admittance")
    assert result.status == "ok", result.error
    trace = result.trace
    moving = (trace.t > 1.0) & (trace.t < 2.9)
    assert np.rad2deg(np.abs(trace["qd1"][moving])).min() > 5.0  # it yields steadily
    tau_true = trace["tau1_true"][moving]
    tau_meas = trace["tau1_meas"][moving]
    assert np.max(np.abs(tau_meas - tau_true)) <= 0.02 * np.max(np.abs(tau_true))


class _Steady:
    """A push force that stays on (the world's advance asks a push for its forces over a window)."""

    def __init__(self, force_n: float):
        self.force_n = force_n

    def window(self, first_step: int, n_steps: int) -> list[float]:
        return [self.force_n] * n_steps


def fk_oracle(client: int, body: int, link: int, location: float, direction_deg: float, force_n: float, radius: float):
    """((p - o) x F) . axis per movable joint from PyBullet's own forward kinematics (getLinkState, getJointInfo),
    with the push's point and direction computed here: nothing of touchbench's geometry code."""
    angle = np.deg2rad(direction_deg)
    d_local = np.array([0.0, -np.sin(angle), np.cos(angle)])  # clockwise from up, seen from the shoulder
    p_local = np.array([location, 0.0, 0.0]) - radius * d_local
    state = pybullet.getLinkState(body, link, computeForwardKinematics=1, physicsClientId=client)
    rotation = np.array(pybullet.getMatrixFromQuaternion(state[5])).reshape(3, 3)
    point = np.array(state[4]) + rotation @ p_local
    force = force_n * rotation @ d_local
    torques = []
    for joint in range(pybullet.getNumJoints(body, physicsClientId=client)):
        info = pybullet.getJointInfo(body, joint, physicsClientId=client)
        if info[2] == pybullet.JOINT_FIXED:
            continue
        frame = pybullet.getLinkState(body, joint, computeForwardKinematics=1, physicsClientId=client)
        axis = np.array(pybullet.getMatrixFromQuaternion(frame[5])).reshape(3, 3) @ np.array(info[13])
        torques.append(float(np.cross(point - np.array(frame[4]), force) @ axis))
    return np.array(torques)


@settings(max_examples=30, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(
    q1=st.floats(-1.5, 1.5),
    q2=st.floats(-0.8, 1.1),
    location=st.floats(0.05, 0.41),
    direction=st.floats(0.0, 360.0),
    force=st.floats(2.0, 40.0),
    periods=st.integers(30, 80),
)
def test_truth_and_reading_match_pybullet_kinematics_at_random_poses_and_times(
    q1, q2, location, direction, force, periods
):
    """Held at a random pose with a steady push on for a random time: the recorded truth and the torque sensor's raw
    reading g(q) - motor torque both equal the cross product from PyBullet's own kinematics."""
    robot = load_robot("jaco2dof")
    with World(robot) as world:
        q = np.array([q1, q2])
        world.physics.reset_joints(q)
        contact = world.contact_geometry(location, direction)
        for k in range(periods):
            state = world.joint_states()
            world.hold(q, state.q_rad, 0.01)
            world.advance([(contact, _Steady(force))], k * 10, 10)
        state = world.joint_states()
        (row,) = world.pushes_in_world([(contact, force)])
        truth = np.array(row[6:])
        raw = world.joint_torque_stimulus(state)
        oracle = fk_oracle(
            world.physics.client_id, world.physics.body, world.link, location, direction, force, robot.link_radius_m
        )
    scale = max(np.linalg.norm(oracle), 0.05)
    assert np.linalg.norm(truth - oracle) <= 1e-6 * scale + 1e-9
    assert np.linalg.norm(raw - oracle) <= 0.01 * scale + 0.005


def oblique_unit(direction_deg: float, shear_deg: float, tilt_deg: float) -> np.ndarray:
    """Written out here, independent of bench: n (clockwise from up, seen from the shoulder), c = dn/d(angle),
    x the link's axis; at q = 0 the link frame is the world frame."""
    a, s, t = np.deg2rad([direction_deg, shear_deg, tilt_deg])
    n = np.array([0.0, -np.sin(a), np.cos(a)])
    c = np.array([0.0, -np.cos(a), -np.sin(a)])
    return np.cos(t) * (np.cos(s) * n + np.sin(s) * c) + np.sin(t) * np.array([1.0, 0.0, 0.0])


@pytest.mark.parametrize(
    ("location", "direction", "shear", "tilt"),
    [(0.38, 270, 30, 0), (0.22, 0, 0, 45), (0.38, 90, -45, 0), (0.3, 180, 30, 30), (0.22, 270, 0, -30)],
)
def test_oblique_truth_and_torque_reading_carry_the_whole_force(write_scenario, location, direction, shear, tilt):
    """tau_true and the joint-torque reading match ((p - o) x F) . axis with F the whole oblique force, the contact
    point where `direction` puts it."""
    path = write_scenario(
        f"""duration: 1.5
sensors: {{torque: ideal}}
controllers: {{admittance: {{deadband_nm: 1000.0}}}}
pushes:
  - {{start: 0.2, duration: 1.3, peak: 20.0, profile: step, location: {location}, direction: {direction},
      shear_deg: {shear}, tilt_deg: {tilt}}}
"""
    )
    scenario = load_scenario(path)
    trace = run_episode(scenario, "admittance").trace
    a = np.deg2rad(direction)
    p = SHOULDER + np.array([location, 0.0, 0.0]) - scenario.robot.link_radius_m * np.array([0, -np.sin(a), np.cos(a)])
    force = 20.0 * oblique_unit(direction, shear, tilt)
    expected = np.array([np.dot(np.cross(p - SHOULDER, force), axis) for axis in AXES])
    k = int(np.searchsorted(trace.t, 1.0))
    np.testing.assert_allclose([trace["f0x"][k], trace["f0y"][k], trace["f0z"][k]], force, atol=1e-6)
    for name in ("true", "meas"):
        got = np.array([trace[f"tau1_{name}"][k], trace[f"tau2_{name}"][k]])
        assert np.linalg.norm(got - expected) <= 0.01 * np.linalg.norm(expected), name


def test_pressure_sensors_see_the_normal_part_only(write_scenario):
    """Shear 30 and tilt 30 deg: the patch pressure (what the EIT skin and the taxel array read) is cos 30 cos 30
    = 0.75 of a normal push's, and the ideal taxel array's torque estimate (hybrid) is the normal part's moment,
    while the truth has the whole force's (the pitch torque of the tilt and shear, which no pressure shows)."""

    def run(extra: str):
        path = write_scenario(
            "duration: 0.5\nsensors: {torque: ideal, taxels: ideal}\npushes:\n"
            f"  - {{start: 0.2, duration: 0.3, peak: 20.0, profile: step, location: 0.3, direction: left{extra}}}\n"
        )
        return run_episode(load_scenario(path), "hybrid").trace

    oblique, normal = run(", shear_deg: 30, tilt_deg: 30"), run("")
    k = int(np.searchsorted(oblique.t, 0.2 - 1e-9))  # the push's first sample: the arm has not moved yet
    assert oblique["pressure0"][k] == pytest.approx(0.75 * normal["pressure0"][k], rel=1e-12)
    normal_est = np.array([normal["tau1_est"][k], normal["tau2_est"][k]])
    oblique_est = np.array([oblique["tau1_est"][k], oblique["tau2_est"][k]])
    np.testing.assert_allclose(oblique_est, 0.75 * normal_est, rtol=1e-6, atol=1e-9)
    # a left push's shear is up (c = +z there): 20 cos 30 sin 30 N at 0.3 m about the pitch axis
    assert oblique["tau2_true"][k] == pytest.approx(20.0 * np.cos(np.deg2rad(30)) * np.sin(np.deg2rad(30)) * 0.3)
    assert abs(oblique_est[1]) < 0.01  # the estimate has no pitch torque: the normal of a left push is level


def _rotation(quaternion) -> np.ndarray:
    """R = I + 2 w [v]x + 2 [v]x^2 of a quaternion (x, y, z, w) as PyBullet gives it (unit to single precision,
    not renormalised: the world's rotation rows are this same matrix)."""
    x, y, z, w = quaternion
    skew = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + 2.0 * w * skew + 2.0 * skew @ skew


def numpy_pushes_in_world(world: World, pushes) -> list[np.ndarray]:
    """The oracle of World.pushes_in_world's plain-float hot path: the same truth with numpy matrices, from
    PyBullet's link frames (force R d f, point o + R c, tau_j = a_j . ((p - o_j) x F))."""
    client, body = world.physics.client_id, world.physics.body
    link_position, link_quaternion = pybullet.getLinkState(
        body, world.link, computeForwardKinematics=1, physicsClientId=client
    )[4:6]
    rotation = _rotation(link_quaternion)
    rows = []
    for contact, force_n in pushes:
        force = rotation @ (force_n * contact.direction_local)
        point = np.array(link_position) + rotation @ contact.point_local
        tau = []
        for j in range(world.robot.dof):
            joint_link = world.physics.joint_link(j)
            origin, quaternion = pybullet.getLinkState(
                body, joint_link, computeForwardKinematics=1, physicsClientId=client
            )[4:6]
            joint_rotation = _rotation(quaternion)
            axis = joint_rotation @ world.physics.joint_axis_local(j)
            tau.append(axis @ np.cross(point - np.array(origin), force))
        rows.append(np.concatenate([force, point, tau]))
    return rows


@settings(max_examples=20, deadline=None)
@given(
    q1=st.floats(-1.0, 1.0),
    q2=st.floats(-1.0, 1.0),
    pushes=st.lists(
        st.tuples(st.floats(0.05, 0.4), st.floats(0.0, 359.0), st.floats(-40.0, 40.0), st.floats(-40.0, 40.0)),
        min_size=1,
        max_size=3,
    ),
)
def test_the_truth_from_the_chain_s_kinematics_is_pybullet_s(q1, q2, pushes):
    """The ground truth from the chain's kinematics (product of exponentials) is the one from PyBullet's link frames
    at the same pose, several pushes at once, to the frames' single precision (~1e-7 of the force and lever)."""
    with World(load_robot("jaco2dof")) as world:
        world.physics.reset_joints(np.array([q1, q2]))
        world.joint_states()  # a new pose: the frames are queried afresh
        acting = [(world.contact_geometry(x, d, shear, tilt), 7.5 + i) for i, (x, d, shear, tilt) in enumerate(pushes)]
        fast = world.pushes_in_world(acting)
        oracle = numpy_pushes_in_world(world, acting)
    for row, expected in zip(fast, oracle, strict=True):
        assert np.max(np.abs(np.array(row) - expected)) <= 1e-6 * max(1.0, np.max(np.abs(expected)))


class _Ramp:
    """A push force growing by 1 N a physics step from 0 (zero-force steps are skipped, as the world does)."""

    def window(self, first_step: int, n_steps: int) -> list[float]:
        return [float(step % 40) for step in range(first_step, first_step + n_steps)]


@pytest.mark.parametrize("torque_mode", [False, True])
@pytest.mark.parametrize("n_pushes", [1, 2])
def test_bound_step_calls_step_the_world_as_the_wrapper_calls_do(torque_mode, n_pushes):
    """World.advance through the pre-bound pybullet calls gives, bit for bit, the state a loop of the wrapper's
    own calls (apply_link_force, set_torques, step) gives: the same forces, torques and steps."""
    robot = load_robot("jaco2dof")
    finals = []
    for bound in (True, False):
        with World(robot, torque_control=torque_mode) as world:
            contacts = [world.contact_geometry(0.3, 90.0), world.contact_geometry(0.2, 200.0, 20.0, 10.0)][:n_pushes]
            pushes = [(contact, _Ramp()) for contact in contacts]
            for k in range(30):
                state = world.joint_states()
                if torque_mode:
                    world.command_torques(np.array([2.0, -1.0]) * np.sin(0.1 * k))
                else:
                    world.hold(np.array(robot.initial_q) + 0.1, state.q_rad, 0.01)
                if bound:
                    world.advance(pushes, k * 10, 10)
                    continue
                for i in range(10):
                    for contact, push in pushes:
                        force_n = push.window(k * 10 + i, 1)[0]
                        if force_n != 0.0:
                            world.physics.apply_link_force(
                                world.link, [force_n * d for d in contact.direction_list], contact.point_from_com
                            )
                    if torque_mode:
                        world.physics.set_torques(world.applied_torques)
                    world.physics.step()
            final = world.joint_states()
            finals.append(np.concatenate([final.q_rad, final.qdot_rad_s, final.applied_torque_nm]))
    assert np.array_equal(finals[0], finals[1])
    # the pushes acted: the torque-mode arm moves, the held arm's motors work against them
    assert np.max(np.abs(finals[0][2:4] if torque_mode else finals[0][4:])) > 0.5


def test_plain_float_torque_stimulus_equals_the_numpy_one():
    robot = load_robot("jaco2dof")
    with World(robot) as world:
        contact = world.contact_geometry(0.3, 45.0)
        for k in range(20):
            world.advance([(contact, _Ramp())], k * 10, 10)
        state = world.joint_states()
        fast = world.joint_torque_stimulus_floats(state.q_rad.tolist(), state.applied_torque_nm.tolist())
        assert np.array_equal(np.array(fast), world.joint_torque_stimulus(state))
        assert np.max(np.abs(fast)) > 0.1
