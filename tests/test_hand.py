"""Hand pushes: the person as a spring-damper toward a minimum-jerk goal, and the effort it costs them."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pybullet
import pytest

from bench import controllers
from bench.episode.loop import Episode
from bench.episode.push import PushForce
from bench.execution.suite import load_scenario
from bench.scoring.hand import hand_metrics, human_impulse_ns, human_work_j, time_to_target_s
from bench.scoring.push import PushWindow, push_metrics
from bench.sim.trace import Trace
from bench.sim.world import World
from bench.spec.hand import HAND_DAMPING_NS_M, HAND_STIFFNESS_N_M, hand_force_n, minimum_jerk
from bench.spec.robot import load_robot
from bench.testing.hand_replay import record_hand_episode, replay_task
from tests.conftest import SCENARIOS, exit_code
from tests.test_kinematics import read_part_way
from tests.test_scenario_validation import PROBLEM, all_problems

HAND_DIR = SCENARIOS / "hand"


# -- the law -------------------------------------------------------------------------------------------------
def test_minimum_jerk_path():
    assert minimum_jerk(-0.1, 2.0, 0.1) == (0.0, 0.0)
    assert minimum_jerk(0.0, 2.0, 0.1) == (0.0, 0.0)
    position, speed = minimum_jerk(1.0, 2.0, 0.1)
    assert position == pytest.approx(0.05, abs=1e-15)
    assert speed == pytest.approx(0.1 / 2.0 * 30 * 0.25 * 0.25)  # peak speed 1.875 d / T at the middle
    assert minimum_jerk(0.5, 2.0, 0.1)[0] == pytest.approx(0.1 * (10 / 64 - 15 / 256 + 6 / 1024))
    assert minimum_jerk(2.0, 2.0, 0.1) == (0.1, 0.0)
    assert minimum_jerk(3.0, 2.0, 0.1) == (0.1, 0.0)
    # the speed is the path's derivative
    h = 1e-6
    numeric = (minimum_jerk(0.7 + h, 2.0, 0.1)[0] - minimum_jerk(0.7 - h, 2.0, 0.1)[0]) / (2 * h)
    assert minimum_jerk(0.7, 2.0, 0.1)[1] == pytest.approx(numeric, rel=1e-6)


def test_the_hand_pushes_never_pulls_and_is_capped_at_its_strength():
    law = {"stiffness_n_m": 400.0, "damping_ns_m": 15.0, "strength_n": 40.0}
    assert hand_force_n(0.05, 0.01, 0.02, 0.03, **law) == pytest.approx(400 * 0.03 + 15 * -0.02)
    assert hand_force_n(0.02, 0.0, 0.05, 0.0, **law) == 0.0  # the arm ahead of the target: no pull
    assert hand_force_n(0.10, 0.0, 0.0, 0.0, **law) == 40.0  # exactly the strength
    assert hand_force_n(0.20, 0.0, 0.0, 0.0, **law) == 40.0
    assert hand_force_n(0.0, 0.0, 0.0, 0.1, **law) == 0.0  # damping alone never pulls either


def test_push_force_hold_fills_the_period_within_the_window_only():
    push = load_scenario(HAND_DIR / "hand_tip_left_firm.yaml").spec.pushes[0]
    forces = PushForce.of(push, 5000)
    assert forces.first_step == 500 and len(forces.forces) == 4000 and set(forces.forces) == {0.0}
    forces.hold(495, 10, 3.0)  # the period starts before the push: only its steps inside get the force
    assert forces.window(495, 10) == [0.0] * 5 + [3.0] * 5
    forces.hold(4495, 10, 2.0)  # and ends after it
    assert forces.window(4495, 10) == [2.0] * 5 + [0.0] * 5


# -- validation ------------------------------------------------------------------------------------------------
HAND_GOOD = """name: h
duration: 6.0
pushes:
  - start: 0.5
    duration: 4.0
    peak: 40.0
    profile: hand
    target_m: 0.1
    location: 0.38
    direction: left
"""


@pytest.mark.parametrize(
    ("label", "text", "line", "field", "message"),
    [
        ("no target", HAND_GOOD.replace("    target_m: 0.1\n", ""), 4, "pushes[0].target_m", "needs target_m"),
        (
            "move longer than the push",
            HAND_GOOD.replace("    target_m: 0.1\n", "    target_m: 0.1\n    move_s: 4.5\n"),
            9,
            "pushes[0].move_s",
            "longer than its push",
        ),
        (
            "target on a trapezoid",
            HAND_GOOD.replace("    profile: hand\n", "    profile: trapezoid\n"),
            8,
            "pushes[0].target_m",
            "only a hand push has target_m",
        ),
        (
            "move_s on a step",
            HAND_GOOD.replace("    profile: hand\n    target_m: 0.1\n", "    profile: step\n    move_s: 1.0\n"),
            8,
            "pushes[0].move_s",
            "only a hand push has move_s",
        ),
        (
            "stiffness on a ramp",
            HAND_GOOD.replace(
                "    profile: hand\n    target_m: 0.1\n", "    profile: ramp\n    hand_stiffness_n_m: 300\n"
            ),
            8,
            "pushes[0].hand_stiffness_n_m",
            "only a hand push has hand_stiffness_n_m",
        ),
        (
            "negative target",
            HAND_GOOD.replace("target_m: 0.1", "target_m: -0.1"),
            8,
            "pushes[0].target_m",
            "greater than 0",
        ),
    ],
)
def test_bad_hand_pushes_name_file_line_and_field(write_scenario, label, text, line, field, message):
    found = all_problems(text, write_scenario)
    matching = [(got_line, got) for got_line, got_field, got in found if got_field == field]
    assert matching, found
    assert matching[0][0] == line, found
    assert message in matching[0][1], found


def test_a_bad_hand_push_exits_2_from_the_cli(write_scenario, tmp_path, capsys):
    path = write_scenario(HAND_GOOD.replace("    target_m: 0.1\n", ""))
    assert exit_code(["run", str(path), "--out", str(tmp_path / "out"), "--serial"]) == 2  # main(), in this process
    lines = [line for line in capsys.readouterr().err.splitlines() if PROBLEM.match(line)]
    assert lines and "pushes[0].target_m: a hand push needs target_m" in lines[0]
    assert not (tmp_path / "out" / "summary.json").exists()


# -- in the episode ------------------------------------------------------------------------------------------
def _episode(name: str, controller: str) -> Episode:
    scenario = load_scenario(HAND_DIR / f"{name}.yaml")
    made = controllers.make(controller, scenario.robot, None, scenario.sensor_profiles)
    return Episode(scenario, made, seed=0)


def _hand_columns(trace: Trace, k: int = 0) -> tuple[np.ndarray, ...]:
    inside = np.isfinite(trace[f"hand{k}_disp_m"])
    force = trace.stack([f"f{k}x", f"f{k}y", f"f{k}z"])[inside]
    return (
        inside,
        force,
        trace[f"hand{k}_target_m"][inside],
        trace[f"hand{k}_target_speed_m_s"][inside],
        trace[f"hand{k}_disp_m"][inside],
        trace[f"hand{k}_speed_m_s"][inside],
    )


@pytest.mark.parametrize("controller", ["position", "admittance", "hybrid"])
def test_the_recorded_force_follows_the_spring_damper_law(controller):
    """Each sample's force is the law of the recorded target and contact point (the hand's 100 Hz update),
    along one world direction, never negative, never above the strength; the target moves on its path."""
    with _episode("hand_tip_left_firm", controller) as episode:
        episode.run()
        trace = episode.trace
        push = episode.scenario.spec.pushes[0]
    inside, force, target, target_speed, disp, speed = _hand_columns(trace)
    t = trace.t[inside]
    assert t[0] == pytest.approx(push.start) and t[-1] == pytest.approx(push.end - 0.01)
    expected = np.clip(HAND_STIFFNESS_N_M * (target - disp) + HAND_DAMPING_NS_M * (target_speed - speed), 0.0, 40.0)
    magnitude = np.linalg.norm(force, axis=1)
    assert np.allclose(magnitude, expected, rtol=0.01, atol=1e-9)
    assert magnitude.max() <= push.peak + 1e-9 and magnitude.min() >= 0.0
    assert np.allclose(target, [minimum_jerk(x - push.start, 2.0, 0.1)[0] for x in t])
    pushed = magnitude > 1e-6
    unit = force[pushed] / magnitude[pushed, None]
    assert np.all(unit @ unit[0] > 1.0 - 1e-9)  # d0 fixed in the world, though the link turns under it


def test_the_hand_direction_stays_fixed_while_the_link_turns():
    """A scripted push turns with the link; a hand's direction does not (admittance yields ~6 cm at the tip)."""
    with _episode("hand_tip_left_firm", "admittance") as episode:
        episode.run()
        trace = episode.trace
    inside, force, *_, disp, _ = _hand_columns(trace)
    assert disp[-1] > 0.05  # the arm did move
    pushed = np.linalg.norm(force, axis=1) > 1e-6
    point = trace.stack(["p0x", "p0y", "p0z"])[inside][pushed]
    unit = force[pushed] / np.linalg.norm(force[pushed], axis=1)[:, None]
    # fixed to ~1e-7 rad: the truth's frames (the chain's exact kinematics) turn back the direction the hand took
    # from PyBullet's frames, which come back in single precision
    assert np.degrees(np.arccos(np.clip(unit[-1] @ unit[0], -1, 1))) < 1e-5
    # the displacement along it is the contact point's motion projected on it (the first pushed sample ~ p0)
    assert disp[pushed][-1] - disp[pushed][0] == pytest.approx((point[-1] - point[0]) @ unit[0], abs=2e-8)
    # while a scripted push at the same place turns with the link
    link_turn_deg = np.degrees(abs(trace["q1"][inside][-1] - trace["q1"][inside][0]))
    assert link_turn_deg > 5.0


def test_human_work_matches_the_work_summed_per_physics_step():
    """human_work_j (F . dp over the trace) within 2% of the work summed at every physics step inside the
    episode, and of the integral of F . v over the recorded speeds."""
    with _episode("hand_tip_left_firm", "admittance") as episode:
        world, task = episode.task.world, episode.task
        push, real_step, torques = world.step_calls  # the calls World.advance makes each physics step
        work = [0.0]

        def contact_point_and_force():
            """The contact point and the applied force's direction in the world now, from PyBullet itself."""
            ((position, quaternion),) = world.physics.link_poses([world.link])
            rotation = np.array(pybullet.getMatrixFromQuaternion(quaternion)).reshape(3, 3)
            contact = task.contacts[0]
            return np.array(position) + rotation @ contact.point_local, rotation @ np.array(contact.direction_list)

        steps = [0]

        def step():
            point, direction = contact_point_and_force()
            force_n = task.pushes[0].at(steps[0])
            real_step()
            steps[0] += 1
            after, _ = contact_point_and_force()
            work[0] += force_n * float(direction @ (after - point))

        world.step_calls = (push, step, torques)
        episode.run()
        trace = episode.trace
        start, target = episode.scenario.spec.pushes[0].start, episode.scenario.spec.pushes[0].target_m
    metrics = hand_metrics(trace, 0, start, target)
    assert work[0] > 0.5
    assert metrics["human_work_j"] == pytest.approx(work[0], rel=0.02)
    _, force, _, _, _, speed = _hand_columns(trace)
    magnitude = np.linalg.norm(force, axis=1)
    f_dot_v = float(np.sum(magnitude * speed) * 0.01)
    assert metrics["human_work_j"] == pytest.approx(f_dot_v, rel=0.02)


# -- the effort metrics on hand-built traces -------------------------------------------------------------------
def _hand_trace(force: list[float], disp: list[float], start: float = 1.0, dt: float = 0.1) -> Trace:
    n = len(force)
    t = start + dt * np.arange(n)
    speed = np.gradient(np.asarray(disp, dtype=float), dt)
    zeros = np.zeros(n)
    return Trace(
        {
            "t": t,
            "f0x": np.asarray(force, dtype=float),
            "f0y": zeros,
            "f0z": zeros,
            "hand0_target_m": zeros,
            "hand0_target_speed_m_s": zeros,
            "hand0_disp_m": np.asarray(disp, dtype=float),
            "hand0_speed_m_s": speed,
        }
    )


def test_effort_metrics_exactly_on_a_hand_built_trace():
    # force 10 N held while the point moves 0 -> 0.02 -> 0.05 -> 0.09 -> 0.1 -> 0.1 m, 0.1 s apart
    force = [10.0, 20.0, 20.0, 5.0, 0.0, 0.0]
    disp = [0.0, 0.02, 0.05, 0.092, 0.10, 0.10]
    trace = _hand_trace(force, disp)
    metrics = hand_metrics(trace, 0, 1.0, 0.1)
    assert metrics["human_work_j"] == pytest.approx(10 * 0.02 + 20 * 0.03 + 20 * 0.042 + 5 * 0.008)
    assert metrics["human_impulse_ns"] == pytest.approx((10 + 20 + 20 + 5) * 0.1)
    assert metrics["hand_peak_force_n"] == 20.0
    assert metrics["time_to_target_s"] == pytest.approx(0.3)  # within 10 mm of the goal from the 4th sample on
    assert metrics["final_error_m"] == pytest.approx(0.0)


def test_time_to_target_is_the_last_entry_into_the_band_or_none():
    t = np.arange(6) * 0.5
    assert time_to_target_s(t, np.array([0, 0.095, 0.08, 0.095, 0.1, 0.1]), 0.1, 0.0) == pytest.approx(1.5)
    assert time_to_target_s(t, np.array([0, 0.095, 0.1, 0.1, 0.1, 0.07]), 0.1, 0.0) is None  # left the band
    assert time_to_target_s(t, np.array([0.1] * 6), 0.1, 0.0) == 0.0
    overshoot = np.array([0.0, 0.05, 0.109, 0.111, 0.105, 0.1])  # beyond the band on the far side counts too
    assert time_to_target_s(t, overshoot, 0.1, 0.0) == pytest.approx(2.0)


def test_work_is_negative_when_the_arm_pushes_the_hand_back():
    assert human_work_j(np.array([0.0, 0.1, 0.2]), np.array([5.0, 5.0, 5.0]), np.array([0.0, -0.01, -0.02]),
                        np.array([-0.1, -0.1, -0.1])) == pytest.approx(-0.15)  # fmt: skip
    assert human_impulse_ns(np.array([0.0, 0.1, 0.2]), np.array([5.0, 5.0, 5.0])) == pytest.approx(1.5)


def test_apparent_damping_of_a_hand_is_taken_while_its_target_moves():
    """While the target moves the point moves at 0.05 m/s under 20 N (400 N s/m); afterwards the hand holds
    against an arm that creeps at 0.01 m/s under 30 N: the plateau rule of a scripted push takes those."""
    n, dt = 60, 0.01
    t = np.arange(n) * dt
    moving = t < 0.4
    speed = np.where(moving, 0.05, 0.01)
    x = np.concatenate([[0.0], np.cumsum(speed[:-1] * dt)])
    force = np.where(moving, 20.0, 30.0)
    zeros = np.zeros(n)
    columns = {"t": t, "q1": x, "qd1": speed, "f0x": force, "f0y": zeros, "f0z": zeros, "p0x": x}
    columns.update({"p0y": zeros, "p0z": zeros, "tau1_true_push0": force * 0.1, "tau1_true": force * 0.1})
    columns.update({"tau1_est": np.full(n, np.nan)})
    trace = Trace(columns)
    hand = push_metrics(trace, PushWindow(0, 0.0, n * dt, move_s=0.4))
    scripted = push_metrics(trace, PushWindow(0, 0.0, n * dt))
    assert hand["apparent_damping_ns_m"] == pytest.approx(400.0, rel=0.03)
    assert scripted["apparent_damping_ns_m"] > 2500.0  # the creeping hold, ~30 N / 0.01 m/s


# -- from the command line -------------------------------------------------------------------------------------
def test_run_writes_the_effort_metrics_for_every_controller_and_prints_them(tmp_path):
    out = tmp_path / "out"
    done = subprocess.run(
        [sys.executable, "-m", "bench", "run", str(HAND_DIR / "hand_tip_left_firm.yaml"), "--out", str(out)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    assert "Hand pushes" in done.stdout and "work_J" in done.stdout and "reach_s" in done.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert {r["controller"] for r in summary["runs"]} == {"position", "admittance", "skin", "hybrid"}
    for run in summary["runs"]:
        push = run["pushes"][0]
        assert push["profile"] == "hand" and push["target_m"] == 0.1 and push["move_s"] == 2.0
        for key in ("human_work_j", "human_impulse_ns", "hand_peak_force_n", "final_error_m"):
            assert isinstance(push[key], float) and math.isfinite(push[key]), (run["controller"], key)
    position = next(r for r in summary["runs"] if r["controller"] == "position")["pushes"][0]
    assert position["final_error_m"] == pytest.approx(0.1, abs=0.002)  # the held arm does not move
    assert position["hand_peak_force_n"] == pytest.approx(40.0)  # so the person pushes as hard as they can
    assert position["time_to_target_s"] is None


def test_compare_flags_a_hand_that_no_longer_gets_there(tmp_path, capsys):
    """The default bounds carry a hand's effort: a goal reached in BASE and never in NEW is a regression, and so
    is a peak force more than 10% higher; scripted pushes (effort null) are not checked."""
    from tests.test_compare import make_run, run_compare, table_rows, write_summary

    reached = {"time_to_target_s": 2.1, "final_error_m": 0.002, "hand_peak_force_n": 12.0, "human_impulse_ns": 14.0}
    never = {**reached, "time_to_target_s": None, "final_error_m": 0.03, "hand_peak_force_n": 14.0}
    base = write_summary(tmp_path / "base.json", [make_run(pushes=[reached, {}])])
    new = write_summary(tmp_path / "new.json", [make_run(pushes=[never, {}])])
    code, out, _ = run_compare(capsys, base, new)
    assert code == 1
    regressions = {row["metric"] for row in table_rows(out) if row["verdict"].strip("*") == "REGRESSION"}
    assert regressions == {"time_to_target_s", "final_error_m", "hand_peak_force_n"}
    code, out, _ = run_compare(capsys, base, base)
    assert code == 0


@pytest.mark.parametrize("controller", ["admittance", "hybrid"])
def test_the_hand_episode_replayed_without_its_hands_is_the_same_episode(controller):
    """The hand benchmark's reference (bench.testing.hand_replay): the recorded forces and contacts replayed, no hand
    computed, give every other column bit for bit (the hands ask PyBullet nothing: bench.episode.hand_kernel), so
    the hand period's time over the replay's is the hand's cost."""
    scenario = load_scenario(HAND_DIR / "hand_tip_left_firm.yaml")
    recording, trace = record_hand_episode(scenario, controller)
    made = controllers.make(controller, scenario.robot, None, scenario.sensor_profiles)
    with Episode(scenario, made, seed=0, task_class=replay_task(recording)) as episode:
        episode.run()
        replayed = episode.trace
    assert np.ptp(trace["q1"]) > 0.05  # the arm moves
    for name in trace.columns:
        if not name.startswith("hand"):
            np.testing.assert_array_equal(replayed[name], trace[name], err_msg=name)
    assert np.all(np.isnan(replayed["hand0_disp_m"]))  # the replay computed no hand


LAW = {"stiffness_n_m": HAND_STIFFNESS_N_M, "damping_ns_m": HAND_DAMPING_NS_M, "strength_n": 40.0}


def _hand_chain(world, q_start):
    """A hand's chain on an oblique push (shear and tilt) at 80% of the link, p0 and d0 caught at q_start."""
    from bench.episode.hand_kernel import HandChain

    contact = world.contact_geometry(0.8 * world.robot.link_length_m, 60.0, shear_deg=10.0, tilt_deg=15.0)
    return HandChain(world.kinematics, contact.point_list, contact.direction_list, q_start, **LAW), contact


@pytest.mark.parametrize("robot_name", ["jaco2dof", "wangli2link"])
def test_the_hand_kernel_places_moves_and_turns_the_contact_point_as_the_chain_does(robot_name):
    """The compiled hand period (bench.episode.hand_kernel) against the chain's numpy frames (held to PyBullet's in
    test_kinematics): p0 and d0, the displacement along d0 and d0 in the link frame at random poses, the speed
    along d0 against a central difference of the displacement along the joint speeds, and the force as the law."""
    from bench.episode.hand_kernel import COMPILED

    assert COMPILED  # numba is a dependency: the compiled path is the one that runs
    rng = np.random.default_rng(5)
    with World(load_robot(robot_name)) as world:
        dof = world.robot.dof
        q_start = tuple(rng.uniform(-1.0, 1.0, dof).tolist())
        chain, contact = _hand_chain(world, q_start)
        start = world.kinematics.frames(np.array([q_start]))
        p0 = start.link_origin[0] + start.link_rotation[0] @ contact.point_local
        d0 = start.link_rotation[0] @ contact.direction_local
        np.testing.assert_allclose(chain.origin_m, p0, rtol=0, atol=1e-12)
        np.testing.assert_allclose(chain.direction, d0, rtol=0, atol=1e-12)
        assert chain.period(q_start, (0.0,) * dof, 0.0, 0.0)[1] == 0.0  # at its first pose: no displacement
        h = 1e-6
        for _ in range(30):
            q, qd = rng.uniform(-2.5, 2.5, dof), rng.uniform(-2.0, 2.0, dof)
            target, target_speed = rng.uniform(-0.05, 0.2), rng.uniform(-0.2, 0.2)
            force, displacement, speed, *local = chain.period(tuple(q), tuple(qd), target, target_speed)
            frames = world.kinematics.frames(q[None])
            point = frames.link_origin[0] + frames.link_rotation[0] @ contact.point_local
            assert displacement == pytest.approx((point - p0) @ d0, abs=1e-12)
            np.testing.assert_allclose(local, frames.link_rotation[0].T @ d0, rtol=0, atol=1e-12)
            ahead = chain.period(tuple(q + h * qd), tuple(qd), 0.0, 0.0)[1]
            behind = chain.period(tuple(q - h * qd), tuple(qd), 0.0, 0.0)[1]
            assert speed == pytest.approx((ahead - behind) / (2 * h), abs=1e-8)
            assert force == hand_force_n(target, target_speed, displacement, speed, **LAW)  # the law, bit for bit


def test_a_hand_push_loads_its_kernel_at_the_episodes_setup(monkeypatch):
    """numba's import and the hand kernel's load (its compilation on a fresh checkout) happen when the episode is
    built, not in the hands' first period; an episode without hands does not load it."""
    from bench.episode import hand_kernel

    loaded = []
    monkeypatch.setattr(hand_kernel, "prepare", lambda kinematics: loaded.append(kinematics))
    for name, expected in (("hand_mid_up_firm.yaml", 1), ("../idle.yaml", 0)):
        scenario = load_scenario(HAND_DIR / name)
        made = controllers.make("admittance", scenario.robot, None, scenario.sensor_profiles)
        with Episode(scenario, made, seed=0):
            assert len(loaded) == expected  # before any period ran
        loaded.clear()


_FALLBACK = """
import sys
sys.modules["numba"] = None  # no numba: the fallback, the same functions interpreted
import json
import numpy as np
from bench.episode import hand_kernel
from bench.sim.world import World
from bench.spec.robot import load_robot
from tests.test_hand import _hand_chain, _kernel_outputs
assert not hand_kernel.COMPILED
print(json.dumps(_kernel_outputs()))
"""


def _kernel_outputs() -> list[list[str]]:
    """p0, d0 and the hand periods of a fixed set of states, as hex floats (bit for bit)."""
    rng = np.random.default_rng(11)
    with World(load_robot("jaco2dof")) as world:
        chain, _ = _hand_chain(world, (0.3, -0.4))
        rows = [[float(x).hex() for x in (*chain.origin_m, *chain.direction)]]
        for _ in range(20):
            q, qd = tuple(rng.uniform(-2.5, 2.5, 2).tolist()), tuple(rng.uniform(-2.0, 2.0, 2).tolist())
            rows.append([float(x).hex() for x in chain.period(q, qd, float(rng.uniform(0, 0.2)), 0.05)])
    return rows


def test_the_hand_kernel_without_numba_gives_the_same_bits():
    """The fallback (the same functions interpreted, when numba cannot be imported) gives the compiled kernel's
    values bit for bit: no fused multiply-adds, the same operations in the same order."""
    fallback = subprocess.run(
        [sys.executable, "-c", _FALLBACK], capture_output=True, text=True, check=True, cwd=SCENARIOS.parent
    )
    assert json.loads(fallback.stdout.strip().splitlines()[-1]) == _kernel_outputs()


def test_the_hands_columns_are_in_a_trace_read_mid_episode():
    """The hands' columns are written when the trace is read (off the per-period path), also part way through."""
    early, full = read_part_way(_episode("hand_mid_up_firm", "admittance"), 150)
    assert len(early) == 150 and np.isfinite(early["hand0_disp_m"]).sum() > 50
    for name in ("hand0_target_m", "hand0_target_speed_m_s", "hand0_disp_m", "hand0_speed_m_s"):
        np.testing.assert_array_equal(early[name], full[name][:150])
