"""The speed report (`python -m bench.benchmarking`) and the engine floor it measures overhead against."""

from __future__ import annotations

import numpy as np

from bench.testing.benchmarking import PERIODS_PER_ROUND, EngineFloorBench, ratio_report


def bench_json(medians_us: dict[str, float]) -> dict:
    return {"benchmarks": [{"name": n, "stats": {"median": m * 1e-6}, "extra_info": {}} for n, m in medians_us.items()]}


def test_the_report_gives_ratios_per_period_and_the_overhead_above_each_mode_s_floor():
    per = PERIODS_PER_ROUND
    text, ok = ratio_report(
        bench_json(
            {
                "test_plain_step_baseline": 30.0 * per,
                "test_engine_floor[push]": 39.0 * per,
                "test_engine_floor[torque]": 45.0 * per,
                "test_control_period[position]": 57.0 * per,
                "test_control_period[hybrid]": 150.0 * per,
            }
        )
    )
    lines = dict(line.split(": ", 1) for line in text.splitlines())
    assert lines["test_engine_floor[push]"] == "39.0 us a period, ratio 1.30x (the floor)"
    assert lines["test_control_period[position]"] == (
        "57.0 us a period, ratio 1.90x (bound 2) PASS; 18.0 us above the floor (0.60 baselines)"
    )
    assert lines["test_control_period[hybrid]"].startswith("150.0 us a period, ratio 5.00x (bound 4.5) FAIL")
    assert lines["test_control_period[hybrid]"].endswith("105.0 us above the floor (3.50 baselines)")  # torque's floor
    assert ok is False


def test_the_floor_pushes_and_steps_the_same_world():
    for mode in ("push", "torque"):
        with EngineFloorBench(mode) as bench:
            before = bench.world.joint_states().q_rad.copy()
            for _ in range(20):
                bench.period()
            moved = np.abs(bench.world.joint_states().q_rad - before).max()
        # the floor's 30 N push moves the free (torque-mode) arm; the held arm's velocity motors hold it
        assert (moved > 0.05) if mode == "torque" else (moved < 0.05), (mode, moved)


def test_an_absolute_bound_is_judged_in_seconds():
    per = PERIODS_PER_ROUND
    times = {"test_plain_step_baseline": 30.0 * per, "test_render_fig5": 12.5e6}
    text, ok = ratio_report(bench_json(times))
    assert "test_render_fig5: 12.50 s (absolute bound 20.00 s) PASS" in text.splitlines() and ok
    text, ok = ratio_report(bench_json({**times, "test_render_fig5": 21.0e6}))
    assert "test_render_fig5: 21.00 s (absolute bound 20.00 s) FAIL" in text.splitlines() and not ok
    worst = "test_forward_frame_saturated[fast-warm]"  # the skin frame's 0.2 ms budget, in microseconds
    text, ok = ratio_report(bench_json({**times, worst: 190.0}))
    assert f"{worst}: 190.0 us (absolute bound 200.0 us) PASS" in text.splitlines() and ok
    text, ok = ratio_report(bench_json({**times, worst: 210.0}))
    assert f"{worst}: 210.0 us (absolute bound 200.0 us) FAIL" in text.splitlines() and not ok


def test_the_whole_run_and_the_writer_are_judged_at_most_their_bounds():
    results = bench_json({"test_plain_step_baseline": 30.0 * PERIODS_PER_ROUND, "test_whole_run": 1e6})
    results["benchmarks"][1]["extra_info"] = {"ratio": 1.12}
    results["benchmarks"].append(
        {"name": "test_writer_bookkeeping", "stats": {"median": 30.0}, "extra_info": {"worst_ms_per_run": 1.3}}
    )
    text, ok = ratio_report(results)
    lines = dict(line.split(": ", 1) for line in text.splitlines())
    assert lines["test_whole_run"] == "ratio 1.12x (bound <= 1.15x) PASS"
    assert lines["test_writer_bookkeeping"] == "worst_ms_per_run 1.3 ms (bound <= 1 ms) FAIL"
    assert ok is False
    results["benchmarks"][2]["extra_info"]["worst_ms_per_run"] = 0.4
    assert ratio_report(results)[1] is True


def test_a_hand_period_is_judged_against_its_replay_and_shown_against_the_scripted_period():
    per = PERIODS_PER_ROUND
    times = {
        "test_plain_step_baseline": 30.0 * per,
        "test_control_period[admittance]": 80.0 * per,
        "test_hand_replay_period[admittance]": 84.0 * per,
        "test_hand_period[admittance]": 90.0 * per,
    }
    text, ok = ratio_report(bench_json(times))
    lines = dict(line.split(": ", 1) for line in text.splitlines())
    assert lines["test_hand_period[admittance]"] == (
        "90.0 us a period, 1.07x its replay (bound 1.1) PASS; 1.12x the scripted push's period"
    )
    assert lines["test_hand_replay_period[admittance]"].startswith("84.0 us a period (the hand episode replayed")
    assert ok is False  # the control period's own bound (2.67x) fails
    text, _ = ratio_report(bench_json({**times, "test_hand_period[admittance]": 93.0 * per}))
    assert "1.11x its replay (bound 1.1) FAIL" in text
    times.pop("test_control_period[admittance]")
    assert ratio_report(bench_json(times))[1] is True


def test_results_without_a_baseline_still_judge_what_needs_none():
    """One benchmark file run alone (e.g. the writer's at 100,000 runs): no ratios, the rest judged as usual."""
    results = bench_json({"test_control_period[position]": 57.0 * PERIODS_PER_ROUND, "test_render_fig5": 12.5e6})
    results["benchmarks"].append(
        {"name": "test_writer_bookkeeping", "stats": {"median": 9.0}, "extra_info": {"worst_ms_per_run": 0.46}}
    )
    text, ok = ratio_report(results)
    lines = text.splitlines()
    assert lines[0].startswith("no baseline (test_plain_step_baseline)")
    assert "test_control_period[position]: 57.0 us a period (no baseline in these results: no ratio)" in lines
    assert "test_writer_bookkeeping: worst_ms_per_run 0.46 ms (bound <= 1 ms) PASS" in lines
    assert ok is True
    results["benchmarks"][-1]["extra_info"]["worst_ms_per_run"] = 1.2
    assert ratio_report(results)[1] is False
