"""Push metrics: pure functions of a trace and the scenario's pushes (definitions: docs/results-and-metrics.md).

Every time is read at trace samples: the first sample at or past a threshold, with no interpolation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from bench.results.schema import HAND_FIELDS, PUSH_METRIC_KEYS
from bench.scoring.hand import hand_metrics
from bench.sim.trace import Trace
from bench.spec.pushes import CLASS_NAMES, dominant_class, push_window
from bench.util.constants import SATURATED_SAMPLES, SATURATION_SHARE


@dataclass(frozen=True)
class Thresholds:
    """Thresholds of the metric definitions (configurable, defaults as documented)."""

    onset_force_n: float = 0.5
    response_angle_deg: float = 0.5
    confounded_speed_deg_s: float = 1.0
    response_grace_s: float = 1.0
    direction_correct_deg: float = 45.0
    estimate_min_torque_nm: float = 0.2
    estimate_tie_fraction: float = 0.10
    plateau_fraction: float = 0.05  # apparent damping: samples whose force is within this of the push's peak
    plateau_min_samples: int = 10
    plateau_min_speed_m_s: float = 0.001
    saturation_share: float = SATURATION_SHARE  # overpowered (bench.util.constants; the run's guard uses the same)
    saturated_samples: int = SATURATED_SAMPLES


DEFAULT_THRESHOLDS = Thresholds()


@dataclass(frozen=True)
class PushWindow:
    """What the metrics need of one push: its index and time window."""

    index: int
    start: float
    duration: float
    move_s: float | None = None  # a hand push's: how long its target moves

    @property
    def end(self) -> float:
        return self.start + self.duration


def _joint_names(trace: Trace, prefix: str, suffix: str = "") -> list[str]:
    names = []
    j = 1
    while f"{prefix}{j}{suffix}" in trace:
        names.append(f"{prefix}{j}{suffix}")
        j += 1
    return names


def _first(mask: np.ndarray) -> int | None:
    hits = np.flatnonzero(mask)
    return int(hits[0]) if hits.size else None


def _num(value: float | None) -> float | None:
    """JSON-friendly: None for missing or non-finite values, else a float."""
    if value is None or not math.isfinite(value):
        return None
    return float(value)


def push_metrics(trace: Trace, push: PushWindow, th: Thresholds = DEFAULT_THRESHOLDS) -> dict[str, Any]:
    """Every per-push metric (docs/results-and-metrics.md) for one push."""
    t = trace.t
    k = push.index
    q = trace.stack(_joint_names(trace, "q"))
    qd = trace.stack(_joint_names(trace, "qd"))
    force = trace.stack([f"f{k}x", f"f{k}y", f"f{k}z"])
    point = trace.stack([f"p{k}x", f"p{k}y", f"p{k}z"])
    tau_push = trace.stack(_joint_names(trace, "tau", f"_true_push{k}"))
    force_mag = np.linalg.norm(force, axis=1)
    window = push_window(t, push.start, push.duration)

    out: dict[str, Any] = {**dict.fromkeys(PUSH_METRIC_KEYS), "responded": False}
    onset = _first(window & (force_mag >= th.onset_force_n))
    if onset is None:
        return out
    out["onset_time_s"] = float(t[onset])
    out["confounded"] = bool(np.rad2deg(np.linalg.norm(qd[onset])) > th.confounded_speed_deg_s)

    moved_deg = np.rad2deg(np.linalg.norm(q - q[onset], axis=1))
    after = (np.arange(len(t)) > onset) & (t < push.end + th.response_grace_s - 1e-9)
    response = _first(after & (moved_deg >= th.response_angle_deg))
    in_push = np.flatnonzero(window)
    last = int(in_push[-1])
    if response is not None:
        out.update(
            response_time_s=float(t[response]),
            delay_s=float(t[response] - t[onset]),
            deadband_force_n=float(force_mag[response]),
            deadband_torque_nm=float(np.linalg.norm(tau_push[response])),
            responded=True,
        )
        displacement = point[last] - point[onset]
        mean_force = force[onset : last + 1].mean(axis=0)
        denom = np.linalg.norm(displacement) * np.linalg.norm(mean_force)
        if denom > 0:
            cosine = float(np.dot(displacement, mean_force) / denom)
            out["direction_cosine"] = cosine
            out["direction_correct"] = bool(cosine >= math.cos(math.radians(th.direction_correct_deg)))

    span = slice(onset, last + 1)
    displacement_m = np.linalg.norm(point[span] - point[onset], axis=1)
    if np.any(np.isfinite(displacement_m)):
        out["peak_displacement_m"] = float(np.nanmax(displacement_m))
    out.update(estimate_metrics(trace, onset, last, th))
    out.update(estimate_quality(trace, k, onset, last, th))
    moving = None if push.move_s is None else in_push[t[in_push] < push.start + push.move_s - 1e-9]
    out["apparent_damping_ns_m"] = apparent_damping_ns_m(trace, k, in_push, th, over=moving)
    out["estimate_plateau_nm"] = estimate_plateau_nm(trace, k, in_push, th)
    return out


def estimate_quality(trace: Trace, k: int, first: int, last: int, th: Thresholds = DEFAULT_THRESHOLDS) -> dict:
    """How far the estimate is from the truth, near-ties included: over samples first..last where push k's own
    |tau_true| >= estimate_min_torque_nm, the median angle between tau_est and tau_true (a zero estimate: 90 deg,
    no information), the median gain |tau_est| / |tau_true| (a zero estimate: 0) and |log2 gain| (both ways bad;
    null when the gain is 0). All null without an estimate or a counted sample."""
    out: dict[str, Any] = {"direction_error_deg": None, "estimate_gain": None, "estimate_gain_error": None}
    tau_est = trace.stack(_joint_names(trace, "tau", "_est"))[first : last + 1]
    if not np.any(np.isfinite(tau_est)):
        return out
    tau_true = trace.stack(_joint_names(trace, "tau", "_true"))[first : last + 1]
    own = trace.stack(_joint_names(trace, "tau", f"_true_push{k}"))[first : last + 1]
    counted = np.linalg.norm(own, axis=1) >= th.estimate_min_torque_nm
    if not np.any(counted):
        return out
    est, true = np.nan_to_num(tau_est[counted]), tau_true[counted]
    est_norm, true_norm = np.linalg.norm(est, axis=1), np.linalg.norm(true, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        cosine = np.sum(est * true, axis=1) / (est_norm * true_norm)
    angle = np.where(est_norm > 0, np.rad2deg(np.arccos(np.clip(cosine, -1.0, 1.0))), 90.0)
    gain = float(np.median(est_norm / true_norm))
    out["direction_error_deg"] = float(np.median(angle))
    out["estimate_gain"] = gain
    out["estimate_gain_error"] = abs(math.log2(gain)) if gain > 0 else None
    return out


def apparent_damping_ns_m(
    trace: Trace,
    k: int,
    in_push: np.ndarray,
    th: Thresholds = DEFAULT_THRESHOLDS,
    *,
    over: np.ndarray | None = None,
) -> float | None:
    """The damping a person feels on push k's plateau (its force within plateau_fraction of its peak), or `over`
    given samples (a hand push's, while its target moves): the mean force along its unit vector over the mean
    contact-point speed along it, N s/m. Null on fewer than plateau_min_samples samples with a force, or a mean
    speed under plateau_min_speed_m_s (the arm holds)."""
    force = trace.stack([f"f{k}x", f"f{k}y", f"f{k}z"])
    point = trace.stack([f"p{k}x", f"p{k}y", f"p{k}z"])
    magnitude = np.linalg.norm(force, axis=1)
    samples = plateau_samples(magnitude, in_push, th) if over is None else over
    plateau = samples[(samples > 0) & (samples < len(trace) - 1)]  # a central difference needs both neighbours
    plateau = plateau[magnitude[plateau] > 0]  # a force's unit vector: a hand that lets go has none
    if plateau.size < th.plateau_min_samples:
        return None
    t = trace.t
    velocity = (point[plateau + 1] - point[plateau - 1]) / (t[plateau + 1] - t[plateau - 1])[:, None]
    unit = force[plateau] / magnitude[plateau][:, None]
    speed = np.sum(velocity * unit, axis=1)
    finite = np.isfinite(speed)  # a neighbour outside the push has no contact point: both means leave it out
    if np.count_nonzero(finite) < th.plateau_min_samples:
        return None
    mean_speed = float(np.mean(speed[finite]))
    if mean_speed < th.plateau_min_speed_m_s:
        return None
    return float(np.mean(magnitude[plateau][finite])) / mean_speed


def plateau_samples(magnitude: np.ndarray, in_push: np.ndarray, th: Thresholds = DEFAULT_THRESHOLDS) -> np.ndarray:
    """The samples of a push's window whose force is within plateau_fraction of its peak."""
    if in_push.size == 0:
        return in_push
    return in_push[magnitude[in_push] >= (1.0 - th.plateau_fraction) * magnitude[in_push].max()]


def estimate_plateau_nm(trace: Trace, k: int, in_push: np.ndarray, th: Thresholds = DEFAULT_THRESHOLDS) -> float | None:
    """The mean |tau_est| over push k's plateau (Pugach et al. Fig. 10: the estimated torque of a held push),
    N m; null without an estimate or a plateau."""
    tau_est = trace.stack(_joint_names(trace, "tau", "_est"))
    magnitude = np.linalg.norm(trace.stack([f"f{k}x", f"f{k}y", f"f{k}z"]), axis=1)
    plateau = plateau_samples(magnitude, in_push, th)
    if plateau.size == 0 or not np.any(np.isfinite(tau_est[plateau])):
        return None
    return float(np.mean(np.linalg.norm(np.nan_to_num(tau_est[plateau]), axis=1)))


def overpowering(
    trace: Trace, k: int, start_s: float, duration_s: float, effort_nm: list[float], th: Thresholds = DEFAULT_THRESHOLDS
) -> tuple[bool | None, float | None]:
    """(overpowered, the first sample of the first stretch): while push k acts, some joint's motor torque stays
    at or above saturation_share of its effort limit for saturated_samples samples in a row while the joint moves
    the way the push drives it. (None, None) for a trace without motor torques."""
    names = _joint_names(trace, "tau", "_motor")
    if len(names) != len(effort_nm):
        return None, None
    motor = np.abs(trace.stack(names))
    qd = trace.stack(_joint_names(trace, "qd"))
    own = trace.stack(_joint_names(trace, "tau", f"_true_push{k}"))
    window = push_window(trace.t, start_s, duration_s)
    stretch_starts = []
    for j, limit in enumerate(effort_nm):
        hit = window & (motor[:, j] >= th.saturation_share * limit) & (qd[:, j] * own[:, j] > 0)
        edges = np.diff(np.concatenate([[0], hit.astype(np.int8), [0]]))
        starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
        long_enough = starts[(ends - starts) >= th.saturated_samples]
        if long_enough.size:
            stretch_starts.append(int(long_enough[0]))
    if not stretch_starts:
        return False, None
    return True, float(trace.t[min(stretch_starts)])


def estimate_metrics(trace: Trace, first: int, last: int, th: Thresholds = DEFAULT_THRESHOLDS) -> dict[str, Any]:
    """The paper's Fig. 9 measures over samples first..last: direction accuracy, confusion, RMS error."""
    tau_true = trace.stack(_joint_names(trace, "tau", "_true"))[first : last + 1]
    tau_est = trace.stack(_joint_names(trace, "tau", "_est"))[first : last + 1]
    result: dict[str, Any] = {
        "estimate_direction_accuracy": None,
        "estimate_confusion": None,
        "torque_error_rms_nm": None,
    }
    if tau_true.shape[1] != 2 or not np.any(np.isfinite(tau_est)):
        return result  # 4-class directions are defined for the 2-joint arms; no estimate, no measure
    mag = np.abs(tau_true)
    strong = np.linalg.norm(tau_true, axis=1) >= th.estimate_min_torque_nm
    tie = np.abs(mag[:, 0] - mag[:, 1]) < th.estimate_tie_fraction * mag.max(axis=1)
    counted = strong & ~tie
    if not np.any(counted):
        return result
    true_cls = dominant_class(tau_true[counted])
    est_cls = dominant_class(tau_est[counted])
    result["estimate_direction_accuracy"] = float(np.mean(true_cls == est_cls))
    n_classes = len(CLASS_NAMES)  # the estimate's "none" (-1) counted in the last column
    pairs = true_cls * (n_classes + 1) + np.where(est_cls >= 0, est_cls, n_classes)
    counts = np.bincount(pairs, minlength=n_classes * (n_classes + 1)).reshape(n_classes, n_classes + 1).tolist()
    result["estimate_confusion"] = {
        name: dict(zip((*CLASS_NAMES, "none"), row, strict=True)) for name, row in zip(CLASS_NAMES, counts, strict=True)
    }
    error = np.linalg.norm(np.nan_to_num(tau_est[counted], nan=0.0) - tau_true[counted], axis=1)
    result["torque_error_rms_nm"] = float(np.sqrt(np.mean(error**2)))
    return result


def false_motion_deg(trace: Trace, first_push_start: float | None) -> float | None:
    """Largest joint movement (Euclidean, deg) from the pose at t = 0, before the first push starts."""
    if len(trace) == 0:
        return None
    q = trace.stack(_joint_names(trace, "q"))
    before = np.ones(len(trace), dtype=bool) if first_push_start is None else trace.t < first_push_start - 1e-9
    if not np.any(before):
        return 0.0
    return float(np.rad2deg(np.max(np.linalg.norm(q[before] - q[0], axis=1))))


def _hand_fields(push) -> dict[str, Any]:
    """A hand push's own fields as it ran (defaults filled in); null for a scripted push."""
    if not push.is_hand:
        return dict.fromkeys(HAND_FIELDS)
    return {
        "target_m": push.target_m,
        "move_s": push.move_duration_s,
        "hand_stiffness_n_m": push.stiffness_n_m,
        "hand_damping_ns_m": push.damping_ns_m,
    }


def push_samples(trace: Trace, start_s: float, until_s: float) -> Trace:
    """The part of a trace a push's metrics read: its window and the response grace after it, with one sample more
    on each side (a central difference's neighbours; a hand's first period may begin before its start). Every
    push metric is the same on it as on the whole trace, and a long scenario's many pushes cost what they span."""
    t = trace.t
    first = max(0, int(np.searchsorted(t, start_s - 1e-9)) - 1)
    stop = min(len(t), int(np.searchsorted(t, until_s + 1e-9)) + 1)
    return trace.samples(first, stop)


def push_record_fields(result, scenario, thresholds: Thresholds = DEFAULT_THRESHOLDS) -> dict[str, Any]:
    """A push run's metric fields of its record: false motion, and per push its fields and every metric (all
    null when the run was skipped or failed before its first sample)."""
    trace, spec = result.trace, scenario.spec
    effort = [lim.effort_nm for lim in scenario.robot.limits]
    pushes = []
    for index, push in enumerate(spec.pushes):
        entry: dict[str, Any] = {
            "index": index,
            "start": push.start,
            "duration": push.duration,
            "peak": push.peak,
            "location": push.location,
            "direction_deg": push.direction_deg,
            "profile": push.profile,
            "contact_radius": push.contact_radius,
            "shear_deg": push.shear_deg,
            "tilt_deg": push.tilt_deg,
            **_hand_fields(push),
        }
        if trace is not None and len(trace) > 0:
            move_s = push.move_duration_s if push.is_hand else None
            near = push_samples(trace, push.start, push.end + thresholds.response_grace_s)
            entry.update(push_metrics(near, PushWindow(index, push.start, push.duration, move_s), thresholds))
            if push.is_hand:
                entry.update(hand_metrics(near, index, push.start, push.target_m))
            entry["overpowered"], entry["overpowered_at_s"] = overpowering(
                near, index, push.start, push.duration, effort, thresholds
            )
        else:
            entry.update(dict.fromkeys(PUSH_METRIC_KEYS))
        pushes.append(entry)
    first_start = min((p.start for p in spec.pushes), default=None)
    return {
        "false_motion_deg": false_motion_deg(trace, first_start) if trace is not None else None,
        "pushes": pushes,
    }
