"""The claim kinds: pure predicates over one seed's run records (and, for `correlates_with`, their traces).

Each returns an Outcome: the value it measured, whether the claim holds, and its margin (how far the value is
on the right side of the claim's number; negative when it fails). A claim that cannot be judged (a run skipped
or not ok, a metric null) is undetermined, never held (docs/claims.md).
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import stats

from bench.claims import spec as S
from bench.claims.spec import METRICS
from bench.results.schema import CONTACT_METRIC_KEYS, PUSH_METRIC_KEYS, RUN_NUMBER_METRICS
from bench.sim.trace import Trace

AGGREGATES: dict[str, Callable[[list[float]], float]] = {
    "median": statistics.median,
    "mean": statistics.fmean,
    "min": min,
    "max": max,
}


@dataclass(frozen=True)
class Outcome:
    value: float | None  # what was measured (None: undetermined)
    holds: bool | None  # None: undetermined
    margin: float | None
    why: str = ""  # what made it undetermined

    @classmethod
    def undetermined(cls, why: str) -> Outcome:
        return cls(None, None, None, why)


@dataclass(frozen=True)
class SeedRuns:
    """One seed's records of one claim under one variant: by (scenario name, controller label)."""

    records: Mapping[tuple[str, str], dict[str, Any]]
    trace_of: Callable[[dict[str, Any]], Trace]  # the trace of a record (read from the results directory)

    def runs(self, controller: str) -> list[dict[str, Any]]:
        return [r for (_, label), r in self.records.items() if label == controller]


def _not_ok(runs: list[dict[str, Any]], controller: str) -> Outcome | None:
    if not runs:
        return Outcome.undetermined(f"{controller}: no runs")
    bad = [r for r in runs if r["status"] != "ok"]
    if bad:
        return Outcome.undetermined(f"{controller}: {bad[0]['scenario']} {bad[0]['status']}")
    return None


def _pushes(runs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [p for r in runs for p in r["pushes"]]


def metric_values(runs: list[dict[str, Any]], metric: str) -> list[float | None]:
    """A metric's values over the runs: per push for a push metric, per run for a run or contact metric."""
    if metric in PUSH_METRIC_KEYS:
        return [p.get(metric) for p in _pushes(runs)]
    if metric in RUN_NUMBER_METRICS:
        return [r.get(metric) for r in runs]
    if metric in CONTACT_METRIC_KEYS:
        return [(r.get("contact") or {}).get(metric) for r in runs]
    raise KeyError(f"{metric} is none of {', '.join(METRICS)}")


def _aggregate(values: list[float | None], how: str, what: str) -> tuple[float | None, str]:
    if not values:
        return None, f"{what}: no values"
    if any(v is None for v in values):
        return None, f"{what}: {sum(v is None for v in values)} of {len(values)} null"
    numbers = [float(v) for v in values]
    return AGGREGATES[how](numbers), ""


def _worst_over(controllers: list[str], seed: SeedRuns, judge: Callable[[str, list[dict]], Outcome]) -> Outcome:
    """Judge each controller on its runs (all must be ok): the worst outcome, or the first undetermined one."""
    worst: Outcome | None = None
    for controller in controllers:
        runs = seed.runs(controller)
        if (bad := _not_ok(runs, controller)) is not None:
            return bad
        outcome = judge(controller, runs)
        if outcome.holds is None:
            return outcome
        if worst is None or outcome.margin < worst.margin:
            worst = outcome
    return worst


def responds(claim: S.Responds | S.DoesNotRespond, seed: SeedRuns) -> Outcome:
    def judge(controller: str, runs: list[dict]) -> Outcome:
        pushes = _pushes(runs)
        if not pushes:
            return Outcome.undetermined(f"{controller}: no pushes")
        share = sum(bool(p["responded"]) for p in pushes) / len(pushes)
        margin = share - claim.share_at_least if isinstance(claim, S.Responds) else claim.share_at_most - share
        return Outcome(share, margin >= 0, margin)

    return _worst_over(claim.controllers, seed, judge)


def faster_than(claim: S.FasterThan, seed: SeedRuns) -> Outcome:
    """The first controller's median delay against the second's; a push without response counts as slower than
    any answer (an infinite delay), so neither answering most pushes is a tie, which fails."""
    medians: dict[str, float] = {}

    def judge(controller: str, runs: list[dict]) -> Outcome:
        pushes = _pushes(runs)
        if not pushes:
            return Outcome.undetermined(f"{controller}: no pushes")
        medians[controller] = statistics.median([p["delay_s"] if p["responded"] else math.inf for p in pushes])
        return Outcome(medians[controller], True, 0.0)

    first = _worst_over(claim.controllers, seed, judge)
    if first.holds is None:
        return first
    mine, theirs = (medians[c] for c in claim.controllers)
    margin = 0.0 if math.isinf(mine) and math.isinf(theirs) else theirs - mine
    return Outcome(mine, margin > 0, margin)


def threshold(claim: S.Threshold | S.Between, seed: SeedRuns) -> Outcome:
    def judge(controller: str, runs: list[dict]) -> Outcome:
        value, why = _aggregate(metric_values(runs, claim.metric), claim.aggregate, f"{controller} {claim.metric}")
        if value is None:
            return Outcome.undetermined(why)
        if claim.kind == "between":
            margin = min(value - claim.low, claim.high - value)
        else:
            margin = value - claim.value if claim.kind == "at_least" else claim.value - value
        return Outcome(value, margin >= 0, margin)

    return _worst_over(claim.controllers, seed, judge)


def spearman(x: list[float], y: list[float]) -> float | None:
    """Spearman's rho over the pairs where both are finite; None when either side is then constant or there are
    fewer than three pairs."""
    pairs = [(a, b) for a, b in zip(x, y, strict=True) if math.isfinite(a) and math.isfinite(b)]
    if len(pairs) < 3 or len({a for a, _ in pairs}) < 2 or len({b for _, b in pairs}) < 2:
        return None
    return float(stats.spearmanr([a for a, _ in pairs], [b for _, b in pairs]).statistic)


def monotone(claim: S.Monotone, seed: SeedRuns) -> Outcome:
    def judge(controller: str, runs: list[dict]) -> Outcome:
        pairs = [(p.get(claim.field), p.get(claim.metric)) for p in _pushes(runs)]
        if any(x is None or y is None for x, y in pairs):
            return Outcome.undetermined(f"{controller}: {claim.metric} or {claim.field} null")
        rho = spearman([float(x) for x, _ in pairs], [float(y) for _, y in pairs])
        if rho is None:
            return Outcome.undetermined(f"{controller}: too few distinct {claim.field} values")
        margin = (rho if claim.kind == "increasing_with" else -rho) - claim.rho_at_least
        return Outcome(rho, margin >= 0, margin)

    return _worst_over(claim.controllers, seed, judge)


def ordering(claim: S.Ordering, seed: SeedRuns) -> Outcome:
    def judge(controller: str, runs: list[dict]) -> Outcome:
        by_name = {run["scenario"]: run for run in runs}
        values = []
        for name in claim.order:
            if name not in by_name:
                return Outcome.undetermined(f"{controller}: no run of {name}")
            value, why = _aggregate(
                metric_values([by_name[name]], claim.metric), claim.aggregate, f"{name} {claim.metric}"
            )
            if value is None:
                return Outcome.undetermined(why)
            values.append(value)
        steps = np.diff(values)
        margin = float(np.min(-steps if claim.direction == "decreasing" else steps))
        return Outcome(values[0], margin > 0, margin)

    return _worst_over(claim.controllers, seed, judge)


def correlates_with(claim: S.CorrelatesWith, seed: SeedRuns) -> Outcome:
    def judge(controller: str, runs: list[dict]) -> Outcome:
        rhos = []
        for run in runs:
            if run.get("trace") is None:
                return Outcome.undetermined(f"{controller}: {run['scenario']} has no trace")
            trace = seed.trace_of(run)
            if claim.x not in trace or claim.y not in trace:
                return Outcome.undetermined(f"{controller}: no channel {claim.x} or {claim.y}")
            window = np.ones(len(trace), dtype=bool)
            if claim.window_s is not None:
                window = (trace.t >= claim.window_s[0] - 1e-9) & (trace.t < claim.window_s[1] - 1e-9)
            rho = spearman(trace[claim.x][window].tolist(), trace[claim.y][window].tolist())
            if rho is None:
                return Outcome.undetermined(f"{controller}: {run['scenario']}: a constant or empty channel")
            rhos.append(rho)
        rho = statistics.median(rhos)
        return Outcome(rho, rho - claim.rho_at_least >= 0, rho - claim.rho_at_least)

    return _worst_over(claim.controllers, seed, judge)


KINDS: dict[str, Callable[[Any, SeedRuns], Outcome]] = {
    "responds": responds,
    "does_not_respond": responds,
    "faster_than": faster_than,
    "at_least": threshold,
    "at_most": threshold,
    "between": threshold,
    "increasing_with": monotone,
    "decreasing_with": monotone,
    "ordering": ordering,
    "correlates_with": correlates_with,
}


def evaluate(claim: Any, seed: SeedRuns) -> Outcome:
    return KINDS[claim.kind](claim, seed)
