"""Speed as ratios against a baseline measured in the same run (README, "Speed").

Run with `pytest benchmarks --benchmark-only`; `.ci/run` prints the
ratio and PASS/FAIL against the bound without failing CI on timing noise.
"""

from __future__ import annotations

import pytest

from bench.benchmarking import ControlPeriodBench, PlainStepBench

pytestmark = pytest.mark.benchmark(group="control-period", warmup=True, min_rounds=200)


def test_plain_step_baseline(benchmark):
    """Baseline: 10 plain stepSimulation calls of an identical world (the same robot, nothing else)."""
    with PlainStepBench() as bench:
        benchmark(bench.period)


@pytest.mark.parametrize("controller", ["position", "admittance"])
def test_control_period(benchmark, controller):
    """One control period (10 ms simulated: physics, pushes, sensing, controller, recording)."""
    with ControlPeriodBench(controller) as bench:
        benchmark(bench.period)
