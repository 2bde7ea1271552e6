"""The frames of one animation: the selected runs side by side (one panel each, left to right), sampled at a
fixed frame rate from t = 0 to the longest run's end, each panel its run's recorded pose and forces at that
time. A run that ended early holds its last pose, marked as ended."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from pathlib import Path

import numpy as np

from bench.render.errors import RenderError
from bench.render.overlay import draw_overlay
from bench.render.replay import Replay, load_replay
from bench.render.scene import Scene
from bench.render.selection import Selection, select_runs
from bench.render.writers import gif_bytes
from bench.reporting.load import Results, Run
from bench.spec.kinds import KINDS
from bench.spec.robot import RobotDescriptor, load_robot
from bench.util.yamlio import InputError, load_yaml

DEFAULT_FPS = 10.0
DEFAULT_PANEL_PX = (320, 240)
REPORT_FPS = 5.0  # the report's animations (docs/render.md: the suite's report stays under 15 MB)
REPORT_PANEL_PX = (320, 240)


def robot_for(run: Run) -> RobotDescriptor:
    """The robot the run's scenario names (its file, when still there), else its kind's default robot."""
    spec = KINDS[run.kind].default_robot
    scenario_file = run.record.get("scenario_file")
    if scenario_file and Path(scenario_file).is_file():
        try:
            data, _ = load_yaml(Path(scenario_file))
        except InputError:
            data = None
        if isinstance(data, dict) and isinstance(data.get("robot"), str):
            spec = data["robot"]
        try:
            return load_robot(spec, relative_to=Path(scenario_file))
        except (ValueError, InputError) as exc:
            raise RenderError(f"{scenario_file}: robot {spec!r}: {exc}") from None
    return load_robot(spec)


def frame_times(end_s: float, fps: float) -> np.ndarray:
    """0, 1/fps, ... up to end_s (inclusive when it falls on a frame)."""
    return np.arange(int(np.floor(end_s * fps + 1e-9)) + 1) / fps


class Animation:
    """The runs of a selection, ready to draw: `len()` frames, `frames()` yields them (RGB uint8, panels in a
    row). Opens the traces on construction (RenderError names a bad one), the renderer on iteration."""

    def __init__(self, selection: Selection, *, fps: float = DEFAULT_FPS, panel_px: tuple[int, int] = DEFAULT_PANEL_PX):
        if fps <= 0:
            raise RenderError(f"--fps must be > 0, not {fps:g}")
        width, height = panel_px
        if width < 32 or height < 24:
            raise RenderError(f"a panel needs at least 32 x 24 pixels, not {width} x {height}")
        self.selection = selection
        self.robot = robot_for(selection.runs[0])
        self.replays: list[Replay] = [load_replay(run, self.robot.dof) for run in selection.runs]
        self.fps = fps
        self.panel_px = panel_px
        self.times_s = frame_times(max(replay.end_s for replay in self.replays), fps)

    def __len__(self) -> int:
        return len(self.times_s)

    def frames(self, progress: Callable[[int], None] | None = None) -> Iterator[np.ndarray]:
        """Each frame in time order; progress(1) after each."""
        with Scene(self.robot, *self.panel_px) as scene:
            cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}  # panel -> (q, image): a still arm is drawn once
            for time_s in self.times_s:
                panels = []
                for p, replay in enumerate(self.replays):
                    i = replay.sample_at(time_s)
                    q = replay.q_rad[i]
                    if p not in cache or not np.array_equal(cache[p][0], q):
                        cache[p] = (q, scene.render(q))
                    panels.append(
                        draw_overlay(
                            cache[p][1],
                            scene.camera,
                            label=replay.label,
                            time_s=float(time_s),
                            points_m=replay.points_m[i],
                            forces_n=replay.forces_n[i],
                            force_names=replay.force_names,
                            targets_m=replay.targets_m[i],
                            goals_m=replay.goals_m,
                            m_per_n=replay.arrow_m_per_n,
                            ended=time_s > replay.end_s + 1e-9,
                            show_time=p == 0,
                        )
                    )
                yield np.hstack(panels)
                if progress is not None:
                    progress(1)


def render_frames(selection: Selection, *, fps: float = DEFAULT_FPS, panel_px=DEFAULT_PANEL_PX) -> list[np.ndarray]:
    """Every frame of the selection, as a list (tests and small animations)."""
    return list(Animation(selection, fps=fps, panel_px=panel_px).frames())


def report_animation(runs: Sequence[Run], order: Sequence[str] = ()) -> bytes:
    """A scenario's animation for the report: every controller with a trace, the lowest seed, REPORT_FPS and
    REPORT_PANEL_PX; a GIF. RenderError (a ResultsError) if none can be drawn."""
    runs = list(runs)
    selection = select_runs(Results([], runs, []), scenario=runs[0].scenario, order=order)
    animation = Animation(selection, fps=REPORT_FPS, panel_px=REPORT_PANEL_PX)
    return gif_bytes(animation.frames(), REPORT_FPS)
