"""`touchbench compare`: run and push matching, bounds, the Markdown table and the exit codes.

Real regressions come from running a tiny scenario with `admittance` at larger deadbands (a genuinely
slower controller, then one that never responds); the other cases edit copies of summary.json by hand.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import pytest

from bench.analysis import compare as cmp
from bench.cli import main
from bench.results.schema import PUSH_METRIC_KEYS, SCHEMA_VERSION

TINY = """\
name: tiny
duration: 3.0
{controllers}pushes:
  - {{start: 0.5, duration: 2.0, peak: 30.0, location: 0.38, direction: left}}
"""
RESPONSE_BOUNDS = "delay_s:+10%,deadband_force_n:+10%,direction_cosine:-0.05,deadband_torque_nm:+10%"


@pytest.fixture(scope="module")
def results(tmp_path_factory) -> dict[str, Path]:
    """Results directories: `base` twice (two independent runs), `slow` (deadband 6 N m), `deaf` (12 N m:
    above the push's 11.4 N m, so no response); position and admittance each."""
    root = tmp_path_factory.mktemp("compare")
    variants = {"base": "", "again": "", "slow": "6.0", "deaf": "12.0"}
    out = {}
    for label, deadband in variants.items():
        overrides = f"controllers:\n  admittance: {{deadband_nm: {deadband}}}\n" if deadband else ""
        scenario = root / label / "tiny.yaml"
        scenario.parent.mkdir()
        scenario.write_text(TINY.format(controllers=overrides), encoding="utf-8")
        out[label] = root / f"results-{label}"
        assert main(["run", str(scenario), "--controllers", "position,admittance", "--out", str(out[label])]) == 0
    return out


def run_compare(capsys, *args: Any) -> tuple[int, str, str]:
    code = main(["compare", *map(str, args)])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def table_rows(markdown: str) -> list[dict[str, str]]:
    """The change table's rows as dicts (header names as keys)."""
    lines = [line for line in markdown.splitlines() if line.startswith("| ")]
    if not lines:
        return []
    header = [c.strip() for c in lines[0].strip("|").split(" | ")]
    return [dict(zip(header, (c.strip() for c in line.strip("|").split(" | ")), strict=True)) for line in lines[2:]]


def summary_of(path: Path) -> dict[str, Any]:
    return json.loads((path / "summary.json").read_text())


def admittance_push(summary: dict[str, Any]) -> dict[str, Any]:
    return next(r for r in summary["runs"] if r["controller"] == "admittance")["pushes"][0]


def write_summary(path: Path, runs: list[dict[str, Any]]) -> Path:
    path.write_text(json.dumps({"schema": SCHEMA_VERSION, "runs": runs}), encoding="utf-8")
    return path


def make_run(scenario="s", controller="c", seed=0, status="ok", pushes=None, **fields) -> dict[str, Any]:
    """A hand-made run record: every push metric null unless given."""
    records = []
    for index, metrics in enumerate(pushes if pushes is not None else [{}]):
        records.append({"index": index, **dict.fromkeys(PUSH_METRIC_KEYS), "responded": False, **metrics})
    run = {"scenario": scenario, "controller": controller, "seed": seed, "status": status, "error": None}
    return {**run, "false_motion_deg": 0.0, "pushes": records, **fields}


def responding(delay_s=0.5, force_n=20.0, cosine=0.99, accuracy=1.0) -> dict[str, Any]:
    return {
        "responded": True,
        "onset_time_s": 1.0,
        "response_time_s": 1.0 + delay_s,
        "delay_s": delay_s,
        "deadband_force_n": force_n,
        "deadband_torque_nm": force_n * 0.38,
        "direction_cosine": cosine,
        "estimate_direction_accuracy": accuracy,
    }


# Real runs


def test_identical_results_pass(capsys, results):
    base, again = summary_of(results["base"]), summary_of(results["again"])
    assert admittance_push(base)["responded"] and admittance_push(base) == admittance_push(again)
    code, out, _ = run_compare(capsys, results["base"], results["again"])
    assert code == cmp.EXIT_PASS
    assert "**PASS**" in out and "No bounded metric changed." in out and table_rows(out) == []
    assert run_compare(capsys, results["base"] / "summary.json", results["base"])[0] == cmp.EXIT_PASS


def test_a_slower_controller_fails_and_the_table_names_it(capsys, results):
    base, slow = admittance_push(summary_of(results["base"])), admittance_push(summary_of(results["slow"]))
    assert slow["responded"] and slow["delay_s"] > 1.1 * base["delay_s"]  # the premise: a genuine slowdown
    code, out, _ = run_compare(capsys, results["base"], results["slow"])
    assert code == cmp.EXIT_REGRESSION and "**FAIL: regressions**" in out
    rows = {(r["controller"], r["push"], r["metric"]): r for r in table_rows(out)}
    delay = rows["admittance", "0", "delay_s"]
    assert delay["verdict"] == "**REGRESSION**" and delay["scenario"] == "tiny" and delay["seed"] == "0"
    assert float(delay["base"]) == pytest.approx(base["delay_s"], rel=1e-3)
    assert float(delay["new"]) == pytest.approx(slow["delay_s"], rel=1e-3)
    assert delay["bound"] == f"+10% (limit {1.1 * base['delay_s']:.4g})"
    assert not any(controller == "position" for controller, _, _ in rows)  # it does not respond either way
    # A bound looser than the observed slowdown passes the same results.
    loose = (slow["delay_s"] / base["delay_s"] - 1) * 100 + 1
    loose_force = (slow["deadband_force_n"] / base["deadband_force_n"] - 1) * 100 + 1
    spec = f"delay_s:+{loose:.1f}%,deadband_force_n:+{loose_force:.1f}%,direction_cosine:-0.05"
    code, out, _ = run_compare(capsys, results["base"], results["slow"], "--fail-on", spec)
    assert code == cmp.EXIT_PASS and table_rows(out) and all(r["verdict"] == "within bound" for r in table_rows(out))


def test_a_faster_controller_is_an_improvement(capsys, results):
    code, out, _ = run_compare(capsys, results["slow"], results["base"])
    verdicts = {r["metric"]: r["verdict"] for r in table_rows(out)}
    assert code == cmp.EXIT_PASS and verdicts["delay_s"] == "improved"


def test_a_lost_response_regresses_every_bounded_response_metric(capsys, results):
    assert admittance_push(summary_of(results["deaf"]))["responded"] is False
    spec = RESPONSE_BOUNDS + ",peak_displacement_m:+100%"
    code, out, _ = run_compare(capsys, results["base"], results["deaf"], "--fail-on", spec)
    assert code == cmp.EXIT_REGRESSION
    rows = {r["metric"]: r for r in table_rows(out) if r["controller"] == "admittance"}
    for metric in ("delay_s", "deadband_force_n", "direction_cosine", "deadband_torque_nm"):
        assert rows[metric]["verdict"] == "**REGRESSION**" and rows[metric]["change"] == "no response"
        assert rows[metric]["new"] == "null"
    assert rows["peak_displacement_m"]["change"] != "no response"  # not a response metric: bounded on its value
    # Back the other way, the response is regained: improvements, not checks of a null base.
    code, out, _ = run_compare(capsys, results["deaf"], results["base"], "--fail-on", RESPONSE_BOUNDS)
    assert code == cmp.EXIT_PASS
    assert {r["change"] for r in table_rows(out)} == {"responds now"}


def test_a_lost_response_by_hand_even_where_the_metric_was_null(tmp_path, capsys):
    base = write_summary(tmp_path / "base.json", [make_run(pushes=[{**responding(), "direction_cosine": None}])])
    new = write_summary(tmp_path / "new.json", [make_run(pushes=[{}])])
    code, out, _ = run_compare(capsys, base, new, "--fail-on", RESPONSE_BOUNDS + ",response_time_s:+1")
    assert code == cmp.EXIT_REGRESSION
    flagged = {r["metric"] for r in table_rows(out) if r["verdict"] == "**REGRESSION**"}
    assert flagged == {"delay_s", "deadband_force_n", "direction_cosine", "deadband_torque_nm", "response_time_s"}


# One-sided runs and pushes


def test_one_sided_runs_exit_2_unless_allowed(tmp_path, capsys, results):
    summary = summary_of(results["base"])
    only_admittance = copy.deepcopy(summary)
    only_admittance["runs"] = [r for r in summary["runs"] if r["controller"] == "admittance"]
    new = tmp_path / "new.json"
    new.write_text(json.dumps(only_admittance), encoding="utf-8")
    code, out, _ = run_compare(capsys, results["base"], new)
    assert code == cmp.EXIT_INVALID and "**FAIL: runs missing**" in out
    assert "- BASE only: tiny / position / seed 0" in out
    assert run_compare(capsys, results["base"], new, "--allow-missing")[0] == cmp.EXIT_PASS
    code, out, _ = run_compare(capsys, new, results["base"], "--allow-missing")
    assert code == cmp.EXIT_PASS and "- NEW only: tiny / position / seed 0" in out and "(allowed)" in out
    # Allowed missing runs do not hide a regression elsewhere.
    slow = summary_of(results["slow"])
    slow["runs"] = [r for r in slow["runs"] if r["controller"] == "admittance"]
    new.write_text(json.dumps(slow), encoding="utf-8")
    assert run_compare(capsys, results["base"], new, "--allow-missing")[0] == cmp.EXIT_REGRESSION


def test_one_sided_pushes_are_listed_like_runs(tmp_path, capsys):
    base = write_summary(tmp_path / "base.json", [make_run(pushes=[responding(), responding()])])
    new = write_summary(tmp_path / "new.json", [make_run(pushes=[responding()])])
    code, out, _ = run_compare(capsys, base, new)
    assert code == cmp.EXIT_INVALID and "- BASE only: s / c / seed 0, push 1" in out
    assert run_compare(capsys, base, new, "--allow-missing")[0] == cmp.EXIT_PASS


def test_runs_differing_in_seed_do_not_match(tmp_path, capsys):
    base = write_summary(tmp_path / "base.json", [make_run(seed=0)])
    new = write_summary(tmp_path / "new.json", [make_run(seed=1)])
    code, out, _ = run_compare(capsys, base, new)
    assert code == cmp.EXIT_INVALID
    assert "- BASE only: s / c / seed 0" in out and "- NEW only: s / c / seed 1" in out


# SPEC grammar and bounds


@pytest.mark.parametrize(
    ("spec", "named"),
    [
        ("", "empty SPEC"),
        ("delay_s", "item 1 ('delay_s')"),
        ("delay_s:10%", "item 1 ('delay_s:10%')"),
        ("delay_s:+x%", "item 1 ('delay_s:+x%')"),
        ("delay_s:+10%,bogus_s:+1", "unknown metric 'bogus_s'"),
        ("delay_s:+10%,responded:-1", "unknown metric 'responded'"),
        ("delay_s:+10%,delay_s:+5%", "'delay_s' is bounded twice"),
        ("delay_s:+10%,", "item 2 (empty)"),
    ],
)
def test_a_bad_spec_exits_2_naming_the_item(capsys, results, spec, named):
    code, out, err = run_compare(capsys, results["base"], results["base"], "--fail-on", spec)
    assert code == cmp.EXIT_INVALID and out == ""
    assert named in err and err.startswith("touchbench compare: --fail-on:")


def test_spec_grammar_sign_is_the_bad_direction():
    delay, cosine, rel_cosine, fm = cmp.parse_spec(
        " delay_s:+10% , direction_cosine:-0.05,estimate_direction_accuracy:-10%, false_motion_deg:+.5"
    )
    assert (delay.metric, delay.bad_sign, delay.relative) == ("delay_s", 1, True)
    assert delay.limit(2.0) == pytest.approx(2.2) and delay.regressed(2.0, 2.3) and not delay.regressed(2.0, 2.2)
    assert cosine.limit(0.9) == pytest.approx(0.85) and cosine.regressed(0.9, 0.8) and not cosine.regressed(0.9, 2.0)
    assert rel_cosine.limit(-0.5) == pytest.approx(-0.55)  # relative to |base|, still in the bad direction
    assert (fm.amount, fm.relative, fm.text) == (0.5, False, "+0.5")
    assert [b.metric for b in cmp.parse_spec(cmp.DEFAULT_SPEC)] == [
        "delay_s",
        "deadband_force_n",
        "direction_cosine",
        "estimate_direction_accuracy",
        "human_impulse_ns",
        "hand_peak_force_n",
        "time_to_target_s",
        "final_error_m",
    ]


def test_relative_bound_on_a_zero_base_allows_no_change_in_the_bad_direction(tmp_path, capsys):
    base = write_summary(tmp_path / "base.json", [make_run(false_motion_deg=0.0)])
    worse = write_summary(tmp_path / "worse.json", [make_run(false_motion_deg=0.001)])
    code, out, _ = run_compare(capsys, base, worse, "--fail-on", "false_motion_deg:+10%")
    (row,) = table_rows(out)
    assert code == cmp.EXIT_REGRESSION and row["push"] == "run" and row["bound"] == "+10% (limit 0)"
    assert run_compare(capsys, base, worse, "--fail-on", "false_motion_deg:+0.01")[0] == cmp.EXIT_PASS


def test_null_metrics_a_null_base_is_not_checked_a_lost_value_regresses(tmp_path, capsys):
    spec = "estimate_direction_accuracy:-0.05"
    with_value = write_summary(tmp_path / "a.json", [make_run(pushes=[responding(accuracy=0.9)])])
    without = write_summary(tmp_path / "b.json", [make_run(pushes=[responding(accuracy=None)])])
    code, out, _ = run_compare(capsys, without, with_value, "--fail-on", spec)
    assert code == cmp.EXIT_PASS and table_rows(out)[0]["verdict"] == "not checked"
    code, out, _ = run_compare(capsys, with_value, without, "--fail-on", spec)
    assert code == cmp.EXIT_REGRESSION and table_rows(out)[0]["change"] == "value lost"


def test_status_ok_to_not_ok_regresses_and_not_ok_to_ok_improves(tmp_path, capsys):
    ok = write_summary(tmp_path / "ok.json", [make_run(pushes=[responding()])])
    diverged = write_summary(tmp_path / "div.json", [make_run(status="diverged", pushes=[responding(delay_s=9.0)])])
    failed = write_summary(tmp_path / "failed.json", [make_run(status="failed", pushes=[responding(delay_s=1.0)])])
    code, out, _ = run_compare(capsys, ok, diverged)
    (row,) = table_rows(out)  # the status, not the metrics of an unfinished run
    assert code == cmp.EXIT_REGRESSION and (row["metric"], row["base"], row["new"]) == ("status", "ok", "diverged")
    code, out, _ = run_compare(capsys, diverged, ok)
    assert code == cmp.EXIT_PASS and table_rows(out)[0]["verdict"] == "improved"
    code, out, _ = run_compare(capsys, failed, diverged)
    assert code == cmp.EXIT_PASS and table_rows(out)[0]["verdict"] == "not checked"
    failed_later = write_summary(tmp_path / "f2.json", [make_run(status="failed", pushes=[responding(delay_s=5.0)])])
    code, out, _ = run_compare(capsys, failed, failed_later)  # both not ok: their metrics are not compared
    assert code == cmp.EXIT_PASS and table_rows(out) == []


def test_contact_run_metrics_are_bounded_and_tolerated_when_absent(tmp_path, capsys):
    def contact_run(rmse: float | None, settling: float | None) -> dict[str, Any]:
        metrics = {"force_rmse_n": rmse, "first_contact_overshoot_n": 1.0, "settling_time_s": settling}
        return make_run("wall", "hybrid", pushes=[], kind="contact", contact={**metrics, "path_error_m": 0.01})

    push_run = make_run("tiny", "admittance", pushes=[responding()])  # no "contact" key at all
    base = write_summary(tmp_path / "base.json", [contact_run(2.0, 0.5), push_run])
    worse = write_summary(tmp_path / "worse.json", [contact_run(2.5, None), push_run])
    spec = cmp.DEFAULT_SPEC + ",force_rmse_n:+10%,settling_time_s:+20%,path_error_m:+0.001"
    code, out, _ = run_compare(capsys, base, worse, "--fail-on", spec)
    assert code == cmp.EXIT_REGRESSION
    rows = {r["metric"]: r for r in table_rows(out)}
    assert set(rows) == {"force_rmse_n", "settling_time_s"}
    assert rows["force_rmse_n"]["bound"] == "+10% (limit 2.2)" and rows["settling_time_s"]["change"] == "value lost"
    assert all(r["scenario"] == "wall" and r["push"] == "run" for r in rows.values())
    assert run_compare(capsys, base, base, "--fail-on", spec)[0] == cmp.EXIT_PASS


def test_the_report_is_deterministic_with_regressions_first(tmp_path, capsys):
    runs = [
        make_run("a", "v", pushes=[responding(delay_s=0.5)]),
        make_run("a", "x", pushes=[responding(delay_s=0.5), responding(cosine=0.9)]),
        make_run("a", "w", seed=2, pushes=[responding(force_n=10.0)]),
    ]
    changed = copy.deepcopy(runs)
    changed[0]["pushes"][0]["delay_s"] = 0.52  # within bound
    changed[1]["pushes"][1]["direction_cosine"] = 0.5  # regression
    changed[2]["pushes"][0]["deadband_force_n"] = 20.0  # regression
    base = write_summary(tmp_path / "base.json", runs)
    new = write_summary(tmp_path / "new.json", changed)
    shuffled = write_summary(tmp_path / "shuffled.json", changed[::-1])
    out = run_compare(capsys, base, new)[1]
    keys = [(r["scenario"], r["controller"], r["push"], r["metric"], r["verdict"]) for r in table_rows(out)]
    assert keys == [
        ("a", "w", "0", "deadband_force_n", "**REGRESSION**"),
        ("a", "x", "1", "direction_cosine", "**REGRESSION**"),
        ("a", "v", "0", "delay_s", "within bound"),  # first by key, but after the regressions
    ]
    assert run_compare(capsys, base, shuffled)[1] == out.replace(str(new), str(shuffled))


# Bad input files


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (None, "holds no summary.json"),
        ("{not json", "not readable JSON"),
        ({"schema": 99, "runs": []}, "results schema 99"),
        ({"schema": SCHEMA_VERSION, "runs": [{"scenario": "s", "controller": "c", "status": "ok"}]}, "runs[0]"),
        ({"rows": []}, "neither a touchbench summary nor a pytest-benchmark JSON"),
        ({"benchmarks": [{"fullname": "t", "extra_info": {}}]}, "no benchmark carries a touchbench run"),
    ],
)
def test_bad_input_files_exit_2_naming_the_file(tmp_path, capsys, results, content, message):
    target = tmp_path / "empty-dir"
    target.mkdir()
    if content is not None:
        target = tmp_path / "summary.json"
        target.write_text(content if isinstance(content, str) else json.dumps(content), encoding="utf-8")
    code, out, err = run_compare(capsys, results["base"], target)
    assert code == cmp.EXIT_INVALID and out == "" and message in err and str(target) in err


def test_a_run_listed_twice_is_bad_input(tmp_path, capsys):
    twice = write_summary(tmp_path / "twice.json", [make_run(), make_run()])
    code, _, err = run_compare(capsys, twice, twice)
    assert code == cmp.EXIT_INVALID and "run s / c / seed 0 appears twice" in err


def test_a_non_number_metric_is_bad_input(tmp_path, capsys):
    base = write_summary(tmp_path / "base.json", [make_run(pushes=[responding()])])
    bad = write_summary(tmp_path / "bad.json", [make_run(pushes=[{**responding(), "delay_s": "slow"}])])
    code, _, err = run_compare(capsys, base, bad)
    assert code == cmp.EXIT_INVALID and "s / c / seed 0, push 0, delay_s (NEW): not a finite number" in err


def test_the_readable_schemas_include_the_one_written():
    assert SCHEMA_VERSION in cmp.READABLE_SCHEMAS


def test_the_metrics_that_separate_sensing_from_control_can_be_bounded(tmp_path, capsys):
    """A doubled over-estimate (gain 1.2 -> 2.4) regresses estimate_gain_error; a 10 deg worse direction error
    regresses direction_error_deg; an overpowered flag is no number to bound."""
    spec = "estimate_gain_error:+0.1,direction_error_deg:+5,apparent_damping_ns_m:+10%"
    assert [b.metric for b in cmp.parse_spec(spec)] == [
        "estimate_gain_error",
        "direction_error_deg",
        "apparent_damping_ns_m",
    ]
    with pytest.raises(cmp.CompareInputError, match="unknown metric 'overpowered'"):
        cmp.parse_spec("overpowered:+1")
    push = {**responding(), "direction_error_deg": 3.0, "estimate_gain": 1.2, "estimate_gain_error": 0.263}
    worse = {**push, "direction_error_deg": 13.0, "estimate_gain": 2.4, "estimate_gain_error": 1.263}
    base = write_summary(tmp_path / "base.json", [make_run(pushes=[push])])
    new = write_summary(tmp_path / "new.json", [make_run(pushes=[worse])])
    code, out, _ = run_compare(capsys, base, new, "--fail-on", spec)
    assert code == 1
    regressed = {row["metric"] for row in table_rows(out) if row.get("verdict") == "**REGRESSION**"}
    assert regressed == {"estimate_gain_error", "direction_error_deg"}
