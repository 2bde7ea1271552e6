"""A whole run against its episode alone (issue 13, part 5; docs/speed.md, "The whole run").

The run is the benchmark scenario (bench_scenario(): 60 s simulated, a push in every period) with `admittance`
through the serial executor into a results directory: the job made, the controller built, the episode, its
scoring, the trace's CSV, the trace and record written and the summary built from the index. The episode alone
is the same episode with its controller built beforehand (world setup counted in the episode). Reported as the
median over rounds of run / episode in the benchmark JSON's extra_info (`ratio`, bound 1.15, judged by the
ratio report, bench.testing.benchmarking.MEASURED_BOUNDS); never asserted here: shared machines are noisy.
"""

from __future__ import annotations

import statistics
import time

import pytest

from bench.execution.jobs import make_jobs
from bench.execution.local import SerialExecutor
from bench.execution.suite import prepare_episode, run_suite
from bench.results.writer import ResultsWriter
from bench.testing.benchmarking import bench_scenario

CONTROLLER = "admittance"
ROUNDS = 5


@pytest.mark.benchmark(group="whole-run")
def test_whole_run(benchmark, tmp_path):
    """Each round: the episode alone, then the whole run (interleaved, so a load spike hurts one round, not one
    side); the ratio is the median of the rounds' ratios. The benchmarked call is the whole comparison."""
    scenario = bench_scenario()
    episode_s: list[float] = []
    run_s: list[float] = []

    def compare() -> None:
        for round_ in range(ROUNDS):
            episode = prepare_episode(scenario, CONTROLLER)
            start = time.perf_counter()
            result = episode()
            episode_s.append(time.perf_counter() - start)
            assert result.status == "ok", result.error

            start = time.perf_counter()
            (job,) = make_jobs([scenario], [CONTROLLER])
            with SerialExecutor() as serial:
                counts = run_suite([job], serial, ResultsWriter(tmp_path / f"round{round_}"))
            run_s.append(time.perf_counter() - start)
            assert counts.done == 1 and counts.failed == 0

    benchmark.pedantic(compare, rounds=1, iterations=1)
    ratios = [run / episode for run, episode in zip(run_s, episode_s, strict=True)]
    benchmark.extra_info.update(
        {
            "ratio": statistics.median(ratios),
            "round_ratios": ratios,
            "episode_s": statistics.median(episode_s),
            "run_s": statistics.median(run_s),
            "rounds_s": {"episode": episode_s, "run": run_s},
        }
    )
