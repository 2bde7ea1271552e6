"""The `touchbench` command end to end: results on disk, stdout table, exit codes, determinism."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bench import controllers
from bench.cli import main
from bench.results.schema import CONTACT_METRIC_KEYS, PUSH_METRIC_KEYS, SCHEMA_VERSION
from bench.sim.trace import contact_trace_columns
from bench.sim.trace import push_trace_columns as trace_columns
from tests.conftest import ROOT, SCENARIOS, SUITE_SEEDS, exit_code

REQUIRED_COLUMNS = ("t fx fy fz px py pz q1 q2 q1_ref q2_ref tau1_true tau2_true tau1_est tau2_est").split()
RUN_KEYS = {
    "scenario",
    "scenario_file",
    "controller",
    "seed",
    "status",
    "error",
    "wall_time_s",
    "sim_time_s",
    "real_time_factor",
    "false_motion_deg",
    "trace",
    "pushes",
}
PUSH_KEYS = {
    "index",
    "start",
    "duration",
    "peak",
    "location",
    "direction_deg",
    *PUSH_METRIC_KEYS,
}
assert {"onset_time_s", "delay_s", "deadband_force_n", "direction_cosine", "estimate_direction_accuracy"} <= PUSH_KEYS


def touchbench(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "bench", *args], cwd=cwd, capture_output=True, text=True, timeout=900)


@pytest.fixture
def suite_run(shipped_suite):
    return shipped_suite


def test_run_of_the_shipped_suite_writes_the_results_contract(suite_run):
    proc, out = suite_run
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["schema"] == SCHEMA_VERSION and summary["pybullet_version"] == "3.2.7"
    assert summary["created"].endswith("Z")
    files = sorted(SCENARIOS.rglob("*.yaml"))
    names = controllers.default_names()
    # every scenario with every default controller, at each seed
    assert len(summary["runs"]) == len(files) * len(names) * len(SUITE_SEEDS)
    for run in summary["runs"]:
        assert set(run) >= RUN_KEYS
        cls = controllers.get(run["controller"])
        if run["kind"] == "contact" and "contact" not in cls.scenario_kinds:
            assert run["status"] == "skipped" and run["trace"] is None and "contact" in run["error"]
            continue
        assert run["status"] == "ok", run["error"]
        for push in run["pushes"]:
            assert set(push) >= PUSH_KEYS
        with open(out / run["trace"], newline="") as handle:
            header = next(csv.reader(handle))
        if run["kind"] == "contact":
            rows, cols = run["contact"]["pad_shape"]
            assert header == contact_trace_columns(2, cls.extra_channels, rows * cols)
            assert set(run["contact"]) >= set(CONTACT_METRIC_KEYS) and run["contact"]["force_rmse_n"] is not None
            continue
        n_pushes = len(run["pushes"])
        assert set(REQUIRED_COLUMNS) <= set(header)
        for k in range(n_pushes):
            assert {f"f{k}x", f"f{k}y", f"f{k}z", f"p{k}x", f"p{k}y", f"p{k}z"} <= set(header)
        hands = tuple(k for k, push in enumerate(run["pushes"]) if push["profile"] == "hand")
        assert header == trace_columns(
            2, n_pushes, cls.extra_channels, skin=bool({"eit_skin", "taxels"} & cls.observations), hands=hands
        )
    by = {(r["scenario"], r["controller"]): r for r in summary["runs"] if r["seed"] == 0}
    assert by["fig4", "position"]["pushes"][0]["responded"] is False  # the stiff arm rejects the push
    assert by["fig4", "admittance"]["pushes"][0]["responded"] is True
    assert not list(out.rglob("*.tmp"))  # atomic writes leave no temporaries


def test_stdout_is_the_comparison_table_only(suite_run):
    proc, _ = suite_run
    assert "argv[0]" not in proc.stdout and "pybullet build time" not in proc.stdout
    lines = proc.stdout.splitlines()
    assert lines[0].split()[:3] == ["scenario", "push", "where"]
    assert all(name in lines[0] for name in controllers.default_names())
    assert any(line.startswith("fig5 ") for line in lines)
    assert any(line.startswith("idle ") for line in lines)


def test_invalid_input_exits_2_and_runs_nothing(write_scenario, tmp_path, capsys):
    """The process's exit code once (the console script's path), then the same verdicts from main() in-process."""
    bad = write_scenario("duration: 5\npushes:\n  - {strat: 1}\n", "bad.yaml")
    out = tmp_path / "never"
    proc = touchbench("run", str(bad), str(SCENARIOS / "idle.yaml"), "--out", str(out))
    assert proc.returncode == 2
    assert f"{bad}:3:" in proc.stderr and "pushes[0].strat" in proc.stderr
    assert not out.exists()
    assert exit_code(["validate", str(bad)]) == 2
    assert f"{bad}:3:" in capsys.readouterr().err
    assert exit_code(["validate", str(SCENARIOS)]) == 0
    assert exit_code(["run", str(SCENARIOS / "idle.yaml"), "--controllers", "pid", "--out", str(out)]) == 2
    assert not out.exists()
    assert exit_code(["frobnicate"]) == 2


def test_list_and_schema(capsys):
    assert main(["list"]) == 0
    listed = capsys.readouterr().out
    for word in ("jaco2dof", "position", "admittance", "jaco, ideal", "fig5.yaml", "delay_s", "false_motion_deg"):
        assert word in listed
    assert main(["schema"]) == 0
    assert json.loads(capsys.readouterr().out)["title"] == "touchbench scenario (push or contact)"


def test_a_crashing_run_is_recorded_with_its_trace_and_exit_1(tmp_path, monkeypatch, capsys):
    from bench.controllers.admittance import AdmittanceController

    original = AdmittanceController.step

    def failing(self, t_s, observation):
        if t_s >= 0.5:
            raise RuntimeError("boom")
        return original(self, t_s, observation)

    monkeypatch.setattr(AdmittanceController, "step", failing)
    out = tmp_path / "r"
    # --serial: the patch lives in this process (spawned pool workers would not see it)
    code = main(["run", str(SCENARIOS / "directions" / "dir_tip_left.yaml"), "--out", str(out), "--serial"])
    assert code == 1
    summary = json.loads((out / "summary.json").read_text())
    statuses = {r["controller"]: r for r in summary["runs"]}
    assert statuses["position"]["status"] == "ok"
    failed = statuses["admittance"]
    assert failed["status"] == "failed" and "boom" in failed["error"]
    rows = (out / failed["trace"]).read_text().splitlines()
    assert len(rows) == 1 + 50  # the samples recorded before the failure at t = 0.5 s


def _comparable(summary: dict) -> dict:
    summary = json.loads(json.dumps(summary))
    summary.pop("created")
    for run in summary["runs"]:
        run.pop("wall_time_s")
        run.pop("real_time_factor")
    return summary


def test_two_runs_are_identical(tmp_path):
    args = [
        str(SCENARIOS / "pugach2016" / "fig5.yaml"),
        str(SCENARIOS / "directions" / "dir_mid_up-left.yaml"),
        "--seed",
        "3",
    ]
    for name in ("a", "b"):
        assert main(["run", *args, "--out", str(tmp_path / name)]) == 0
    traces_a = sorted((tmp_path / "a" / "traces").iterdir())
    traces_b = sorted((tmp_path / "b" / "traces").iterdir())
    assert [p.name for p in traces_a] == [p.name for p in traces_b]
    assert all(a.read_bytes() == b.read_bytes() for a, b in zip(traces_a, traces_b, strict=True))
    summary_a = json.loads((tmp_path / "a" / "summary.json").read_text())
    summary_b = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert _comparable(summary_a) == _comparable(summary_b)
    assert all(r["seed"] == 3 for r in summary_a["runs"])
    assert "seed3" in traces_a[0].name


def test_a_bench_bug_is_recorded_as_crashed(write_scenario, monkeypatch):
    from bench.episode.run import run_episode
    from bench.execution.suite import load_scenario
    from bench.sim.world import World

    hold, calls = World.hold, []

    def broken(self, *args):
        calls.append(1)
        if len(calls) > 55:  # in period 55 (t = 0.55 s), the push acting since 0.51 s
            raise RuntimeError("bench bug")
        return hold(self, *args)

    monkeypatch.setattr(World, "hold", broken)
    path = write_scenario(
        "duration: 1.0\npushes:\n  - {start: 0.5, duration: 0.5, peak: 10, location: 0.3, direction: left}\n"
    )
    result = run_episode(load_scenario(path), "position")
    assert result.status == "crashed" and "bench bug" in result.error
    assert len(result.trace) == 55  # the samples before the bug, with their ground truth
    assert np.abs(result.trace["f0x"][-1]) + np.abs(result.trace["f0y"][-1]) > 0.1


def test_determinism_across_processes_and_hash_seeds(tmp_path):
    """Two separate processes with different PYTHONHASHSEED give byte-identical traces."""
    import os

    outs = []
    for hash_seed in ("1", "2"):
        out = tmp_path / f"run{hash_seed}"
        env = {**os.environ, "PYTHONHASHSEED": hash_seed}
        proc = subprocess.run(
            [sys.executable, "-m", "bench", "run", str(SCENARIOS / "skin" / "near_joint.yaml"), "--out", str(out)],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=600,
            env=env,
        )
        assert proc.returncode == 0, proc.stderr[-2000:]
        outs.append(out)
    a, b = (sorted((o / "traces").iterdir()) for o in outs)
    assert [p.name for p in a] == [p.name for p in b] and len(a) == len(controllers.default_names())
    assert all(x.read_bytes() == y.read_bytes() for x, y in zip(a, b, strict=True))
    assert _comparable(json.loads((outs[0] / "summary.json").read_text())) == _comparable(
        json.loads((outs[1] / "summary.json").read_text())
    )


def test_trace_csv_round_trip(suite_run):
    from bench.sim.trace import Trace

    _, out = suite_run
    path = next((out / "traces").glob("fig5__admittance__*.csv"))
    trace = Trace.from_csv(path)
    assert len(trace) == 2500 and "tau1_est" in trace
    assert trace.to_csv_text() == path.read_text()


def test_resume_builds_the_summary_and_index_from_the_records_on_disk(write_scenario, tmp_path, capsys):
    path = write_scenario(
        "duration: 0.6\npushes:\n  - {start: 0.1, duration: 0.4, peak: 20, location: 0.38, direction: left}\n"
    )
    out = tmp_path / "out"
    args = ["run", str(path), "--controllers", "position,admittance", "--serial", "--out", str(out)]
    assert main(args) == 0
    first = json.loads((out / "summary.json").read_text())
    (out / "summary.json").unlink()  # as a crash of the parent may leave it
    (out / "index.jsonl").write_text('{"index": 0, "rec', encoding="utf-8")  # torn by the crash
    capsys.readouterr()
    assert main([*args, "--resume"]) == 0
    assert "2 run(s) already complete, 0 run now" in capsys.readouterr().err
    again = json.loads((out / "summary.json").read_text())
    assert again["runs"] == first["runs"]  # the very records, in job order
    index = [json.loads(line) for line in (out / "index.jsonl").read_text().splitlines()]
    assert [entry["index"] for entry in index] == [0, 1] and [e["record"] for e in index] == first["runs"]
