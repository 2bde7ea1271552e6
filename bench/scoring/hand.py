"""Effort metrics of a hand push: what moving the arm cost the person (definitions: docs/results-and-metrics.md).

Pure functions of the hand's samples (bench.episode.hand): the force along d0, held over each sample's period
(a zero-order hold, as the episode applies it), and the contact point's displacement along d0 from p0. With the
force held over [t_k, t_k+1) the integral of F . v over the period is exactly F_k (x_k+1 - x_k): that is the work.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bench.results.schema import HAND_METRIC_KEYS
from bench.sim.trace import Trace

TARGET_BAND_FRACTION = 0.10  # time_to_target_s: within this share of target_m of the goal


def human_work_j(t: np.ndarray, force_n: np.ndarray, displacement_m: np.ndarray, speed_m_s: np.ndarray) -> float:
    """The work of the hand on the arm, J: sum of F_k (x_k+1 - x_k) over the samples; the last sample's period
    (no next displacement) by its speed, F_N v_N dt."""
    if len(t) == 0:
        return 0.0
    work = float(np.sum(force_n[:-1] * np.diff(displacement_m)))
    dt_last = float(t[-1] - t[-2]) if len(t) > 1 else 0.0
    return work + float(force_n[-1] * speed_m_s[-1] * dt_last)


def human_impulse_ns(t: np.ndarray, force_n: np.ndarray) -> float:
    """The integral of |F| dt, N s, each sample's force held to the next (the last for one sample spacing)."""
    if len(t) < 2:
        return 0.0
    dt = np.diff(t)
    return float(np.sum(np.abs(force_n[:-1]) * dt) + abs(force_n[-1]) * dt[-1])


def time_to_target_s(t: np.ndarray, displacement_m: np.ndarray, target_m: float, start_s: float) -> float | None:
    """From the push's start to the first sample after which the contact point stays within TARGET_BAND_FRACTION of
    target_m of the goal until the push ends; None if it never does (or is outside at the push's last sample)."""
    inside = np.abs(displacement_m - target_m) <= TARGET_BAND_FRACTION * target_m
    if len(inside) == 0 or not inside[-1]:
        return None
    outside = np.flatnonzero(~inside)
    first = 0 if outside.size == 0 else int(outside[-1]) + 1
    return float(t[first] - start_s)


def hand_metrics(trace: Trace, k: int, start_s: float, target_m: float) -> dict[str, Any]:
    """Every effort metric of hand push k over its samples (where the trace has the hand's columns)."""
    displacement = trace[f"hand{k}_disp_m"]
    samples = np.isfinite(displacement)
    if not np.any(samples):
        return dict.fromkeys(HAND_METRIC_KEYS)
    t = trace.t[samples]
    x = displacement[samples]
    speed = trace[f"hand{k}_speed_m_s"][samples]
    force = np.linalg.norm(trace.stack([f"f{k}x", f"f{k}y", f"f{k}z"])[samples], axis=1)
    return {
        "human_work_j": human_work_j(t, force, x, speed),
        "human_impulse_ns": human_impulse_ns(t, force),
        "hand_peak_force_n": float(np.max(force)),
        "time_to_target_s": time_to_target_s(t, x, target_m, start_s),
        "final_error_m": float(abs(target_m - x[-1])),
    }
