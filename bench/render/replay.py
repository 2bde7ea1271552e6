"""A recorded run's trace read for drawing: its joint angles and, per sample, where each force acts and how.

Push traces give each push k's contact point and force (`p{k}x..`, `f{k}x..`, world frame, N); a hand push's
also its target along d0 from p0 (`hand{k}_target_m`, bench.episode.hand), placed in the world here. Contact-task
traces (Wang and Li) give the tool tip (`tip_x..`) and the true normal force (`fn_true_n`), which the skin
exerts on the tool along the surface's normal (bench.sim.contact_world: the skin lies flat, normal up).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bench.render.errors import RenderError
from bench.render.overlay import CONTACT_ARROW_M_PER_N, PUSH_ARROW_M_PER_N
from bench.reporting.load import Run, load_trace
from bench.sim.contact_world import SURFACE_NORMAL_UP
from bench.sim.trace import Trace
from bench.spec.kinds import CONTACT
from bench.spec.pushes import HAND_PROFILE


@dataclass(frozen=True)
class Replay:
    """One panel's recorded motion. Arrays are per sample: q_rad (n, dof); points_m and forces_n (n, k, 3)."""

    label: str
    path: Path
    t_s: np.ndarray
    q_rad: np.ndarray
    points_m: np.ndarray
    forces_n: np.ndarray
    force_names: tuple[str, ...]  # what each force is, for the text: `push #0`, `Fn`
    arrow_m_per_n: float  # the arrows' scale (a contact task's forces are a tenth of a push's)
    targets_m: np.ndarray  # (n, k, 3): a hand push's moving target in the world; nan for other forces
    goals_m: np.ndarray  # (k, 3): a hand push's goal, p0 + its target_m x d0; nan for other forces

    @property
    def end_s(self) -> float:
        return float(self.t_s[-1])

    def sample_at(self, time_s: float) -> int:
        """The last recorded sample at or before time_s (the state as recorded, never interpolated); the last
        sample after the run's end."""
        return max(0, int(np.searchsorted(self.t_s, time_s + 1e-9, side="right")) - 1)


def _columns(trace: Trace, names: list[str], path: Path) -> np.ndarray:
    missing = [name for name in names if name not in trace]
    if missing:
        raise RenderError(f"{path}: malformed trace: no column(s) {', '.join(missing)}")
    return trace.stack(names)


def load_replay(run: Run, dof: int) -> Replay:
    """The run's trace as a Replay; RenderError naming the trace file if it is missing or malformed."""
    trace, why = load_trace(run)
    where = f"{run.scenario} / {run.controller} / seed {run.seed}"
    if trace is None:
        raise RenderError(f"{where}: {why}")
    path = run.trace_path
    if len(trace) == 0:
        raise RenderError(f"{path}: malformed trace: no samples")
    t = trace.t
    q = _columns(trace, [f"q{i}" for i in range(1, dof + 1)], path)
    if f"q{dof + 1}" in trace:
        raise RenderError(f"{path}: malformed trace: more joints than the robot's {dof}")
    if not (np.all(np.isfinite(t)) and np.all(np.diff(t) > 0)):
        raise RenderError(f"{path}: malformed trace: its times are not finite and increasing")
    if run.kind == CONTACT:
        points = _columns(trace, ["tip_x", "tip_y", "tip_z"], path)[:, None, :]
        normal = _columns(trace, ["fn_true_n"], path)
        forces = (normal * SURFACE_NORMAL_UP)[:, None, :]
        names: tuple[str, ...] = ("Fn",)
        scale = CONTACT_ARROW_M_PER_N
        targets, goals = np.full_like(points, np.nan), np.full((1, 3), np.nan)
    else:
        n_pushes = len(run.pushes)
        points = np.zeros((len(t), n_pushes, 3))
        forces = np.zeros((len(t), n_pushes, 3))
        for k in range(n_pushes):
            points[:, k] = _columns(trace, [f"p{k}x", f"p{k}y", f"p{k}z"], path)
            forces[:, k] = _columns(trace, [f"f{k}x", f"f{k}y", f"f{k}z"], path)
        scale = PUSH_ARROW_M_PER_N
        names = tuple(f"push #{run.pushes[k].get('index', k)}" for k in range(n_pushes))
        targets, goals = np.full_like(points, np.nan), np.full((n_pushes, 3), np.nan)
        for k, push in enumerate(run.pushes):
            if push.get("profile") == HAND_PROFILE:
                along = _columns(trace, [f"hand{k}_target_m", f"hand{k}_disp_m"], path)
                targets[:, k], goals[k] = hand_target_points(points[:, k], forces[:, k], *along.T, push["target_m"])
    # A run that ended early keeps its recorded samples; nan joint angles (never written) are not drawable.
    finite = np.all(np.isfinite(q), axis=1)
    if not finite.any():
        raise RenderError(f"{path}: malformed trace: no sample has finite joint angles")
    keep = int(np.argmin(finite)) if not finite.all() else len(t)
    return Replay(
        run.controller,
        path,
        t[:keep],
        q[:keep],
        np.nan_to_num(points[:keep]),
        np.nan_to_num(forces[:keep]),
        names,
        scale,
        targets[:keep],
        goals,
    )


def hand_target_points(
    points_m: np.ndarray, forces_n: np.ndarray, target_along_m: np.ndarray, disp_m: np.ndarray, goal_distance_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """A hand push's target (n, 3) and goal (3,) in the world, from its recorded samples: p0 + target_along_m d0 and
    p0 + goal_distance_m d0 (the push's `target_m`). The trace records no p0 or d0. The hand's force acts along d0
    and never pulls, so d0 is the direction of its first nonzero force; p0 is the contact point recorded then,
    less its displacement along d0. That is exact when the point has not moved off d0's line by then. A hand
    starting on a resting arm pushes from its second period on, when the arm has not moved yet; one starting on
    a moving arm may push 0 N for longer, and the point's sideways drift until then shifts both markers.
    All nan if the hand never pushed."""
    magnitude = np.linalg.norm(forces_n, axis=1)
    acting = np.flatnonzero((magnitude > 0) & np.all(np.isfinite(points_m), axis=1) & np.isfinite(disp_m))
    if acting.size == 0:
        return np.full_like(points_m, np.nan), np.full(3, np.nan)
    first = acting[0]
    direction = forces_n[first] / magnitude[first]
    origin = points_m[first] - disp_m[first] * direction
    return origin + np.asarray(target_along_m)[:, None] * direction, origin + goal_distance_m * direction
