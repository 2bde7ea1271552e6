"""Contact-task metrics: pure functions of a contact trace and its task (definitions: docs/wangli.md, "Metrics").

Forces are the true normal force between tool and skin (fn_true_n), not a sensor's reading, so that a
controller is judged by what the skin felt.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from bench.results.schema import CONTACT_METRIC_KEYS
from bench.sim.trace import Trace


@dataclass(frozen=True)
class ContactThresholds:
    touch_force_n: float = 0.1  # first contact: the first sample with at least this normal force
    overshoot_window_s: float = 1.0  # the first contact's transient: this long after the onset
    settle_hold_s: float = 0.25  # settled: inside the band from then to the settling window's end, at least this long


DEFAULT_CONTACT_THRESHOLDS = ContactThresholds()


def settle_window_end_s(task, duration_s: float) -> float:
    """Settling is judged while the task holds still at its first desired force: until the path starts
    (if there is one) or the desired force first changes, else the end."""
    end = duration_s
    if task.path_length_m > 0:
        end = min(end, task.path_start_s)
    times, forces = task.force_breakpoints()
    for i in range(len(times) - 1):
        if forces[i + 1] != forces[i]:  # the desired force starts changing at times[i]
            return min(end, float(times[i]))
    return end


def contact_metrics(
    trace: Trace, task, duration_s: float, th: ContactThresholds = DEFAULT_CONTACT_THRESHOLDS
) -> dict[str, Any]:
    """Every contact-task metric of one run."""
    out: dict[str, Any] = dict.fromkeys(CONTACT_METRIC_KEYS)
    if len(trace) == 0:
        return out
    t, fn, fd = trace.t, trace["fn_true_n"], trace["fd_n"]
    out["desired_force_n"] = float(np.mean(fd))
    out.update(pad_metrics(trace))
    touching = np.flatnonzero(fn >= th.touch_force_n)
    if touching.size == 0:
        return out
    onset = int(touching[0])
    error = fn[onset:] - fd[onset:]
    out["contact_onset_s"] = float(t[onset])
    out["force_rmse_n"] = float(np.sqrt(np.mean(error**2)))
    out["peak_force_n"] = float(np.max(fn))
    transient = (t >= t[onset]) & (t < t[onset] + th.overshoot_window_s)
    out["first_contact_overshoot_n"] = float(max(0.0, np.max(fn[transient] - fd[transient])))
    end = settle_window_end_s(task, duration_s)
    window = np.flatnonzero((t >= t[onset]) & (t < end - 1e-9))
    if window.size:
        outside = np.flatnonzero(np.abs(fn[window] - fd[window]) > task.force_settle_band_n)
        first_inside = 0 if outside.size == 0 else int(outside[-1]) + 1  # in the band from here to the end
        if first_inside < window.size and t[window[-1]] - t[window[first_inside]] >= th.settle_hold_s - 1e-9:
            out["settling_time_s"] = float(t[window[first_inside]] - t[onset])
    path_from = max(t[onset], task.path_start_s) if task.path_length_m > 0 else t[onset]
    on_path = t >= path_from - 1e-9
    errors = trace["path_error_m"][on_path]
    if errors.size and np.all(np.isfinite(errors)):
        out["path_error_m"] = float(np.sqrt(np.mean(errors**2)))
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in out.items()}


def fullest_pad_sample(trace: Trace) -> int | None:
    """The sample of the pad's fullest frame: the largest summed voltage (None without a pad or a pressed cell)."""
    if "pad_voltage_sum_v" not in trace:
        return None
    sums = np.nan_to_num(trace["pad_voltage_sum_v"], nan=0.0)
    return int(np.argmax(sums)) if np.any(sums > 0) else None


def pad_metrics(trace: Trace) -> dict[str, float | None]:
    """What the pad showed at its fullest (Wang and Li Exp. II, Fig. 2): the most pressed cells, the largest cell
    voltage and the largest summed voltage of the pressed cells over the run's frames, and the pressed cells' mean
    voltage at the frame of the largest sum."""
    names = {"pad_pressed_cells_max": "pad_pressed_cells", "pad_max_cell_voltage_v": "pad_max_cell_v"}
    names["pad_voltage_sum_max_v"] = "pad_voltage_sum_v"
    out: dict[str, float | None] = {}
    for metric, channel in names.items():
        values = trace[channel] if channel in trace else np.array([])
        values = values[np.isfinite(values)]
        out[metric] = float(np.max(values)) if values.size else None
    out["pad_mean_cell_voltage_v"] = None
    fullest = fullest_pad_sample(trace)
    cells = trace.columns.get("pad_pressed_cells")
    if fullest is not None and cells is not None and cells[fullest] > 0:  # the pressed cells' mean at that frame
        out["pad_mean_cell_voltage_v"] = float(trace["pad_voltage_sum_v"][fullest] / cells[fullest])
    return out


def contact_record_fields(result, scenario) -> dict[str, Any]:
    """A contact run's metric fields of its record: no pushes, no false motion, and `contact` (its skin and
    every contact metric, null when the run was skipped or failed before its first sample)."""
    spec = scenario.spec
    entry: dict[str, Any] = {"skin": spec.skin if isinstance(spec.skin, str) else spec.skin.model_dump()}
    pad = scenario.robot.tool.pad if scenario.robot.tool is not None else None
    entry["pad_shape"] = None if pad is None else [pad.rows, pad.cols]  # pad_v<i>: i = col * rows + row
    if result.trace is not None and len(result.trace) > 0:
        entry.update(contact_metrics(result.trace, spec.task, spec.duration))
    else:
        entry.update(dict.fromkeys(CONTACT_METRIC_KEYS))
    return {"false_motion_deg": None, "pushes": [], "contact": entry}
