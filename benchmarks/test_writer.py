"""The parent's bookkeeping per finished run, at 1,000 runs and at many (issue 13, part 6; docs/speed.md).

Synthetic records of a real record's shape and size (a fig5 `admittance` record, ~3.6 kB) with a small trace
each go through the results writer as a run's outcome does (`add_record`, job index in a shuffled finishing
order), and the summary is built at the end. No physics. Reported in the benchmark JSON's extra_info: the
bookkeeping per run (everything, the final summary included, over the run count) for a session of 1,000 runs
and one of RUNS, and the cost per run of each session's last 1,000 runs against its first 1,000 (flat: the
cost does not grow with the runs). Bound: 1 ms a run at both sizes (judged by the ratio report,
bench.testing.benchmarking.MEASURED_BOUNDS; never asserted here: shared machines are noisy).

RUNS is 10,000 in CI ($TOUCHBENCH_WRITER_RUNS; 100,000 measured locally for docs/speed.md, ~1.2 GB on disk).
"""

from __future__ import annotations

import os
import random
import statistics
import time
from pathlib import Path

import pytest

from bench.results.writer import ResultsWriter

RUNS = int(os.environ.get("TOUCHBENCH_WRITER_RUNS", "10000"))
WINDOW = 1000
BOUND_MS = 1.0
TRACE = "t,fx,q1\n" + "".join(f"{k / 100:.10g},0,{0.001 * k:.10g}\n" for k in range(20))


def real_shaped_record(i: int) -> dict:
    """A record shaped like a fig5 admittance run's (two pushes, every metric), its numbers varied by i."""
    push = {
        "index": 0, "start": 1.0, "duration": 4.0, "peak": 30.0, "location": 0.41, "direction_deg": 270.0,
        "profile": "trapezoid", "contact_radius": 0.01, "shear_deg": 0.0, "tilt_deg": 0.0,
        "onset_time_s": 1.0, "response_time_s": 1.24 + i * 1e-6, "delay_s": 0.24, "confounded": False,
        "deadband_force_n": 3.8123456789, "deadband_torque_nm": 1.234567891, "responded": True,
        "direction_cosine": 0.9987654321, "direction_correct": True, "estimate_direction_accuracy": 1.0,
        "estimate_confusion": {"labels": ["left", "right", "up", "down"], "counts": [[400, 0, 0, 0]] * 4},
        "torque_error_rms_nm": 0.2212345678, "peak_displacement_m": 0.1234567891, "direction_error_deg": 3.6,
        "estimate_gain": 1.03, "estimate_gain_error": 0.03, "apparent_damping_ns_m": 436.123456,
        "overpowered": False, "overpowered_at_s": None, "estimate_plateau_nm": [1.2345678912, -0.123456789],
    }  # fmt: skip
    return {
        "scenario": f"sweep-{i // 4:06d}",
        "scenario_file": f"results/sweep/scenarios/sweep/sweep-{i // 4:06d}.yaml",
        "kind": "push",
        "controller": "admittance",
        "controller_name": "admittance",
        "overrides": {"deadband_nm": 0.5, "gain": [1.0, 1.0]},
        "variant": None,
        "seed": i,
        "status": "ok",
        "error": None,
        "wall_time_s": 0.7712345 + i * 1e-7,
        "sim_time_s": 10.0,
        "real_time_factor": 12.96,
        "false_motion_deg": 0.0123456789,
        "trace": f"traces/sweep-{i // 4:06d}__admittance__seed{i}.csv",
        "controller_info": {"name": "admittance", "rate_hz": 100.0, "estimator": "kalman", "q": 1e-4, "r": 0.01},
        "pushes": [push, {**push, "index": 1, "start": 6.0, "direction_deg": 90.0}],
        "key": f"{i:020x}",
    }


def bookkeeping(out: Path, runs: int) -> dict:
    """Feed `runs` records through a writer (in a shuffled finishing order) and build the summary; the writer's
    time (its calls only: making the synthetic records is not the parent's bookkeeping)."""
    order = list(range(runs))
    random.Random(0).shuffle(order)
    writer = ResultsWriter(out)
    window_s = [0.0] * (runs // WINDOW)
    for n, i in enumerate(order):
        record = real_shaped_record(i)
        start = time.perf_counter()
        writer.add_record(record, TRACE, index=i)
        window_s[n // WINDOW] += time.perf_counter() - start
    start = time.perf_counter()
    writer.write_summary()
    summary_s = time.perf_counter() - start
    return {"total_s": sum(window_s) + summary_s, "summary_s": summary_s, "window_s": window_s}


@pytest.mark.benchmark(group="writer")
def test_writer_bookkeeping(benchmark, tmp_path):
    """A 1,000-run session, then a RUNS-run one: the parent's time per run in each, and its flatness."""
    results: dict[int, dict] = {}

    def measure() -> None:
        for runs in (WINDOW, RUNS):
            results[runs] = bookkeeping(tmp_path / f"runs{runs}", runs)

    benchmark.pedantic(measure, rounds=1, iterations=1)
    per_run_ms = {runs: 1e3 * r["total_s"] / runs for runs, r in results.items()}
    big = results[RUNS]["window_s"]
    benchmark.extra_info.update(
        {
            "runs": RUNS,
            "ms_per_run_at_1000": per_run_ms[WINDOW],
            f"ms_per_run_at_{RUNS}": per_run_ms[RUNS],
            "worst_ms_per_run": max(per_run_ms.values()),
            "bound_ms": BOUND_MS,
            "first_1000_ms_per_run": 1e3 * big[0] / WINDOW,
            "last_1000_ms_per_run": 1e3 * big[-1] / WINDOW,
            "median_1000_ms_per_run": 1e3 * statistics.median(big) / WINDOW,
            "windows_ms_per_run": [round(1e3 * w / WINDOW, 3) for w in big],
            "summary_s": {str(runs): r["summary_s"] for runs, r in results.items()},
        }
    )
