"""Execution at scale: a sweep of 48 runs on a local pool of 2 worker processes against 1 (README, "Sweeps").

Reported as a ratio in the benchmark JSON's extra_info (`ratio`: the median over rounds of one worker's time over
two workers', `bound` 1.7 on a 2-core machine), judged PASS or FAIL by the ratio report; never asserted here:
shared machines are noisy.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

import pytest

from bench.execution.jobs import make_jobs
from bench.execution.local import LocalPool
from bench.execution.suite import load_sweep, run_suite
from bench.results.writer import ResultsWriter

SPEEDUP_BOUND = 1.7
RUNS = 48
# Three until 2026-12-24; with the install's bytecode all six rounds of two CIs read 1.75-1.82x (docs/speed.md).
ROUNDS = 2
SWEEP = """\
name: speed
controllers: [admittance]
scenario:
  duration: 30.0
  pushes:
    - {start: 1.0, duration: 20.0, peak: 12, location: 0.41, direction: left}
grid:
  pushes[0].peak: [6, 12, 18, 24]
  seed: {start: 0, stop: 11, step: 1}
"""


def _sweep_seconds(tmp: Path, workers: int, label: str) -> float:
    """Wall time of the whole sweep (worker start included) into a fresh results directory."""
    sweep = load_sweep(tmp / "speed.sweep.yaml")
    out = tmp / f"workers{workers}-{label}"
    scenarios = sweep.write_scenarios(out)
    jobs = make_jobs(scenarios, list(sweep.controllers), texts=sweep.texts())
    assert len(jobs) == RUNS
    writer = ResultsWriter(out)
    start = time.perf_counter()
    with LocalPool(workers) as pool:
        counts = run_suite(jobs, pool, writer)
    seconds = time.perf_counter() - start
    assert counts.done == len(jobs) and counts.failed == 0
    return seconds


@pytest.mark.benchmark(group="parallel-sweep")
def test_parallel_sweep_speedup(benchmark, tmp_path):
    """One worker, then two, in each of ROUNDS rounds (interleaved, so a passing load spike hurts one round, not a
    side); the speed-up is the median of the rounds' ratios: with two rounds their mean, which a spike on one
    round moves half as far. The benchmarked call is the whole comparison."""
    (tmp_path / "speed.sweep.yaml").write_text(SWEEP, encoding="utf-8")
    seconds: dict[int, list[float]] = {1: [], 2: []}

    def compare() -> None:
        for round_ in range(ROUNDS):
            for workers in (1, 2):
                seconds[workers].append(_sweep_seconds(tmp_path, workers, str(round_)))

    benchmark.pedantic(compare, rounds=1, iterations=1)
    ratios = [one / two for one, two in zip(seconds[1], seconds[2], strict=True)]
    benchmark.extra_info.update(
        {
            "one_worker_s": statistics.median(seconds[1]),
            "two_workers_s": statistics.median(seconds[2]),
            "ratio": statistics.median(ratios),
            "round_ratios": ratios,
            "bound": SPEEDUP_BOUND,
            "runs": RUNS,
            "rounds_s": {str(k): v for k, v in seconds.items()},
        }
    )
