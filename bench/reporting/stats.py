"""Statistics over seeds: a value per seed, summarised as the median with its spread (min..max)."""

from __future__ import annotations

import statistics
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

from bench.reporting.load import Run, finite
from bench.spec.pushes import HAND_PROFILE


@dataclass(frozen=True)
class Spread:
    """Median and range of one value over n seeds."""

    median: float
    low: float
    high: float
    n: int

    @classmethod
    def of(cls, values: Iterable[float | None]) -> Spread | None:
        kept = [v for v in values if v is not None]
        if not kept:
            return None
        return cls(float(statistics.median(kept)), min(kept), max(kept), len(kept))

    def format(self, spec: str, unit: str = "") -> str:
        text = format(self.median, spec) + unit
        if self.n > 1 and format(self.low, spec) != format(self.high, spec):
            text += f" [{format(self.low, spec)}–{format(self.high, spec)}]"
        return text


def median_or_none(values: Iterable[float | None]) -> float | None:
    kept = [v for v in values if v is not None]
    return float(statistics.median(kept)) if kept else None


def status_note(runs: Iterable[Run]) -> str:
    """'1 crashed, 2 skipped' for the runs that are not ok; '' when all are ok."""
    counts = Counter(run.status for run in runs if not run.ok)
    return ", ".join(f"{n} {status}" for status, n in sorted(counts.items()))


def by_seed(runs: Iterable[Run]) -> dict[int, list[Run]]:
    """Ok runs by seed, seeds ascending."""
    out: dict[int, list[Run]] = {}
    for run in sorted(runs, key=lambda r: r.seed):
        if run.ok:
            out.setdefault(run.seed, []).append(run)
    return out


def onset_pushes(runs: Iterable[Run]) -> list[dict[str, Any]]:
    """The pushes of these runs that began (their force reached the onset threshold)."""
    return [push for run in runs for push in run.pushes if push.get("onset_time_s") is not None]


def push_values(pushes: list[dict[str, Any]], key: str, responded_only: bool = True) -> list[float]:
    return [v for p in pushes if (p.get("responded") or not responded_only) and (v := finite(p.get(key))) is not None]


def group_seed_stats(runs: list[Run]) -> dict[str, float | None]:
    """One seed's figures for a scenario group and controller (runs: that seed's ok runs)."""
    pushes = onset_pushes(runs)
    responded = [p for p in pushes if p.get("responded")]
    fm = [v for run in runs if (v := run.false_motion_deg) is not None]
    return {
        "pushes": float(len(pushes)),
        "responded": float(len(responded)),
        "delay_s": median_or_none(push_values(pushes, "delay_s")),
        "deadband_force_n": median_or_none(push_values(pushes, "deadband_force_n")),
        "direction_cosine": median_or_none(push_values(pushes, "direction_cosine")),
        "estimate_direction_accuracy": estimate_accuracy(runs),
        "direction_error_deg": median_or_none(push_values(pushes, "direction_error_deg", responded_only=False)),
        "estimate_gain": median_or_none(push_values(pushes, "estimate_gain", responded_only=False)),
        "apparent_damping_ns_m": median_or_none(push_values(pushes, "apparent_damping_ns_m", responded_only=False)),
        "overpowered": float(sum(1 for p in pushes if p.get("overpowered"))),
        "false_motion_deg": max(fm) if fm else None,
        **hand_seed_stats(runs),
    }


def hand_seed_stats(runs: list[Run]) -> dict[str, float | None]:
    """One seed's effort figures over the hand pushes of these runs: how many reached their goal, and the medians
    of the time it took (over those that did), the final error, the work, the impulse and the peak force."""
    hands = [p for run in runs for p in run.pushes if p.get("profile") == HAND_PROFILE]
    reached = [p for p in hands if p.get("time_to_target_s") is not None]
    stats: dict[str, float | None] = {"hand_pushes": float(len(hands)), "hand_reached": float(len(reached))}
    stats["time_to_target_s"] = median_or_none(push_values(reached, "time_to_target_s", responded_only=False))
    for key in ("final_error_m", "human_work_j", "human_impulse_ns", "hand_peak_force_n"):
        stats[key] = median_or_none(push_values(hands, key, responded_only=False))
    return stats


def responded_text(per_seed: list[dict[str, float | None]], count: str = "responded", of: str = "pushes") -> str:
    """'5/6' when every seed agrees, else the median share with its spread (default: pushes that responded)."""
    counts = {(s[count], s[of]) for s in per_seed if s[of]}
    if not counts:
        return "-"
    if len(counts) == 1:
        k, n = counts.pop()
        return f"{k:.0f}/{n:.0f}"
    spread = Spread.of([s[count] / s[of] for s in per_seed if s[of]])
    return spread.format(".0%") if spread else "-"


def confusion_sum(runs: Iterable[Run]) -> dict[str, dict[str, int]] | None:
    """estimate_confusion summed over the pushes of these runs (true class -> estimated class -> count)."""
    total: dict[str, dict[str, int]] = {}
    for push in onset_pushes(runs):
        confusion = push.get("estimate_confusion")
        if not isinstance(confusion, dict):
            continue
        for true_class, row in confusion.items():
            if not isinstance(row, dict):
                continue
            out = total.setdefault(true_class, {})
            for est_class, count in row.items():
                if isinstance(count, int | float) and not isinstance(count, bool):
                    out[est_class] = out.get(est_class, 0) + int(count)
    return total or None


def confusion_accuracy(confusion: dict[str, dict[str, int]]) -> float | None:
    """Share of the counted samples whose estimated class is the true one ('none' counts as wrong)."""
    total = sum(sum(row.values()) for row in confusion.values())
    right = sum(row.get(true_class, 0) for true_class, row in confusion.items())
    return right / total if total else None


def estimate_accuracy(runs: list[Run]) -> float | None:
    """Estimate direction accuracy pooled over the samples of these runs' pushes (the paper's Fig. 9b
    measure); the median of the per-push accuracies if the records carry no confusion counts."""
    confusion = confusion_sum(runs)
    if confusion is not None:
        return confusion_accuracy(confusion)
    return median_or_none(push_values(onset_pushes(runs), "estimate_direction_accuracy", responded_only=False))
