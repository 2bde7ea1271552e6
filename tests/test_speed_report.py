"""The speed report (`python -m bench.benchmarking`) and the engine floor it measures overhead against."""

from __future__ import annotations

import numpy as np

from bench.testing.benchmarking import PERIODS_PER_ROUND, EngineFloorBench, PairedRounds, ratio_report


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
    assert lines["test_engine_floor[push]"] == "39.0 us a period, ratio 1.30x of medians (the floor)"
    assert lines["test_control_period[position]"] == (
        "57.0 us a period, ratio 1.90x of medians (bound 2) PASS; 18.0 us above the floor (0.60 baselines)"
    )
    assert lines["test_control_period[hybrid]"].startswith("150.0 us a period, ratio 5.00x of medians (bound 4.5) FAIL")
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


def test_the_loops_first_skin_frame_is_bounded_and_a_set_no_setup_built_is_only_reported():
    """The skin frame's bound holds the loop's worst frame (its first after setup, `fast-prepared`); a set no setup
    built (`fast-cold`) is reported with what it is, and never fails the report."""
    prepared, cold = "test_forward_frame_saturated[fast-prepared]", "test_forward_frame_saturated[fast-cold]"
    text, ok = ratio_report(bench_json({prepared: 210.0, cold: 830.0}))
    lines = dict(line.split(": ", 1) for line in text.splitlines() if ": " in line)
    assert lines[prepared] == "210.0 us (absolute bound 200.0 us) FAIL" and not ok
    assert lines[cold] == "830.0 us (a set no setup built: the build EITSkin.prepare moves into setup; no bound)"
    assert ratio_report(bench_json({prepared: 115.0, cold: 830.0}))[1] is True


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
        "90.0 us a period, 1.07x its replay, of medians (bound 1.1) PASS; 1.12x the scripted push's period, of medians"
    )
    assert lines["test_hand_replay_period[admittance]"].startswith("84.0 us a period (the hand episode replayed")
    assert ok is False  # the control period's own bound (2.67x) fails
    text, _ = ratio_report(bench_json({**times, "test_hand_period[admittance]": 93.0 * per}))
    assert "1.11x its replay, of medians (bound 1.1) FAIL" in text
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


def _paired(name: str, median_us: float, ratio: float, reference_us: float) -> dict:
    per = PERIODS_PER_ROUND
    info = {"paired_ratio": ratio, "paired_reference_median_s": reference_us * per * 1e-6, "paired_rounds": 1000}
    return {"name": name, "stats": {"median": median_us * per * 1e-6}, "extra_info": info}


def test_paired_ratios_are_judged_in_place_of_the_medians_ratio():
    """A period timed in pairs with baseline rounds is judged by its pairs' ratio (here the machine ran at half
    speed during the period's benchmark: its median alone says 3.8x), and its overhead above the floor is the
    difference of the two paired ratios, in its own pairs' baseline."""
    results = bench_json({"test_plain_step_baseline": 30.0 * PERIODS_PER_ROUND})
    results["benchmarks"] += [
        _paired("test_engine_floor[push]", 72.0, 1.2, 60.0),
        _paired("test_control_period[position]", 114.0, 1.9, 60.0),
        _paired("test_hand_period[admittance]", 90.0, 1.12, 80.4),
    ]
    results["benchmarks"] += bench_json({"test_hand_replay_period[admittance]": 84.0 * PERIODS_PER_ROUND})["benchmarks"]
    text, ok = ratio_report(results)
    lines = dict(line.split(": ", 1) for line in text.splitlines())
    assert lines["test_engine_floor[push]"] == "72.0 us a period, ratio 1.20x paired (the floor)"
    assert lines["test_control_period[position]"] == (
        "114.0 us a period against 60.0 us of baseline, ratio 1.90x paired (bound 2) PASS; 42.0 us above the floor"
        " (0.70 baselines)"
    )
    assert lines["test_hand_period[admittance]"].startswith(
        "90.0 us a period, 1.12x its replay, paired (bound 1.1) FAIL"
    )
    assert ok is False
    results["benchmarks"][3]["extra_info"]["paired_ratio"] = 1.08
    assert ratio_report(results)[1] is True
    alone = {"benchmarks": results["benchmarks"][1:3]}  # no baseline benchmark: the pairs still give ratios
    assert "ratio 1.90x paired (bound 2) PASS; 42.0 us above the floor" in ratio_report(alone)[0]
    floor = bench_json({"test_engine_floor[push]": 72.0 * PERIODS_PER_ROUND})["benchmarks"][0]  # without pairs
    alone["benchmarks"][0] = floor
    lines = dict(line.split(": ", 1) for line in ratio_report(alone)[0].splitlines())
    assert lines["test_control_period[position]"] == (  # no overhead from two ratios taken otherwise
        "114.0 us a period against 60.0 us of baseline, ratio 1.90x paired (bound 2) PASS"
    )


def test_the_hand_period_is_judged_over_its_replay():
    """A hand period's line is its ratio over the same episode replayed (paired, else of the two medians), judged
    against the hand's bound, with its ratio over the scripted period beside it when that was measured."""
    results = {"benchmarks": [_paired("test_hand_period[admittance]", 63.4, 1.12, 56.6)]}
    text, ok = ratio_report(results)
    lines = dict(line.split(": ", 1) for line in text.splitlines())
    assert lines["test_hand_period[admittance]"] == "63.4 us a period, 1.12x its replay, paired (bound 1.1) FAIL"
    assert ok is False
    results["benchmarks"][0]["extra_info"]["paired_ratio"] = 1.06
    assert ratio_report(results)[1] is True
    unpaired = bench_json(
        {
            "test_hand_period[admittance]": 63.4 * PERIODS_PER_ROUND,
            "test_hand_replay_period[admittance]": 54.0 * PERIODS_PER_ROUND,
            "test_control_period[admittance]": 50.0 * PERIODS_PER_ROUND,
        }
    )
    lines = dict(line.split(": ", 1) for line in ratio_report(unpaired)[0].splitlines())
    assert lines["test_hand_period[admittance]"] == (
        "63.4 us a period, 1.17x its replay, of medians (bound 1.1) FAIL; 1.27x the scripted push's period, of medians"
    )


class _Benchmark:
    """pytest-benchmark's pedantic as it calls: setup, then the timed target, each round."""

    def __init__(self):
        self.extra_info: dict = {}

    def pedantic(self, target, setup, rounds, iterations):
        assert iterations == 1
        for _ in range(rounds):
            setup()
            target()


def test_paired_rounds_time_each_round_right_after_a_reference_round(monkeypatch):
    """Each own round follows a reference round, and the ratio is the median over pairs. The machine here runs
    pairs at 3x and 1x the time in turn, and one own round in four does 9 units of work instead of 2 (against the
    reference's 1): the pairs say 2x, as the work does; the two sides' medians would say 3x (6 against 2)."""
    import bench.testing.benchmarking as benchmarking

    clock, calls, pair = [0.0], [], [0]
    speeds = (1.0, 3.0)
    own_units = (9.0, 2.0, 2.0, 2.0)  # by pair number mod 4: a slow own round in every fourth (fast) pair

    def reference() -> None:
        calls.append("reference")
        pair[0] += 1
        clock[0] += 1.0 * speeds[pair[0] % 2]

    def own() -> None:
        calls.append("own")
        clock[0] += own_units[pair[0] % 4] * speeds[pair[0] % 2]

    monkeypatch.setattr(benchmarking.time, "perf_counter", lambda: clock[0])
    paired = PairedRounds(own, reference, rounds=8)
    benchmark = _Benchmark()
    paired.run(benchmark)
    assert calls[2 * benchmarking.PAIRED_WARMUP_ROUNDS :] == ["reference", "own"] * 8
    ratios = [o / r for o, r in zip(paired.own_s, paired.reference_s, strict=True)]
    assert sorted(ratios) == [2.0] * 6 + [9.0] * 2
    assert benchmark.extra_info["paired_ratio"] == 2.0 and benchmark.extra_info["paired_rounds"] == 8
    assert np.median(paired.own_s) / np.median(paired.reference_s) == 3.0  # what two benchmarks' medians say
