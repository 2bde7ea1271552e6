"""The executors: serial, the local process pool and Dask give the same results; a run that kills its worker
is recorded as crashed and the suite goes on; records, keys and --seeds."""

from __future__ import annotations

import json
import os
import signal
from pathlib import Path

import pytest

from bench import controllers
from bench.cli import _parse_seeds, _UsageError, main
from bench.controllers.position import PositionController
from bench.execution.dask import DaskExecutor
from bench.execution.jobs import make_jobs
from bench.execution.local import LocalPool, SerialExecutor
from bench.execution.suite import load_scenarios, run_suite
from bench.results.keys import run_key
from bench.results.schema import RECORDS_DIR
from bench.results.writer import ResultsWriter

PUSH = (
    "duration: 1.5\npushes:\n"
    "  - {start: 0.2, duration: 1.0, peak: 25, profile: step, location: 0.38, direction: left}\n"
)
TWO_PUSHES = (
    "duration: 2.0\nseed: 4\npushes:\n"
    "  - {start: 0.1, duration: 0.8, peak: 30, location: 0.30, direction: up}\n"
    "  - {start: 1.0, duration: 0.9, peak: 15, profile: half-sine, location: 0.41, direction: 135}\n"
)
TIMING = ("wall_time_s", "real_time_factor")


class KillerController(PositionController):
    """Holds the pose, then kills its own process 0.3 s into the run (as a segfault in PyBullet would)."""

    name = "test-killer"
    in_default_runs = False

    def step(self, t_s, observation):
        if t_s >= 0.3:
            os.kill(os.getpid(), signal.SIGKILL)
        return super().step(t_s, observation)


@pytest.fixture
def killer(monkeypatch):
    """The killer, registered here only for this test (workers register it from the job's class path)."""
    monkeypatch.setitem(controllers._REGISTRY, KillerController.name, KillerController)
    return KillerController.name


@pytest.fixture(scope="module")
def tiny(tmp_path_factory) -> list:
    folder = tmp_path_factory.mktemp("tiny")
    (folder / "push.yaml").write_text(PUSH, encoding="utf-8")
    (folder / "two.yaml").write_text(TWO_PUSHES, encoding="utf-8")
    return load_scenarios([folder])


def _run(executor, jobs, out: Path) -> tuple[list[dict], dict[str, str]]:
    writer = ResultsWriter(out)
    with executor:
        run_suite(jobs, executor, writer)
    traces = {p.name: p.read_text() for p in sorted((out / "traces").iterdir())}
    return writer.runs, traces


def _comparable(runs: list[dict]) -> list[dict]:
    return [{k: v for k, v in run.items() if k not in TIMING} for run in json.loads(json.dumps(runs))]


@pytest.fixture(scope="module")
def serial_results(tiny, tmp_path_factory):
    jobs = make_jobs(tiny, ["position", "admittance", "skin", "hybrid"], seeds=[None, 2])
    return jobs, _run(SerialExecutor(), jobs, tmp_path_factory.mktemp("serial"))


def test_serial_results_are_in_job_order_with_keys(serial_results, tiny):
    jobs, (runs, traces) = serial_results
    assert [(r["scenario"], r["seed"], r["controller"]) for r in runs] == [
        (j.scenario_name, j.seed, j.controller) for j in jobs
    ]
    assert [r["seed"] for r in runs if r["scenario"] == "two"] == [4] * 4 + [2] * 4  # None: the scenario's own
    assert [r["key"] for r in runs] == [j.key for j in jobs] and len({j.key for j in jobs}) == len(jobs)
    assert all(r["status"] == "ok" for r in runs)
    assert len(traces) == len(jobs) and "two__admittance__seed2.csv" in traces


def test_a_local_pool_gives_the_serial_results(serial_results, tmp_path):
    jobs, (runs, traces) = serial_results
    pool_runs, pool_traces = _run(LocalPool(2), jobs, tmp_path)
    assert _comparable(pool_runs) == _comparable(runs)
    assert pool_traces == traces


def test_a_dask_local_cluster_of_two_workers_gives_the_serial_results(serial_results, tmp_path):
    jobs, (runs, traces) = serial_results
    dask_runs, dask_traces = _run(DaskExecutor(local_workers=2), jobs, tmp_path)
    assert _comparable(dask_runs) == _comparable(runs)
    assert dask_traces == traces


@pytest.mark.parametrize("executor", ["pool", "dask"])
def test_a_run_that_kills_its_worker_is_recorded_as_crashed_and_the_suite_goes_on(tiny, killer, tmp_path, executor):
    push = [s for s in tiny if s.name == "push"]
    jobs = make_jobs(push, ["position", killer, "admittance"], seeds=[0, 1])
    assert jobs[1].controller_class == f"{__name__}:KillerController"
    pool = LocalPool(2) if executor == "pool" else DaskExecutor(local_workers=2)
    writer = ResultsWriter(tmp_path)
    with pool:
        counts = run_suite(jobs, pool, writer)
    statuses = [(r["controller"], r["seed"], r["status"]) for r in writer.runs]
    assert statuses == [
        ("position", 0, "ok"),
        (killer, 0, "crashed"),
        ("admittance", 0, "ok"),
        ("position", 1, "ok"),
        (killer, 1, "crashed"),
        ("admittance", 1, "ok"),
    ]
    crashed = [r for r in writer.runs if r["status"] == "crashed"]
    expected = "SIGKILL" if executor == "pool" else "worker process died"
    assert all(expected in r["error"] and r["trace"] is None for r in crashed)
    assert all(len(r["pushes"]) == 1 and r["pushes"][0]["responded"] is None for r in crashed)
    assert counts.done == 6 and counts.failed == 2
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert [r["status"] for r in summary["runs"]] == [s for _, _, s in statuses]


def test_each_finished_run_is_its_own_record_file(serial_results, tmp_path):
    jobs, (runs, _) = serial_results
    _run(SerialExecutor(), jobs[:3], tmp_path)
    files = sorted((tmp_path / RECORDS_DIR).iterdir())
    assert [p.name for p in files] == sorted(f"{j.scenario_name}__{j.controller}__seed{j.seed}.json" for j in jobs[:3])
    by_name = {p.name: json.loads(p.read_text()) for p in files}
    assert _comparable([by_name["push__position__seed0.json"]]) == _comparable([runs[0]])
    assert not list(tmp_path.rglob("*.tmp"))


def test_keys_tell_runs_apart_and_resume_takes_only_matching_records(tiny, tmp_path):
    push = next(s for s in tiny if s.name == "push")
    base = run_key(push, "admittance", 0)
    assert run_key(push, "admittance", 0) == base
    assert run_key(push, "admittance", 1) != base
    assert run_key(push, "position", 0) != base
    assert run_key(push, "admittance", 0, {"admittance": {"deadband_nm": 2.0}}) != base
    assert run_key(push, "admittance", 0, {"skin": {"combine": True}}) == base  # another controller's options
    (job,) = make_jobs([push], ["admittance"], seeds=[0])
    writer = ResultsWriter(tmp_path)
    with SerialExecutor() as serial:
        run_suite([job], serial, writer)
    again = ResultsWriter(tmp_path)
    assert again.completed("push", "admittance", 0, job.key)["key"] == job.key
    assert again.completed("push", "admittance", 0, "another-key") is None
    (tmp_path / writer.runs[0]["trace"]).unlink()  # a record whose trace is gone is not complete
    assert again.completed("push", "admittance", 0, job.key) is None


def test_parse_seeds():
    assert _parse_seeds("0:10") == list(range(10))
    assert _parse_seeds("3") == [3]
    assert _parse_seeds("0:3,7,10:12") == [0, 1, 2, 7, 10, 11]
    for bad in ("5:5", "a", "1:x", "-1", "2,2", "0:3,1"):
        with pytest.raises(_UsageError):
            _parse_seeds(bad)


def test_run_with_seeds_repeats_every_run_and_writes_one_record_each(tiny, tmp_path, capsys):
    scenario = next(s for s in tiny if s.name == "push")
    out = tmp_path / "out"
    code = main(["run", str(scenario.path), "--controllers", "admittance", "--seeds", "0:3", "--out", str(out)])
    assert code == 0
    table = capsys.readouterr().out
    assert all(f"push seed{s}" in table for s in range(3))
    summary = json.loads((out / "summary.json").read_text())
    assert [r["seed"] for r in summary["runs"]] == [0, 1, 2]
    assert [r["trace"] for r in summary["runs"]] == [f"traces/push__admittance__seed{s}.csv" for s in range(3)]
    assert len({r["key"] for r in summary["runs"]}) == 3 and summary["code_version"].startswith("0.")
    assert sorted(p.name for p in (out / RECORDS_DIR).iterdir()) == [
        f"push__admittance__seed{s}.json" for s in range(3)
    ]
    assert main(["run", str(scenario.path), "--seeds", "2:1"]) == 2
    assert main(["run", str(scenario.path), "--seed", "1", "--resume"]) == 2  # --resume needs --out


def test_the_command_reports_a_run_that_killed_its_worker_and_exits_1(tiny, killer, tmp_path, capsys):
    push = next(s for s in tiny if s.name == "push")
    args = ["run", str(push.path), "--controllers", f"position,{killer},admittance", "--workers", "2"]
    assert main([*args, "--out", str(tmp_path)]) == 1
    captured = capsys.readouterr()
    assert f"push / {killer}: crashed: the worker process was killed by SIGKILL" in captured.err
    table = captured.out.splitlines()
    assert killer in table[0] and table[3].split()[:3] == ["push", "0", "0.38/270"]  # the comparison still prints
    statuses = [r["status"] for r in json.loads((tmp_path / "summary.json").read_text())["runs"]]
    assert statuses == ["ok", "crashed", "ok"]


@pytest.mark.parametrize("flag", [["--dask-local", "2"], ["--scheduler", "tcp://127.0.0.1:1"]])
def test_without_the_dask_extra_the_dask_flags_exit_2_with_the_install_command(flag, tmp_path, monkeypatch, capsys):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "distributed" else real(name, *a))
    out = tmp_path / "out"
    scenario = Path(__file__).resolve().parents[1] / "scenarios" / "idle.yaml"
    assert main(["run", str(scenario), *flag, "--out", str(out)]) == 2
    assert "runs on Dask, which is not installed: pip install -e '.[dask]'" in capsys.readouterr().err
    assert not out.exists()  # nothing ran
