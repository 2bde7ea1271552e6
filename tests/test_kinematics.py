"""The chain's kinematics (bench.sim.kinematics) against PyBullet's frames, and the episode's ground truth written
after the fact from them: per push, summed, the lowest acting push's point, part way through, and the lever bound
that lets the overpowering tracker skip it."""

from __future__ import annotations

import numpy as np
import pybullet
import pytest

from bench import controllers
from bench.episode.loop import Episode
from bench.sim.kinematics import push_truth
from bench.sim.world import World
from bench.spec.push import Scenario
from bench.spec.robot import load_robot
from bench.spec.scenario import LoadedScenario
from tests.test_world import numpy_pushes_in_world


def _pybullet_frames(world: World):
    """PyBullet's joint origins and axes and the pushed link's frame at the current pose (one query per link)."""
    client, body = world.physics.client_id, world.physics.body
    origins, axes = [], []
    for j in range(world.robot.dof):
        origin, quaternion = pybullet.getLinkState(
            body, world.physics.joint_link(j), computeForwardKinematics=1, physicsClientId=client
        )[4:6]
        rotation = np.array(pybullet.getMatrixFromQuaternion(quaternion)).reshape(3, 3)
        origins.append(origin)
        axes.append(rotation @ world.physics.joint_axis_local(j))
    origin, quaternion = pybullet.getLinkState(body, world.link, computeForwardKinematics=1, physicsClientId=client)[
        4:6
    ]
    return np.array(origins), np.array(axes), np.array(origin), np.array(pybullet.getMatrixFromQuaternion(quaternion))


@pytest.mark.parametrize("robot_name", ["jaco2dof", "wangli2link"])
def test_the_chain_s_frames_are_pybullet_s_at_any_pose(robot_name):
    """To PyBullet's single precision (its frames come back as floats: positions to ~3e-8 m, rotations from
    single-precision quaternions to a few 1e-7)."""
    with World(load_robot(robot_name)) as world:
        poses = np.random.default_rng(2).uniform(-2.5, 2.5, (40, world.robot.dof))
        frames = world.kinematics.frames(poses)
        for i, q in enumerate(poses):
            world.physics.reset_joints(q)
            origins, axes, link_origin, link_rotation = _pybullet_frames(world)
            np.testing.assert_allclose(frames.joint_origins[i], origins, rtol=0, atol=3e-7)
            np.testing.assert_allclose(frames.joint_axes[i], axes, rtol=0, atol=1e-6)
            np.testing.assert_allclose(frames.link_origin[i], link_origin, rtol=0, atol=3e-7)
            np.testing.assert_allclose(frames.link_rotation[i].ravel(), link_rotation, rtol=0, atol=1e-6)
        far = world.kinematics.frames(poses + 1.0)  # not the reference: the joints do turn the link
        assert np.abs(far.link_rotation - frames.link_rotation).max() > 0.3


def _overlapping_scenario() -> LoadedScenario:
    """Three pushes, two at a time over parts of the run (sums and the lowest acting push's point)."""
    pushes = [
        {"start": 0.2, "duration": 1.0, "peak": 12.0, "location": 0.35, "direction": "left"},
        {"start": 0.6, "duration": 1.0, "peak": 8.0, "location": 0.25, "direction": "up", "tilt_deg": 20.0},
        {"start": 1.2, "duration": 0.6, "peak": 10.0, "location": 0.30, "direction": 135.0},
    ]
    spec = Scenario.model_validate({"name": "overlap", "duration": 2.0, "pushes": pushes})
    return LoadedScenario(spec, None, "overlap", load_robot("jaco2dof"), {})


def _episode(scenario: LoadedScenario, controller: str = "admittance") -> Episode:
    made = controllers.make(controller, scenario.robot, None, scenario.sensor_profiles)
    return Episode(scenario, made, seed=0)


def test_the_truth_written_after_the_episode_is_pybullet_s_at_the_recorded_poses():
    scenario = _overlapping_scenario()
    with _episode(scenario) as episode:
        episode.run()
        trace = episode.trace
        contacts = episode.task.contacts
    q = trace.stack(["q1", "q2"])
    assert np.ptp(q[:, 0]) > 0.01  # the arm yields
    with World(scenario.robot) as world:
        for k in range(0, len(trace), 7):
            world.physics.reset_joints(q[k])
            acting = [(i, trace[f"f{i}x"][k], trace[f"f{i}y"][k], trace[f"f{i}z"][k]) for i in range(3)]
            acting = [(i, float(np.linalg.norm(f))) for i, *f in acting if np.linalg.norm(f) > 0.0]
            if not acting:
                assert trace["fx"][k] == 0.0 and np.isnan(trace["px"][k])
                continue
            oracle = numpy_pushes_in_world(world, [(contacts[i], force_n) for i, force_n in acting])
            for (i, _), expected in zip(acting, oracle, strict=True):
                got = trace.stack(
                    [
                        f"f{i}x",
                        f"f{i}y",
                        f"f{i}z",
                        f"p{i}x",
                        f"p{i}y",
                        f"p{i}z",
                        f"tau1_true_push{i}",
                        f"tau2_true_push{i}",
                    ]
                )
                np.testing.assert_allclose(got[k], expected, atol=2e-6)
            total = np.sum(oracle, axis=0)
            np.testing.assert_allclose(trace.stack(["fx", "fy", "fz"])[k], total[0:3], atol=2e-6)
            np.testing.assert_allclose(trace.stack(["tau1_true", "tau2_true"])[k], total[6:8], atol=2e-6)
            np.testing.assert_allclose(trace.stack(["px", "py", "pz"])[k], oracle[0][3:6], atol=2e-7)  # lowest i
    both = (np.abs(trace["f0y"]) > 0) & (np.abs(trace["f1z"]) > 0)
    assert both.sum() > 30  # the pushes did overlap


def read_part_way(episode: Episode, n: int) -> tuple:
    """(the trace after n periods, the trace at the end) of an episode (columns written when the trace is read)."""
    with episode:
        for _ in range(n):
            episode.step()
        early = episode.trace
        episode.run()
        return early, episode.trace


def test_a_trace_read_part_way_has_the_truth_so_far():
    early, full = read_part_way(_episode(_overlapping_scenario()), 90)
    assert len(early) == 90 and np.abs(early["f1z"]).max() > 1.0
    for name in ("fx", "fy", "fz", "px", "py", "pz", "tau1_true", "tau2_true", "f0x", "p1y", "tau2_true_push1"):
        np.testing.assert_array_equal(early[name], full[name][:90], err_msg=name)


def test_the_lever_bound_holds_at_every_pose():
    """|tau_j| <= force x the push's lever bound, so the overpowering tracker may skip the truth below the limits."""
    scenario = _overlapping_scenario()
    with _episode(scenario) as episode:
        task, kinematics = episode.task, episode.task.world.kinematics
        frames = kinematics.frames(np.random.default_rng(4).uniform(-3.0, 3.0, (500, 2)))
        n = len(frames.link_origin)
        for contact, lever in zip(task.contacts, task._levers, strict=True):
            _, point, torque = push_truth(frames, np.full(n, 10.0), contact.direction_list, contact.point_list)
            assert np.abs(torque).max() <= 10.0 * lever + 1e-9
            reach = np.linalg.norm(point[:, None, :] - frames.joint_origins, axis=2).max()
            assert lever == pytest.approx(reach, rel=0.05) or lever > reach  # a bound, and not a loose one here
