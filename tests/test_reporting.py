"""`touchbench report`: self-contained HTML + Markdown from results files only; statuses shown as such;
several directories merged; bad input exits 2 naming the file; time no worse than linear in the runs."""

from __future__ import annotations

import base64
import copy
import json
import re
import shutil
import time
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pytest

from bench.cli import main
from bench.episode import loop as loop_module
from bench.execution.jobs import make_jobs
from bench.execution.local import SerialExecutor
from bench.execution.suite import load_scenarios, run_suite
from bench.learners.lms import LMSNeurons
from bench.learners.som import KohonenSOM
from bench.reporting import build_report, load_results
from bench.reporting.contact import contact_figure
from bench.reporting.figures import Curve, scenario_figure
from bench.reporting.load import ResultsError, Run, load_trace, scenario_group
from bench.reporting.samples import estimate_errors, rms_norm_nm
from bench.reporting.skin import u_matrix
from bench.reporting.stats import Spread, confusion_accuracy, confusion_sum
from bench.results.writer import ResultsWriter
from bench.scoring.push import PushWindow, false_motion_deg, push_metrics
from bench.sim import world as world_module
from bench.sim.trace import Trace
from bench.sim.trace import push_trace_columns as trace_columns
from bench.skin.model import NeuralSkinModel
from bench.util.figures import PALETTE, controller_colours

PUSH_YAML = """\
duration: 3.0
pushes:
  - {start: 0.5, duration: 1.5, peak: 30.0, location: 0.38, direction: left}
"""
IDLE_YAML = "duration: 1.5\npushes: []\n"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def real_results(tmp_path_factory) -> Path:
    """A small real results directory: two tiny scenarios with position and admittance."""
    root = tmp_path_factory.mktemp("real")
    group = root / "scenarios" / "tiny"
    group.mkdir(parents=True)
    (group / "push1.yaml").write_text(PUSH_YAML, encoding="utf-8")
    (group / "still.yaml").write_text(IDLE_YAML, encoding="utf-8")
    out = root / "results"
    jobs = make_jobs(load_scenarios([group]), ["position", "admittance"])
    run_suite(jobs, SerialExecutor(), ResultsWriter(out))
    return out


def read_summary(path: Path) -> dict[str, Any]:
    return json.loads((path / "summary.json").read_text(encoding="utf-8"))


def write_summary(path: Path, runs: list[dict[str, Any]]) -> None:
    path.mkdir(parents=True, exist_ok=True)
    summary = {"schema": 1, "touchbench_version": "test", "pybullet_version": "3.2.7", "created": "now", "runs": runs}
    (path / "summary.json").write_text(json.dumps(summary), encoding="utf-8")


def copy_results(source: Path, target: Path) -> Path:
    shutil.copytree(source, target)
    return target


def referenced_urls(html: str) -> list[str]:
    return re.findall(r"""(?:src|href)\s*=\s*["']([^"']*)["']""", html) + re.findall(r"url\(([^)]*)\)", html)


def embedded_pngs(html: str) -> list[bytes]:
    return [base64.b64decode(data) for data in re.findall(r'src="data:image/png;base64,([^"]+)"', html)]


@pytest.mark.parametrize(
    ("scenario_file", "group"),
    [
        ("scenarios/pugach2016/fig5.yaml", "pugach2016"),
        ("/work/main/scenarios/directions/dir_mid_up.yaml", "directions"),
        ("scenarios/a/b/x.yaml", "a/b"),
        ("scenarios/idle.yaml", "scenarios"),
        ("/tmp/elsewhere/mine/x.yaml", "mine"),
    ],
)
def test_scenario_group_is_the_directory_below_scenarios(scenario_file, group):
    assert scenario_group(scenario_file) == group


def test_report_of_real_results_is_self_contained_with_the_summary_table(real_results, tmp_path, monkeypatch):
    def no_simulation(*args, **kwargs):
        raise AssertionError("the report must not simulate")

    monkeypatch.setattr(loop_module.Episode, "__init__", no_simulation)
    monkeypatch.setattr(world_module.World, "__init__", no_simulation)
    html_path, md_path = build_report([real_results], tmp_path / "out")
    html = html_path.read_text(encoding="utf-8")
    md = md_path.read_text(encoding="utf-8")
    assert plt.get_fignums() == []  # object API: nothing left in pyplot's registry
    # Every reference is an embedded image or an in-page anchor: nothing to fetch, no local file.
    urls = referenced_urls(html)
    assert urls, "expected images and anchors"
    for url in urls:
        assert url.startswith(("data:image/png;base64,", "#")), url
    assert "<script" not in html and "<link" not in html and "http" not in html.replace("http-equiv", "")
    pngs = embedded_pngs(html)
    # two scenario figures + location + confusion (admittance estimates) + error histogram
    # + direction-error histogram
    assert len(pngs) == 6 and all(png.startswith(PNG_MAGIC) for png in pngs)
    # The Markdown carries the summary table, controllers side by side, with the records' own numbers.
    summary = read_summary(real_results)
    push = next(r for r in summary["runs"] if r["controller"] == "admittance" and r["pushes"])["pushes"][0]
    assert push["responded"], "the tiny push should move the admittance arm"
    assert "| scenario group | metric | position | admittance |" in md
    assert "| tiny (2 scenarios, seed 0) | responded | 0/1 | 1/1 |" in md
    assert f"| delay, s | - | {push['delay_s']:.2f} |" in md
    assert f"{push['delay_s']:.2f} / {push['deadband_force_n']:.1f} / {push['direction_cosine']:+.2f}" in md
    assert "## Summary" in md and "## Runs not ok" not in md
    assert "<th>scenario group</th><th>metric</th><th>position</th><th>admittance</th>" in html


def test_scenario_figure_marks_every_response_on_the_angle_panels(real_results):
    results = load_results([real_results])
    runs = [r for r in results.runs if r.scenario == "push1"]
    curves = [Curve(run, load_trace(run)[0]) for run in runs]
    fig = scenario_figure("push1", runs[0].pushes, curves, controller_colours(["position", "admittance"], []))
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ["|force|, N", "q1, deg", "q2, deg", "tau1, N m", "tau2, N m"]
    responded = sum(bool(p["responded"]) for r in runs for p in r.pushes)
    assert responded == 1
    q1_markers = [line for line in fig.axes[1].lines if line.get_marker() == "v"]
    assert len(q1_markers) == responded
    response = next(p for r in runs for p in r.pushes if p["responded"])
    assert q1_markers[0].get_xdata()[0] == pytest.approx(response["response_time_s"])


def test_colours_follow_the_registry_order_then_the_rest():
    colours = controller_colours(["ghost", "admittance"], ["position", "admittance"])
    assert colours == {"admittance": PALETTE[1], "ghost": PALETTE[2]}


def test_a_missing_trace_is_noted_and_the_report_still_written(real_results, tmp_path):
    out = copy_results(real_results, tmp_path / "res")
    run = next(r for r in read_summary(out)["runs"] if r["controller"] == "admittance" and r["pushes"])
    (out / run["trace"]).unlink()
    _, md_path = build_report([out], out)
    md = md_path.read_text(encoding="utf-8")
    assert f"Not drawn (seed 0): admittance: ok; trace file missing: {out / run['trace']}" in md
    assert "## Notes" in md


def test_estimate_errors_reproduce_the_metric_rms(real_results):
    results = load_results([real_results])
    run = next(r for r in results.runs if r.controller == "admittance" and r.pushes)
    trace, why = load_trace(run)
    assert why is None
    errors = estimate_errors(trace, run.pushes)
    assert errors is not None and errors.shape[1] == 2 and len(errors) > 50
    assert rms_norm_nm(errors) == pytest.approx(run.pushes[0]["torque_error_rms_nm"], rel=1e-9)
    assert confusion_accuracy(confusion_sum([run])) == pytest.approx(run.pushes[0]["estimate_direction_accuracy"])
    position = next(r for r in results.runs if r.controller == "position" and r.pushes)
    assert estimate_errors(load_trace(position)[0], position.pushes) is None  # no estimate, no error


def test_failed_crashed_diverged_and_skipped_runs_are_shown_as_such(real_results, tmp_path):
    out = copy_results(real_results, tmp_path / "res")
    runs = read_summary(out)["runs"]
    good = next(r for r in runs if r["controller"] == "admittance" and r["pushes"])
    trace = Trace.from_csv(out / good["trace"])
    trace.head(120).to_csv(out / "traces" / "cut.csv")
    crashed = {
        **copy.deepcopy(good),
        "seed": 1,
        "status": "crashed",
        "error": "RuntimeError: boom",
        "trace": "traces/cut.csv",
    }
    diverged = {**copy.deepcopy(good), "seed": 2, "status": "diverged", "error": "q2 beyond its limit", "trace": None}
    skipped = {
        **copy.deepcopy(good),
        "controller": "skin",
        "status": "skipped",
        "error": "robot has no eit_skin",
        "trace": None,
    }
    failed = {
        **copy.deepcopy(good),
        "controller": "hybrid",
        "status": "failed",
        "error": "ValueError: bad command",
        "trace": None,
    }
    write_summary(out, [*runs, crashed, diverged, skipped, failed])
    html_path, md_path = build_report([out], out)
    md, html = md_path.read_text(encoding="utf-8"), html_path.read_text(encoding="utf-8")
    for status, error in (
        ("CRASHED", "RuntimeError: boom"),
        ("DIVERGED", "q2 beyond its limit"),
        ("SKIPPED", "robot has no eit_skin"),
        ("FAILED", "ValueError: bad command"),
    ):
        assert re.search(rf"\| {status} \| push1 \| \w+ \| \d \| {re.escape(error)} \|", md), status
        assert f'<td class="bad">{status}</td>' in html or status == "SKIPPED"
    assert "4 runs are not ok" in md
    # The summary counts them beside the numbers of the ok runs; controllers with no ok run say why.
    assert (
        "| tiny (2 scenarios, seeds 0-2) | responded | 0/1 | 1/1 (1 crashed, 1 diverged) | 1 skipped | 1 failed |" in md
    )
    assert "Not drawn (seed 0): skin: SKIPPED (robot has no eit_skin); hybrid: FAILED (ValueError: bad command)" in md


def test_several_results_directories_are_merged_with_the_spread_over_seeds(real_results, tmp_path):
    second = copy_results(real_results, tmp_path / "second")
    third = copy_results(real_results, tmp_path / "third")
    delays = {}
    for seed, target in ((1, second), (2, third)):
        runs = read_summary(target)["runs"]
        for run in runs:
            run["seed"] = seed
            for push in run["pushes"]:
                if push["delay_s"] is not None:
                    push["delay_s"] += 0.25 * seed
                    delays[seed] = push["delay_s"]
        write_summary(target, runs)
    base = next(p for r in read_summary(real_results)["runs"] for p in r["pushes"] if p["delay_s"] is not None)
    results = load_results([real_results, second, third])
    assert len(results.runs) == 3 * len(read_summary(real_results)["runs"]) and len(results.sources) == 3
    _, md_path = build_report([real_results, second, third], tmp_path / "out")
    md = md_path.read_text(encoding="utf-8")
    low, mid, high = sorted([base["delay_s"], delays[1], delays[2]])
    assert f"| delay, s | - | {mid:.2f} [{low:.2f}–{high:.2f}] |" in md
    assert "tiny (2 scenarios, seeds 0-2)" in md
    # The same (scenario, controller, seed) again: the later directory's run replaces the earlier, noted.
    again = load_results([real_results, second, copy_results(second, tmp_path / "second_again")])
    assert len(again.runs) == 2 * len(read_summary(real_results)["runs"])
    assert any("replacing" in note for note in again.notes)
    assert {r.source for r in again.runs if r.seed == 1} == {tmp_path / "second_again"}


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (None, "no such file"),
        ("{not json", "not valid JSON (line 1, column 2"),
        ('{"schema": 2, "runs": []}', "schema 2"),
        ('{"schema": 1, "runs": {}}', "'runs' must be a list"),
        ('{"schema": 1, "runs": [{"scenario": "a", "controller": "b", "status": "ok"}]}', "runs[0]: missing 'seed'"),
        ('{"schema": 1, "runs": [{"scenario": "a", "controller": "b", "seed": "0", "status": "ok"}]}', "runs[0].seed"),
    ],
)
def test_missing_or_corrupt_summary_exits_2_naming_the_file(tmp_path, capsys, content, message):
    results = tmp_path / "res"
    results.mkdir()
    if content is not None:
        (results / "summary.json").write_text(content, encoding="utf-8")
    assert main(["report", str(results), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert str(results / "summary.json") in err and message in err
    assert not (tmp_path / "out" / "report.html").exists()


def test_cli_report_writes_both_files_into_the_results_directory(real_results, tmp_path, capsys):
    out = copy_results(real_results, tmp_path / "res")
    assert main(["report", str(out)]) == 0
    printed = capsys.readouterr().out.split()
    assert printed == [str(out / "report.html"), str(out / "report.md")]
    assert main(["report", str(tmp_path / "nowhere")]) == 2
    assert "no such results directory" in capsys.readouterr().err
    assert main(["report", str(out), str(out)]) == 2  # several RESULTS need -o


# --- contact tasks and skin models: formats being added, built here by hand -------------------------


def contact_trace(n: int, offset_n: float) -> Trace:
    t = np.arange(n) * 0.01
    desired = np.where(t >= 0.5, 5.0, 0.0)
    return Trace(
        {
            "t": t,
            "fd_n": desired,
            "fn_ft_n": desired + offset_n * np.exp(-(t - 0.5).clip(0) * 3) * (t >= 0.5),
            "fn_true_n": desired + 0.5 * offset_n * (t >= 0.5),
            "path_s_m": t * 0.01,
            "path_error_m": 0.001 * np.sin(t),
            "ts_pressed_cells": np.where(t >= 0.5, 12.0, 0.0),
            "ts_voltage_sum_v": np.where(t >= 0.5, 3.5, 0.0),
        }
    )


def contact_record(controller: str, seed: int, metrics: dict[str, float | None], trace: str | None) -> dict[str, Any]:
    return {
        "kind": "contact",
        "scenario": "wipe",
        "scenario_file": "scenarios/wangli2010/wipe.yaml",
        "controller": controller,
        "seed": seed,
        "status": "ok",
        "error": None,
        "trace": trace,
        "pushes": [],
        "false_motion_deg": None,
        "contact": metrics,
    }


def test_contact_runs_get_their_figures_and_metric_table(tmp_path):
    out = tmp_path / "contact"
    (out / "traces").mkdir(parents=True)
    contact_trace(200, 2.0).to_csv(out / "traces" / "wipe_hybrid.csv")
    contact_trace(200, 4.0).to_csv(out / "traces" / "wipe_admittance.csv")
    metrics = {"force_rmse_n": 0.8, "first_contact_overshoot_n": 1.9, "settling_time_s": 0.42, "path_error_m": 0.0012}
    runs = [
        contact_record("hybrid", 0, metrics, "traces/wipe_hybrid.csv"),
        contact_record("hybrid", 1, {**metrics, "force_rmse_n": 1.2}, "traces/wipe_hybrid.csv"),
        contact_record("admittance", 0, {**metrics, "settling_time_s": None}, "traces/wipe_admittance.csv"),
    ]
    write_summary(out, runs)
    html_path, md_path = build_report([out], out)
    md = md_path.read_text(encoding="utf-8")
    assert "## Contact tasks" in md
    assert "| contact scenario | metric | admittance | hybrid |" in md
    assert "| wipe | force RMSE | 0.80 N | 1.00 N [0.80–1.20] |" in md
    assert "| settling time | - | 0.42 s |" in md
    assert "| path error | 1.20 mm | 1.20 mm |" in md
    pngs = embedded_pngs(html_path.read_text(encoding="utf-8"))
    assert len(pngs) == 1 and pngs[0].startswith(PNG_MAGIC)
    results = load_results([out])
    curves = [Curve(run, load_trace(run)[0]) for run in results.runs if run.seed == 0]
    fig = contact_figure("wipe", curves, {"hybrid": "red", "admittance": "blue"})
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ["normal force, N", "pressed cells", "taxel voltage sum, V", "path error, mm"]
    assert len(fig.axes[0].lines) == 1 + 2 * 2  # desired once; measured and true per controller


def tiny_skin_model(path: Path) -> dict[str, Any]:
    rng = np.random.default_rng(0)
    som = KohonenSOM(4, 4)
    som.weights_ = rng.normal(size=(16, 208))
    som.grid_ = som._grid()
    lms = LMSNeurons()
    lms.weights_ = rng.normal(size=(16, 4))
    lms.errors_ = [0.3, 0.2, 0.15]
    meta = {"som_quantization_error": 4.321, "som_topographic_error": 0.0456, "lms_rms_error_by_epoch": lms.errors_}
    NeuralSkinModel(som, lms, np.zeros(208), 1.0, 0.003, meta).save(path)
    return meta


def test_skin_model_records_get_the_learning_figures(real_results, tmp_path):
    out = copy_results(real_results, tmp_path / "res")
    runs = read_summary(out)["runs"]
    meta = tiny_skin_model(tmp_path / "model.npz")
    runs[0]["skin_model"] = {"path": str(tmp_path / "model.npz"), "metadata": meta}
    runs[1]["skin_model"] = {"path": str(tmp_path / "gone.npz"), "metadata": {**meta, "som_topographic_error": 0.07}}
    write_summary(out, runs)
    html_path, md_path = build_report([out], out)
    md = md_path.read_text(encoding="utf-8")
    assert "## Skin learning" in md
    assert f"| {tmp_path / 'model.npz'} | - | - | 4.321 | 0.046 | 0.3000 → 0.1500 | no |" in md
    assert f"| {tmp_path / 'gone.npz'} | - | - | 4.321 | 0.070 |" in md
    assert "model file not found" in md
    assert len(embedded_pngs(html_path.read_text(encoding="utf-8"))) == 6 + 2  # a figure per model


def test_u_matrix_is_the_mean_distance_to_grid_neighbours():
    rows, cols = 3, 4
    weights = np.array([[float(c), 0.0] for r in range(rows) for c in range(cols)])  # neighbours 1 apart across
    u = u_matrix(weights, rows, cols)
    # a corner has 1 horizontal (1.0) and 1 vertical (0.0) neighbour; an inner cell 2 of each
    assert u[0, 0] == pytest.approx(0.5) and u[1, 1] == pytest.approx(0.5) and u[1, 0] == pytest.approx(1 / 3)


def test_spread_formats_median_and_range_over_seeds():
    assert Spread.of([0.9, 0.5, 0.7]).format(".2f") == "0.70 [0.50–0.90]"
    assert Spread.of([0.5, None]).format(".2f", " s") == "0.50 s"
    assert Spread.of([None]) is None


# --- speed: no worse than linear in the number of runs ----------------------------------------------


def synthetic_trace(moves: bool, lag_s: float = 0.4) -> Trace:
    """10 s at 100 Hz, one 20 N push from 2 s to 6 s; the arm turns after lag_s if it moves."""
    n = 1000
    trace = Trace.allocate(trace_columns(2, 1, ()), n)
    c = trace.columns
    t = np.arange(n) * 0.01
    c["t"][:] = t
    force = np.where((t >= 2.0) & (t < 6.0), 20.0 * np.clip((t - 2.0) / 0.5, 0, 1), 0.0)
    q1 = np.where(moves, np.clip(t - 2.0 - lag_s, 0, 4.0 - lag_s) * 0.1, 0.0) * np.ones(n)
    for name in ("q2", "qd2", "q2_ref", "tau2_true", "tau2_meas", "tau2_true_push0", "fx", "fz", "f0x", "f0z"):
        c[name][:] = 0.0
    c["q1"][:] = c["q1_ref"][:] = q1
    c["qd1"][:] = np.gradient(q1, t)
    c["fy"][:] = c["f0y"][:] = force
    c["tau1_true"][:] = c["tau1_meas"][:] = c["tau1_true_push0"][:] = force * 0.38
    rng = np.random.default_rng(1)
    c["tau1_est"][:] = force * 0.38 + rng.normal(0, 0.3, n)
    c["tau2_est"][:] = rng.normal(0, 0.1, n)
    for axis, value in (("x", 0.38), ("y", 0.0), ("z", 0.3)):
        c[f"p0{axis}"][:] = value + (0.38 * q1 if axis == "y" else 0.0)
        c[f"p{axis}"][:] = np.where(force > 0, c[f"p0{axis}"], np.nan)
    return trace


def synthetic_results(out: Path, n_scenarios: int) -> None:
    """n_scenarios x 2 controllers, each run with a trace of its own (the arm's lag differs per scenario)."""
    (out / "traces").mkdir(parents=True)
    records = []
    for controller, moves in (("position", False), ("admittance", True)):
        for i in range(n_scenarios):
            trace = synthetic_trace(moves, lag_s=0.2 + 0.5 * i / n_scenarios)
            trace.to_csv(out / "traces" / f"s{i}__{controller}.csv")
            metrics = push_metrics(trace, PushWindow(0, 2.0, 4.0))
            push = {"index": 0, "start": 2.0, "duration": 4.0, "peak": 20.0, "location": 0.1 + 0.3 * i / n_scenarios}
            records.append(
                {
                    "scenario": f"s{i}",
                    "scenario_file": f"scenarios/g{i % 5}/s{i}.yaml",
                    "controller": controller,
                    "seed": 0,
                    "status": "ok",
                    "error": None,
                    "trace": f"traces/s{i}__{controller}.csv",
                    "false_motion_deg": false_motion_deg(trace, 2.0),
                    "pushes": [{**push, "direction_deg": 270.0, **metrics}],
                }
            )
    write_summary(out, records)


def report_time(results: Path, out: Path) -> float:
    start = time.perf_counter()
    build_report([results], out)
    return time.perf_counter() - start


def test_report_time_grows_no_worse_than_linearly(tmp_path):
    """5x the runs may take at most 6x as long (a report that grew with the square of the runs would take 25x)."""
    synthetic_results(tmp_path / "r10", 5)
    synthetic_results(tmp_path / "r50", 25)
    assert len(load_results([tmp_path / "r50"]).runs) == 50 and len(load_results([tmp_path / "r10"]).runs) == 10
    build_report([tmp_path / "r10"], tmp_path / "warm")  # imports and font cache out of the timing
    small = min(report_time(tmp_path / "r10", tmp_path / "o10") for _ in range(3))
    # Best of up to 3 for the large report too (stopping once within the bound): timing noise on a shared
    # machine only ever slows a run down.
    large = float("inf")
    for _ in range(3):
        large = min(large, report_time(tmp_path / "r50", tmp_path / "o50"))
        if large / small <= 6.0:
            break
    md = (tmp_path / "o50" / "report.md").read_text(encoding="utf-8")
    assert len(set((tmp_path / "r50" / "traces").glob("*.csv"))) == 50  # a trace per run, all read
    assert md.count("\n### s") == 25 and "| g0 (5 scenarios, seed 0) | responded | 0/5 | 5/5 |" in md
    assert large / small <= 6.0, f"50 runs took {large / small:.1f}x as long as 10 ({large:.2f} s / {small:.2f} s)"


def test_run_wrapper_reads_kind_and_defaults():
    run = Run(Path("."), {"scenario": "a", "controller": "b", "seed": 0, "status": "ok"})
    assert run.kind == "push" and run.pushes == [] and run.trace_path is None and run.group == "(unknown)"
    assert load_trace(run) == (None, "no trace recorded")
    with pytest.raises(ResultsError, match="no such results directory"):
        load_results([Path("/nonexistent/results")])
