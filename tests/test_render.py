"""`touchbench render` and `report --animate`: which runs are drawn, the frames (deterministic, the arm moving, the
arrow at the projected contact point while a push acts), the writers' and the CLI's errors (exit 2, the file named),
`run --gui` without a display, and the report's animations (one per scenario; nothing else changes)."""

from __future__ import annotations

import json
import os
import re
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from bench import controllers
from bench.cli import main
from bench.episode.loop import Episode
from bench.execution.jobs import make_jobs
from bench.execution.local import SerialExecutor
from bench.execution.suite import load_scenario, load_scenarios, run_suite
from bench.render import RenderError, select_runs
from bench.render.animation import Animation, frame_times
from bench.render.overlay import MARKER_PX, arrow_pixels, draw_overlay, force_colour
from bench.render.replay import hand_target_points, load_replay
from bench.render.scene import Scene
from bench.reporting import build_report, load_results
from bench.reporting.load import Results, Run, load_trace
from bench.results.writer import ResultsWriter
from bench.sim.physics import Physics
from bench.spec.robot import load_robot

PUSH_YAML = """\
duration: 2.0
pushes:
  - {start: 0.6, duration: 1.2, peak: 30.0, location: 0.38, direction: left}
"""
IDLE_YAML = "duration: 1.0\npushes: []\n"
PUSH_START_S, PUSH_END_S = 0.6, 1.8
PANEL = (160, 120)


@pytest.fixture(scope="module")
def results_dir(tmp_path_factory) -> Path:
    """A real results directory: a short push and an idle scenario, each with position and admittance."""
    root = tmp_path_factory.mktemp("render")
    group = root / "scenarios" / "tiny"
    group.mkdir(parents=True)
    (group / "push1.yaml").write_text(PUSH_YAML, encoding="utf-8")
    (group / "still.yaml").write_text(IDLE_YAML, encoding="utf-8")
    out = root / "results"
    run_suite(make_jobs(load_scenarios([group]), ["position", "admittance"]), SerialExecutor(), ResultsWriter(out))
    return out


def _copy(results_dir: Path, tmp_path: Path) -> Path:
    copy = tmp_path / "results"
    shutil.copytree(results_dir, copy)
    return copy


def _record(scenario: str, controller: str, seed: int, trace: str | None = "t.csv", status: str = "ok") -> Run:
    return Run(
        Path("."),
        {"scenario": scenario, "controller": controller, "seed": seed, "status": status, "trace": trace, "error": None},
    )


# -- selection ----------------------------------------------------------------------------------------------------
def test_selection_defaults_to_the_lowest_seed_and_every_traced_controller_in_registry_order():
    runs = [
        _record("a", "admittance", 3),
        _record("a", "position", 3),
        _record("a", "skin", 3, trace=None, status="skipped"),
        _record("a", "position", 1),
        _record("a", "admittance", 1),
    ]
    selection = select_runs(Results([], runs, []), order=["position", "admittance", "skin"])
    assert (selection.scenario, selection.seed) == ("a", 1)
    assert [r.controller for r in selection.runs] == ["position", "admittance"]
    chosen = select_runs(Results([], runs, []), controllers=["admittance"], seed=3)
    assert [(r.controller, r.seed) for r in chosen.runs] == [("admittance", 3)]


def test_selection_errors_name_what_is_present():
    runs = [_record("a", "position", 0), _record("b", "position", 0), _record("b", "skin", 0, None, "skipped")]
    results = Results([], runs, [])
    with pytest.raises(RenderError, match=r"2 scenarios; choose one with --scenario: a, b"):
        select_runs(results)
    with pytest.raises(RenderError, match=r"no scenario 'c' .*present: a, b"):
        select_runs(results, scenario="c")
    with pytest.raises(RenderError, match=r"--controllers: no run of hybrid in a \(present: position\)"):
        select_runs(results, scenario="a", controllers=["hybrid"])
    with pytest.raises(RenderError, match=r"--seed: a has no run with seed 4 \(seeds: 0\)"):
        select_runs(results, scenario="a", seed=4)
    with pytest.raises(RenderError, match=r"no trace recorded for skin: skipped"):
        select_runs(results, scenario="b", controllers=["skin"])


# -- frames -------------------------------------------------------------------------------------------------------
def _animation(results_dir: Path, **kwargs) -> Animation:
    selection = select_runs(load_results([results_dir]), scenario="push1", order=["position", "admittance"], **kwargs)
    return Animation(selection, fps=10.0, panel_px=PANEL)


def test_two_renders_of_the_same_traces_give_the_same_pixels(results_dir):
    first = list(_animation(results_dir).frames())
    second = list(_animation(results_dir).frames())
    assert len(first) == len(frame_times(1.99, 10.0)) == 20  # 0 to 1.9 s: the last sample is at 1.99 s
    assert first[0].shape == (PANEL[1], 2 * PANEL[0], 3)
    assert all(np.array_equal(a, b) for a, b in zip(first, second, strict=True))


def test_the_frames_show_the_yielding_arm_moving(results_dir):
    animation = _animation(results_dir, controllers=["admittance"])
    replay = animation.replays[0]
    at_rest, pushed = replay.sample_at(0.5), replay.sample_at(PUSH_END_S)
    assert np.abs(replay.q_rad[pushed] - replay.q_rad[at_rest]).max() > 0.05  # the admittance arm yielded
    with Scene(animation.robot, *PANEL) as scene:
        rest_image, pushed_image = scene.render(replay.q_rad[at_rest]), scene.render(replay.q_rad[pushed])
    changed = np.any(rest_image != pushed_image, axis=2).mean()
    assert changed > 0.005, changed  # hundreds of pixels, not noise


def _arrow_sample(tail: np.ndarray, head: np.ndarray) -> tuple[int, int]:
    """A pixel on the arrow's shaft, a third of the way back from its head."""
    x, y = head + (tail - head) / 3.0
    return round(y), round(x)


def test_the_arrow_sits_at_the_projected_contact_point_while_the_push_acts_and_not_otherwise(results_dir):
    animation = _animation(results_dir, controllers=["position"])
    replay = animation.replays[0]
    frames = list(animation.frames())
    during, before = int(1.2 * 10), int(0.3 * 10)
    i = replay.sample_at(animation.times_s[during])
    point, force = replay.points_m[i, 0], replay.forces_n[i, 0]
    assert np.linalg.norm(force) > 20.0
    with Scene(animation.robot, *PANEL) as scene:
        camera = scene.camera
        tail, head = arrow_pixels(camera, point, force, replay.arrow_m_per_n)
        # the projection is the renderer's: the contact point lands on the arm, which a turned-away arm leaves
        row, col = round(head[1]), round(head[0])
        on_arm = scene.render(replay.q_rad[i])[row, col]
        turned = scene.render(replay.q_rad[i] + np.array([1.5, 0.0]))[row, col]
        assert not np.array_equal(on_arm, turned)
    assert np.hypot(*(head - tail)) > 10.0
    colour = np.array(force_colour(0))
    row, col = _arrow_sample(tail, head)
    assert np.array_equal(frames[during][row, col], colour)
    assert not np.array_equal(frames[before][row, col], colour)  # no push yet: no arrow there
    assert not np.any(np.all(frames[before] == colour, axis=2))  # nor anywhere


def test_a_contact_trace_draws_the_arm_and_the_tip_s_normal_force(tmp_path):
    """A hand-made contact-task record and trace (Wang and Li's robot): an arrow at the tip while fn > 0."""
    robot = load_robot("wangli2link")
    q = np.array(robot.initial_q)
    with Physics() as physics:
        physics.load_robot(str(robot.urdf_path), robot.joints)
        physics.reset_joints(q)
        position, quaternion = physics.link_poses([physics.link_index(robot.tool.link)])[0]
    from scipy.spatial.transform import Rotation

    centre = np.array(position) + Rotation.from_quat(quaternion).as_matrix() @ np.array(robot.tool.tip_centre_m)
    tip = centre - np.array([0.0, 0.0, robot.tool.tip_radius_m])
    (tmp_path / "traces").mkdir()
    rows = [
        f"{t:g},{q[0]:.10g},{q[1]:.10g},{tip[0]:.10g},{tip[1]:.10g},{tip[2]:.10g},{fn:g}" for t, fn in ((0, 0), (1, 8))
    ]
    (tmp_path / "traces" / "c.csv").write_text("t,q1,q2,tip_x,tip_y,tip_z,fn_true_n\n" + "\n".join(rows) + "\n")
    record = {"scenario": "c", "controller": "hybrid", "seed": 0, "status": "ok", "kind": "contact"}
    summary = {"schema": 1, "runs": [{**record, "trace": "traces/c.csv"}]}
    (tmp_path / "summary.json").write_text(json.dumps(summary))
    animation = Animation(select_runs(load_results([tmp_path])), fps=1.0, panel_px=(320, 240))
    frames = list(animation.frames())
    with Scene(robot, 320, 240) as scene:
        tail, head = arrow_pixels(scene.camera, tip, np.array([0.0, 0.0, 8.0]), animation.replays[0].arrow_m_per_n)
    assert tail[1] > head[1] + 10  # the skin pushes the tool up: the arrow rises to the tip
    row, col = _arrow_sample(tail, head)
    colour = np.array(force_colour(0))
    assert np.array_equal(frames[1][row, col], colour) and not np.array_equal(frames[0][row, col], colour)


HAND_YAML = """\
duration: 2.0
pushes:
  - {start: 0.3, duration: 1.6, peak: 40.0, profile: hand, target_m: 0.08, move_s: 1.0, location: 0.38, direction: up}
"""


def test_a_hand_s_target_is_placed_from_its_first_push_along_its_force():
    """p0 + target_m d0 with d0 the first nonzero force's direction and p0 that sample's point less its
    displacement; samples before the force acts (nan points) and a zero force do not choose them."""
    origin, direction = np.array([0.3, 0.1, 0.5]), np.array([0.0, -0.6, 0.8])
    disp = np.array([np.nan, 0.0, 0.002, 0.01, 0.03])
    target = np.array([0.0, 0.001, 0.01, 0.03, 0.05])
    magnitude = np.array([0.0, 0.0, 4.0, 9.0, 12.0])
    drift = np.array([0.0, 0.0, 0.0, 0.002, 0.004])[:, None] * np.array([1.0, 0.0, 0.0])  # off d0: the arc
    points = origin + disp[:, None] * direction + drift
    points[0] = np.nan
    forces = magnitude[:, None] * direction
    targets, goal = hand_target_points(points, forces, target, disp, 0.05)
    np.testing.assert_allclose(targets, origin + target[:, None] * direction, atol=1e-15)
    np.testing.assert_allclose(goal, origin + 0.05 * direction, atol=1e-15)
    never = hand_target_points(points, 0.0 * forces, target, disp, 0.05)
    assert np.all(np.isnan(never[0])) and np.all(np.isnan(never[1]))


@pytest.fixture(scope="module")
def hand_results(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("hand")
    (root / "hand_up.yaml").write_text(HAND_YAML, encoding="utf-8")
    out = root / "results"
    run_suite(make_jobs(load_scenarios([root / "hand_up.yaml"]), ["admittance"]), SerialExecutor(), ResultsWriter(out))
    return out


def test_a_hand_run_s_target_and_goal_are_drawn_where_they_are_in_the_world(hand_results):
    """The replay's goal and target are the episode's own p0 + distance d0 (the same run, simulated again here for
    its HandPush), the recorded contact points' displacement along d0 from that p0 is the trace's, and the overlay
    draws the ring and the cross at their projections (the drawing changes nothing farther away)."""
    (run,) = load_results([hand_results]).runs
    replay = load_replay(run, 2)
    trace, _ = load_trace(run)
    scenario = load_scenario(hand_results.parent / "hand_up.yaml")
    episode = Episode(scenario, controllers.make("admittance", scenario.robot, None, scenario.sensor_profiles), seed=0)
    while not episode.done:
        episode.step()
    origin, direction = np.array(episode.task.hands[0].origin_m), np.array(episode.task.hands[0].direction)
    episode.close()
    goal, targets = replay.goals_m[0], replay.targets_m[:, 0]
    hand = np.isfinite(trace["hand0_target_m"])
    assert hand.sum() > 100 and np.all(np.isfinite(targets[hand])) and np.all(np.isnan(targets[~hand]))
    # to 1e-6 m (a pixel is ~3 mm here): the recorded points have 10 digits and come from PyBullet's
    # single-precision frames, the hand's displacement from the chain's kinematics
    np.testing.assert_allclose(goal, origin + 0.08 * direction, atol=1e-6)
    np.testing.assert_allclose(targets[hand], origin + trace["hand0_target_m"][hand, None] * direction, atol=1e-6)
    acting = hand & (np.linalg.norm(replay.forces_n[:, 0], axis=1) > 0)
    along = (replay.points_m[acting, 0] - origin) @ direction
    np.testing.assert_allclose(along, trace["hand0_disp_m"][acting], atol=1e-6)
    i = int(np.flatnonzero(hand)[0])  # the target at p0, 8 cm from the goal
    with Scene(load_robot("jaco2dof"), 320, 240) as scene:
        image, camera = scene.render(replay.q_rad[i]), scene.camera
    kwargs = dict(label="x", time_s=0.0, points_m=np.zeros((1, 3)), forces_n=np.zeros((1, 3)), force_names=["p"])
    plain = draw_overlay(image, camera, **kwargs)
    marked = draw_overlay(image, camera, targets_m=targets[i : i + 1], goals_m=goal[None], **kwargs)
    changed = np.argwhere(np.any(plain != marked, axis=2))[:, ::-1]  # (x, y)
    centres = camera.project(np.array([targets[i], goal]))
    assert np.hypot(*(centres[0] - centres[1])) > 2 * MARKER_PX  # two markers, not one
    nearest = np.min(np.linalg.norm(changed[:, None, :] - centres[None], axis=2), axis=1)
    assert len(changed) > 20 and nearest.max() <= MARKER_PX * np.sqrt(2) + 2
    assert np.all(marked[changed[:, 1], changed[:, 0]] == np.array(force_colour(0)))  # every channel
    for centre in centres:  # each marker drew near its centre
        assert np.min(np.linalg.norm(changed - centre, axis=1)) <= MARKER_PX


# -- the command ---------------------------------------------------------------------------------------------------
def test_render_writes_a_gif_of_the_controllers_side_by_side(results_dir, tmp_path, capsys):
    out = tmp_path / "push1.gif"
    assert main(["render", str(results_dir), "--scenario", "push1", "-o", str(out), "--fps", "5"]) == 0
    assert "10 frames at 5 fps; push1, seed 0: position, admittance" in capsys.readouterr().out
    with Image.open(out) as gif:
        size, n_frames = gif.size, gif.n_frames
    assert size == (2 * 320, 240) and n_frames > 5  # identical frames may merge; most differ (the clock)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ([], r"2 scenarios; choose one with --scenario"),
        (["--scenario", "push1", "--controllers", "skin"], r"--controllers: no run of skin in push1"),
        (["--scenario", "push1", "--seed", "3"], r"--seed: push1 has no run with seed 3"),
        (["--scenario", "push1", "-o", "x.avi"], r"-o x.avi: unknown format '.avi' \(accepted: .gif, .mp4\)"),
        (["--scenario", "push1", "--fps", "0"], r"--fps must be > 0"),
    ],
)
def test_bad_render_requests_exit_2_saying_why(results_dir, args, message, capsys):
    assert main(["render", str(results_dir), *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("touchbench: render: ") and re.search(message, err), err


def test_an_mp4_without_ffmpeg_is_a_clear_error(results_dir, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(shutil, "which", lambda name: None)
    out = tmp_path / "push1.mp4"
    assert main(["render", str(results_dir), "--scenario", "push1", "-o", str(out)]) == 2
    assert "an .mp4 needs ffmpeg, which is not on this machine's PATH" in capsys.readouterr().err
    assert not out.exists()


def test_a_missing_or_malformed_trace_is_named(results_dir, tmp_path, capsys):
    copy = _copy(results_dir, tmp_path)
    trace = copy / "traces" / "push1__admittance__seed0.csv"
    args = ["render", str(copy), "--scenario", "push1", "-o", str(tmp_path / "x.gif")]
    text = trace.read_text()
    trace.write_text(text.replace("q2,", "qq2,", 1))  # a column gone
    assert main(args) == 2
    assert f"{trace}: malformed trace: no column(s) q2" in capsys.readouterr().err
    trace.write_text(text.splitlines()[0] + "\n1,2,oops\n")  # not numbers
    assert main(args) == 2
    assert f"trace file unreadable: {trace}" in capsys.readouterr().err
    trace.unlink()
    assert main(args) == 2
    assert f"trace file missing: {trace}" in capsys.readouterr().err
    assert not (tmp_path / "x.gif").exists()


def test_a_trace_with_one_joint_too_many_is_malformed(results_dir, tmp_path):
    copy = _copy(results_dir, tmp_path)
    run = next(r for r in load_results([copy]).runs if r.scenario == "still")
    lines = run.trace_path.read_text().splitlines()
    run.trace_path.write_text("\n".join([lines[0] + ",q3", *(line + ",0" for line in lines[1:])]) + "\n")
    with pytest.raises(RenderError, match=re.escape(f"{run.trace_path}: malformed trace: more joints")):
        load_replay(run, 2)


def test_gui_without_a_display_exits_2_before_any_run(tmp_path, monkeypatch, capsys, write_scenario):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr(sys, "platform", "linux")
    out = tmp_path / "out"
    assert main(["run", str(write_scenario(IDLE_YAML)), "--gui", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "--gui needs a display" in err and "touchbench render RESULTS" in err
    assert not out.exists()


# -- the report ----------------------------------------------------------------------------------------------------
def test_report_animate_embeds_one_animation_per_scenario_and_changes_nothing_else(results_dir, tmp_path):
    plain, animated = tmp_path / "plain", tmp_path / "animated"
    plain.mkdir()
    animated.mkdir()
    build_report([results_dir], plain)
    assert main(["report", str(results_dir), "-o", str(animated), "--animate"]) == 0
    html = (animated / "report.html").read_text()
    gifs = re.findall(r'<figure><img alt="([^"]+): replay" src="data:image/gif;base64,[^"]+">.*?</figure>\n', html)
    assert sorted(gifs) == ["push1", "still"]
    md = (animated / "report.md").read_text()
    links = re.findall(r"_Animation: \[[^]]+\]\((animations/[^)]+\.gif)\)\._\n\n", md)
    assert len(links) == 2
    for link in links:
        with Image.open(animated / link) as gif:
            assert gif.format == "GIF" and gif.n_frames > 1
    # without the animations, the report is the plain one, byte for byte
    stripped_html = re.sub(
        r'<figure><img alt="[^"]+: replay" src="data:image/gif;base64,[^"]+">.*?</figure>\n', "", html
    )
    assert stripped_html == (plain / "report.html").read_text()
    assert re.sub(r"_Animation: [^\n]+\n\n", "", md) == (plain / "report.md").read_text()
    assert not (plain / "animations").exists()


def test_report_animate_says_what_a_hand_s_markers_are_only_where_it_draws_them(hand_results, results_dir, tmp_path):
    marker_text = "goal is the cross, and its target on the way there the ring."  # the animation's caption, in HTML
    for results, hands in ((hand_results, True), (results_dir, False)):
        out = tmp_path / results.parent.name
        assert main(["report", str(results), "-o", str(out), "--animate"]) == 0
        assert (marker_text in (out / "report.html").read_text()) is hands


def test_report_animate_notes_a_scenario_it_cannot_draw(results_dir, tmp_path):
    copy = _copy(results_dir, tmp_path)
    for trace in (copy / "traces").glob("still__*"):
        trace.unlink()
    assert main(["report", str(copy), "--animate"]) == 0
    html = (copy / "report.html").read_text()
    assert html.count("data:image/gif") == 1 and "Not animated: still / position / seed 0: trace file missing" in html


def test_an_mp4_pipes_every_frame_to_ffmpeg(results_dir, tmp_path, monkeypatch, capsys):
    """A stand-in ffmpeg on PATH (this machine has none) records its arguments and the bytes it was sent."""
    fake = tmp_path / "bin" / "ffmpeg"
    fake.parent.mkdir()
    fake.write_text(
        f"#!{sys.executable}\nimport sys\ndata = sys.stdin.buffer.read()\n"
        "open(sys.argv[-1], 'w').write(' '.join(sys.argv[1:-1]) + '\\n' + str(len(data)))\n"
    )
    fake.chmod(0o755)
    monkeypatch.setenv("PATH", f"{fake.parent}:{os.environ['PATH']}")
    out = tmp_path / "push1.mp4"
    assert main(["render", str(results_dir), "--scenario", "push1", "-o", str(out), "--fps", "5"]) == 0
    arguments, sent = out.read_text().splitlines()
    assert "-f rawvideo -pix_fmt rgb24 -s 640x240 -r 5 -i -" in arguments
    assert int(sent) == 10 * 640 * 240 * 3  # ten frames of two 320 x 240 panels, RGB
