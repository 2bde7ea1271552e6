"""The push figures: per scenario the stacked time plot; pooled, deadband and delay against location
(Pugach et al. Fig. 10's question), estimate confusion matrices (Fig. 9b) and error histograms (Fig. 9a).

Inputs are run records and their traces; nothing here simulates.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from bench.reporting.load import Run, finite
from bench.reporting.samples import force_magnitude_n, joint_count, rms_norm_nm
from bench.reporting.stats import Spread, by_seed
from bench.reporting.style import ONSET_COLOUR, PUSH_SHADE, TRUTH_COLOUR
from bench.sim.trace import Trace
from bench.spec.kinds import PUSH
from bench.spec.pushes import CLASS_NAMES, HAND_PROFILE
from bench.util.figures import new_figure, new_stacked_figure


@dataclass(frozen=True)
class Curve:
    """One run with its trace, as drawn."""

    run: Run
    trace: Trace

    @property
    def label(self) -> str:
        return self.run.controller if self.run.ok else f"{self.run.controller} ({self.run.status.upper()})"


def _sample_at(t: np.ndarray, time_s: float) -> int:
    return int(np.clip(np.searchsorted(t, time_s - 1e-9), 0, len(t) - 1))


def _shade_pushes(axes: Sequence[Any], pushes: Sequence[dict[str, Any]]) -> None:
    for push in pushes:
        start, duration = finite(push.get("start")), finite(push.get("duration"))
        if start is None or duration is None:
            continue
        for ax in axes:
            ax.axvspan(start, start + duration, color=PUSH_SHADE, alpha=0.6, lw=0, zorder=0)
        axes[0].annotate(
            f"#{push.get('index')}", (start, 0.97), xycoords=("data", "axes fraction"), va="top", fontsize=8
        )


def _onsets(curves: Sequence[Curve], n_pushes: int) -> list[float]:
    """Each push's onset, from the first run that recorded one (the scripted force is the same for all)."""
    out = []
    for k in range(n_pushes):
        for curve in curves:
            pushes = curve.run.pushes
            onset = finite(pushes[k].get("onset_time_s")) if k < len(pushes) else None
            if onset is not None:
                out.append(onset)
                break
    return out


def scenario_figure(
    title: str, pushes: Sequence[dict[str, Any]], curves: Sequence[Curve], colours: Mapping[str, str]
) -> Figure:
    """Stacked on one time axis: applied force with the push windows shaded; every controller's joint
    angles and references; estimated and true joint torques. Onsets are dotted lines; each
    controller's response is a triangle in its colour; a run that ended early ends in a cross."""
    dof = max(1, max(joint_count(c.trace) for c in curves))
    n_panels = 1 + 2 * dof
    fig = new_stacked_figure(11.0, 1.4 + 1.5 * n_panels, top_in=0.4, bottom_in=1.0)
    axes = fig.subplots(
        n_panels, 1, sharex=True, gridspec_kw={"height_ratios": [1.0] + [1.25] * (2 * dof), "hspace": 0.12}
    )
    force_ax, q_axes, tau_axes = axes[0], axes[1 : 1 + dof], axes[1 + dof :]
    longest = max(curves, key=lambda c: len(c.trace)).trace
    force_ax.plot(longest.t, force_magnitude_n(longest), color=TRUTH_COLOUR, lw=1.2)
    _shade_pushes(axes, pushes)
    for onset in _onsets(curves, len(pushes)):
        for ax in axes:
            ax.axvline(onset, color=ONSET_COLOUR, ls=":", lw=1.0)
    for curve in curves:
        _draw_run(curve, colours[curve.run.controller], force_ax, q_axes, tau_axes)
    force_ax.set_ylabel("|force|, N")
    force_ax.margins(y=0.15)
    for j, ax in enumerate(q_axes, start=1):
        ax.set_ylabel(f"q{j}, deg")
    for j, ax in enumerate(tau_axes, start=1):
        ax.set_ylabel(f"tau{j}, N m")
    for ax in axes:
        ax.grid(True, lw=0.3, alpha=0.5)
    axes[-1].set_xlabel("time, s")
    handles = [Line2D([], [], color=colours[c.run.controller], lw=2.5, label=c.label) for c in curves]
    handles += [
        Line2D([], [], color="0.3", lw=1.3, label="q / estimate"),
        Line2D([], [], color="0.3", lw=0.9, ls="--", label="reference"),
        Line2D([], [], color="0.3", lw=1.0, ls=":", label="true torque"),
        Line2D([], [], color="0.3", ls="", marker="v", label="response"),
        Line2D([], [], color=ONSET_COLOUR, lw=1.0, ls=":", label="onset"),
    ]
    fig.legend(handles=handles, loc="lower center", ncols=min(len(handles), 6), fontsize=8, frameon=False)
    fig.suptitle(title, fontsize=11, y=1 - 0.08 / fig.get_figheight(), va="top")
    return fig


def _draw_run(curve: Curve, colour: str, force_ax: Any, q_axes: Sequence[Any], tau_axes: Sequence[Any]) -> None:
    trace, run = curve.trace, curve.run
    t = trace.t
    if len(t) == 0:
        return
    for j, ax in enumerate(q_axes, start=1):
        if f"q{j}" not in trace:
            continue
        q_deg = np.rad2deg(trace[f"q{j}"])
        ax.plot(t, q_deg, color=colour, lw=1.3)
        if f"q{j}_ref" in trace:
            ax.plot(t, np.rad2deg(trace[f"q{j}_ref"]), color=colour, lw=0.9, ls="--", alpha=0.8)
        for push in run.pushes:
            response = finite(push.get("response_time_s"))
            if response is not None:
                ax.plot(response, q_deg[_sample_at(t, response)], marker="v", color=colour, mec="black", mew=0.5)
        if not run.ok:
            ax.plot(t[-1], q_deg[-1], marker="X", color=colour, mec="black", ms=9)
    for j, ax in enumerate(tau_axes, start=1):
        if f"tau{j}_true" in trace:
            ax.plot(t, trace[f"tau{j}_true"], color=colour, lw=1.0, ls=":")
        if f"tau{j}_est" in trace and np.any(np.isfinite(trace[f"tau{j}_est"])):
            ax.plot(t, trace[f"tau{j}_est"], color=colour, lw=1.2)
    for push in run.pushes:
        response, force = finite(push.get("response_time_s")), finite(push.get("deadband_force_n"))
        if response is not None and force is not None:
            force_ax.plot(response, force, marker="v", color=colour, mec="black", mew=0.5)


def hand_figure(
    title: str, pushes: Sequence[dict[str, Any]], curves: Sequence[Curve], colours: Mapping[str, str]
) -> Figure | None:
    """Per hand push, on one time axis: the hand's target (black, dashed) and each controller's contact point,
    along the hand's direction from where it started; below, the hand's force. None without hand pushes."""
    hands = [p["index"] for p in pushes if p.get("profile") == HAND_PROFILE]
    if not hands:
        return None
    fig = new_stacked_figure(11.0, 1.4 + 3.2 * len(hands), top_in=0.4, bottom_in=0.8)
    axes = np.atleast_2d(fig.subplots(2 * len(hands), 1, sharex=True, gridspec_kw={"hspace": 0.12})).reshape(-1, 2)
    for (move_ax, force_ax), k in zip(axes, hands, strict=True):
        drawn_target = False
        for curve in curves:
            trace = curve.trace
            if f"hand{k}_disp_m" not in trace:
                continue
            t, colour = trace.t, colours[curve.run.controller]
            if not drawn_target:
                move_ax.plot(t, trace[f"hand{k}_target_m"] * 1000, color="black", ls="--", lw=1.2)
                drawn_target = True
            move_ax.plot(t, trace[f"hand{k}_disp_m"] * 1000, color=colour, lw=1.3)
            inside = np.isfinite(trace[f"hand{k}_disp_m"])
            force = np.linalg.norm(trace.stack([f"f{k}x", f"f{k}y", f"f{k}z"]), axis=1)
            force_ax.plot(t, np.where(inside, force, np.nan), color=colour, lw=1.2)
        move_ax.set_ylabel(f"hand {k}: moved, mm")
        force_ax.set_ylabel(f"hand {k}: force, N")
        for ax in (move_ax, force_ax):
            ax.grid(True, lw=0.3, alpha=0.5)
    _shade_pushes(list(axes.ravel()), pushes)
    axes[-1][1].set_xlabel("time, s")
    handles = [Line2D([], [], color=colours[c.run.controller], lw=2.5, label=c.label) for c in curves]
    handles.append(Line2D([], [], color="black", lw=1.2, ls="--", label="the hand's target"))
    fig.legend(handles=handles, loc="lower center", ncols=min(len(handles), 6), fontsize=8, frameon=False)
    fig.suptitle(title, fontsize=11, y=1 - 0.08 / fig.get_figheight(), va="top")
    return fig


def location_figure(runs: Sequence[Run], controllers: Sequence[str], colours: Mapping[str, str]) -> Figure | None:
    """Force at response and delay against push location, per controller (medians over seeds with their
    range); pushes with no response in any seed are crosses along the top."""
    data = {c: _location_points([r for r in runs if r.controller == c and r.kind == PUSH]) for c in controllers}
    if not any(points or misses for points, misses in data.values()):
        return None
    fig = new_figure(11.0, 4.2)
    force_ax, delay_ax = fig.subplots(1, 2, sharex=True)
    width = max(0.004, 0.012 / max(1, len(controllers)))
    for i, controller in enumerate(controllers):
        points, misses = data[controller]
        offset = (i - (len(controllers) - 1) / 2) * width
        colour = colours[controller]
        for ax, index in ((force_ax, 1), (delay_ax, 2)):
            kept = [(p[0] + offset, p[index]) for p in points if p[index] is not None]
            if kept:
                x = np.array([k[0] for k in kept])
                med = np.array([k[1].median for k in kept])
                err = np.array([[k[1].median - k[1].low, k[1].high - k[1].median] for k in kept]).T
                ax.errorbar(x, med, yerr=err, fmt="o", color=colour, ms=5, capsize=2, label=controller)
            if misses:
                ax.plot(
                    np.array(misses) + offset,
                    np.full(len(misses), 0.96),
                    "x",
                    color=colour,
                    ms=7,
                    mew=1.8,
                    transform=ax.get_xaxis_transform(),
                )
    force_ax.set_ylabel("force at response (deadband), N")
    delay_ax.set_ylabel("delay (response - onset), s")
    for ax in (force_ax, delay_ax):
        ax.set_xlabel("push location along the link, m (joint → tip)")
        ax.set_ylim(bottom=0)
        ax.grid(True, lw=0.3, alpha=0.5)
    handles = [Line2D([], [], color=colours[c], marker="o", ls="", label=c) for c in controllers]
    handles.append(Line2D([], [], color="0.3", marker="x", ls="", mew=1.8, label="no response (top)"))
    fig.legend(handles=handles, loc="outside upper center", ncols=len(handles), fontsize=8, frameon=False)
    return fig


def _location_points(runs: Sequence[Run]) -> tuple[list[tuple[float, Spread | None, Spread | None]], list[float]]:
    """Per (scenario, push): (location, force spread, delay spread) over seeds; locations never responded to."""
    per_push: dict[tuple[str, int], list[dict[str, Any]]] = {}
    for seed_runs in by_seed(runs).values():
        for run in seed_runs:
            for push in run.pushes:
                if push.get("onset_time_s") is not None and finite(push.get("location")) is not None:
                    per_push.setdefault((run.scenario, push["index"]), []).append(push)
    points, misses = [], []
    for pushes in per_push.values():
        location = float(pushes[0]["location"])
        responded = [p for p in pushes if p.get("responded")]
        if not responded:
            misses.append(location)
            continue
        force = Spread.of(finite(p.get("deadband_force_n")) for p in responded)
        delay = Spread.of(finite(p.get("delay_s")) for p in responded)
        points.append((location, force, delay))
    return points, misses


def confusion_figure(confusions: Mapping[str, Mapping[str, Mapping[str, int]]]) -> Figure:
    """Per controller: true direction class (rows) against the estimate's (columns, 'none' = no estimate),
    coloured by row share, annotated with sample counts."""
    est_classes = (*CLASS_NAMES, "none")
    fig = new_figure(3.6 * len(confusions) + 0.6, 3.9)
    axes = np.atleast_1d(fig.subplots(1, len(confusions)))
    image = None
    for ax, (controller, confusion) in zip(axes, confusions.items(), strict=True):
        counts = np.array([[confusion.get(t, {}).get(e, 0) for e in est_classes] for t in CLASS_NAMES], dtype=float)
        totals = counts.sum(axis=1, keepdims=True)
        share = np.divide(counts, totals, out=np.zeros_like(counts), where=totals > 0)
        image = ax.imshow(share, cmap="Blues", vmin=0, vmax=1)
        for (i, j), n in np.ndenumerate(counts):
            if n:
                ax.text(
                    j,
                    i,
                    f"{n:.0f}",
                    ha="center",
                    va="center",
                    fontsize=7,
                    color="white" if share[i, j] > 0.6 else "black",
                )
        right = float(np.trace(counts[:, : len(CLASS_NAMES)]))
        total = float(counts.sum())
        ax.set_title(f"{controller}: {right / total:.0%} right" if total else controller, fontsize=10)
        ax.set_xticks(range(len(est_classes)), est_classes, fontsize=8)
        ax.set_yticks(range(len(CLASS_NAMES)), CLASS_NAMES, fontsize=8)
        ax.set_xlabel("estimated direction")
        ax.set_ylabel("true direction")
    if image is not None:
        fig.colorbar(image, ax=list(axes), shrink=0.8, label="share of the true class's samples")
    return fig


def error_histogram_figure(errors: Mapping[str, np.ndarray], colours: Mapping[str, str]) -> Figure:
    """Per controller, a histogram of tau_est - tau_true (both joints pooled) over the counted samples; each
    panel spans its own 99.5% of the values (the estimators' errors differ by orders of magnitude)."""
    fig = new_figure(min(16.0, 4.0 * len(errors) + 0.5), 3.8)
    axes = np.atleast_1d(fig.subplots(1, len(errors)))
    for ax, (controller, error) in zip(axes, errors.items(), strict=True):
        values = error.ravel()
        limit = max(float(np.quantile(np.abs(values), 0.995)), 0.05) if values.size else 1.0
        outside = int(np.sum(np.abs(values) > limit))
        ax.hist(values, bins=np.linspace(-limit, limit, 61), color=colours[controller], alpha=0.85)
        ax.axvline(0.0, color="black", lw=0.8)
        ax.set_title(f"{controller}: RMS |error| {rms_norm_nm(error):.2f} N m", fontsize=10)
        beyond = f"; {outside} beyond ±{limit:.2g}" if outside else ""
        ax.set_xlabel(f"tau_est - tau_true, N m ({len(error)} samples{beyond})", fontsize=9)
        ax.grid(True, lw=0.3, alpha=0.5)
    axes[0].set_ylabel("samples (both joints)")
    return fig


def direction_error_figure(errors_deg: Mapping[str, list[float]], colours: Mapping[str, str]) -> Figure:
    """Per controller, a histogram of its pushes' direction_error_deg (the median angle between the torque
    estimate and the truth; 90 deg is no information), 0-180 deg in 10 deg bins."""
    fig = new_figure(min(16.0, 3.6 * len(errors_deg) + 0.6), 3.6)
    axes = np.atleast_1d(fig.subplots(1, len(errors_deg), sharey=True))
    for ax, (controller, values) in zip(axes, errors_deg.items(), strict=True):
        ax.hist(values, bins=np.arange(0.0, 190.0, 10.0), color=colours[controller], alpha=0.85)
        ax.axvline(45.0, color="0.4", ls="--", lw=0.8)
        median = float(np.median(values)) if values else float("nan")
        ax.set_title(f"{controller}: median {median:.0f} deg ({len(values)} pushes)", fontsize=10)
        ax.set_xlabel("estimate direction error, deg", fontsize=9)
        ax.set_xlim(0.0, 180.0)
        ax.grid(True, lw=0.3, alpha=0.5)
    axes[0].set_ylabel("pushes")
    return fig


def pad_image(frame: np.ndarray, rows: int, cols: int) -> np.ndarray:
    """A pad frame (pad_v<i>, i = col * rows + row: along the arc first) as an image, rows x cols."""
    return np.asarray(frame).reshape(cols, rows).T


def pad_frames_figure(frames: Sequence[tuple[str, np.ndarray]], rows: int, cols: int) -> Figure:
    """The tool pad's cell voltages, one panel per contact case (Wang and Li Fig. 2): each case's frame with the
    largest summed voltage, rows across the pad, columns along its arc, on one colour scale."""
    n = len(frames)
    per_row = min(n, 3)
    lines = -(-n // per_row)
    fig = new_figure(3.3 * per_row + 0.8, 1.9 * lines + 0.6)
    axes = np.atleast_1d(fig.subplots(lines, per_row, squeeze=False)).ravel()
    top = max(float(np.max(frame)) for _, frame in frames) or 1.0
    image = None
    for ax, (name, frame) in zip(axes, frames, strict=False):
        image = ax.imshow(pad_image(frame, rows, cols), vmin=0.0, vmax=top, cmap="viridis", aspect="equal")
        pressed = int(np.count_nonzero(frame))
        ax.set_title(f"{name}\n{pressed} cells, max {np.max(frame):.2f} V", fontsize=8)
        ax.set_xticks([])
        ax.set_yticks([])
    for ax in axes[n:]:
        ax.set_visible(False)
    if image is not None:
        fig.colorbar(image, ax=axes[:n].tolist(), label="cell voltage, V", shrink=0.8)
    return fig
