"""The `touchbench_run` fixture, as a controller author's own suite sees it (a pytest run in a fresh process,
the plugin found through its pytest11 entry point): timing and metrics in pytest-benchmark's JSON."""

from __future__ import annotations

import json

from bench.cli import main
from bench.episode.run import run_episode
from bench.execution.suite import load_scenario
from bench.scoring.record import run_record

pytest_plugins = ["pytester"]

TINY = """\
name: tiny
duration: 2.0
pushes:
  - {start: 0.3, duration: 1.5, peak: 30.0, location: 0.38, direction: left}
"""

AUTHOR_SUITE = '''
from pathlib import Path

import pytest

from bench.controllers import Command, Controller

SCENARIO = Path(__file__).parent / "tiny.yaml"


class Still(Controller):
    """An author's controller, never registered: holds its first pose."""

    name = "still"
    command_kind = "joint_position"
    observations = frozenset({"joint_state"})

    def reset(self, *, seed):
        self.hold = None

    def step(self, t_s, observation):
        if self.hold is None:
            self.hold = observation.q_rad.copy()
        return Command("joint_position", self.hold)


class Broken(Still):
    name = "broken"

    def step(self, t_s, observation):
        if t_s >= 0.5:
            raise RuntimeError("lost the plot")
        return super().step(t_s, observation)


@pytest.mark.parametrize("controller", ["position", "admittance"])
def test_registered(touchbench_run, controller):
    record = touchbench_run(SCENARIO, controller)
    assert record["status"] == "ok" and record["controller"] == controller


def test_unregistered_class(touchbench_run):
    record = touchbench_run(str(SCENARIO), Still)
    assert record["controller"] == "still" and record["pushes"][0]["responded"] is False


def test_overrides_and_seed(touchbench_run):
    record = touchbench_run(SCENARIO, "admittance", seed=3, overrides={"deadband_nm": 6.0})
    assert record["seed"] == 3 and record["pushes"][0]["responded"]


def test_a_failing_controller_is_recorded(touchbench_run):
    record = touchbench_run(SCENARIO, Broken)
    assert record["status"] == "failed" and "lost the plot" in record["error"]
'''

INI = """\
[pytest]
addopts = -ra --strict-markers -p no:cacheprovider
filterwarnings =
    error
    ignore::DeprecationWarning:filterpy.*
    ignore::DeprecationWarning:pybullet_utils.*
"""


def test_an_authors_suite_saves_metrics_beside_the_timing(pytester, capsys, monkeypatch):
    monkeypatch.delenv("PYTEST_XDIST_WORKER", raising=False)  # the author's run is not one of ours (-n 2)
    pytester.makefile(".yaml", tiny=TINY)
    pytester.makeini(INI)
    pytester.makepyfile(test_author=AUTHOR_SUITE)
    result = pytester.runpytest_subprocess("--benchmark-json=bench.json", timeout=120)
    result.assert_outcomes(passed=5)
    saved = json.loads((pytester.path / "bench.json").read_text())
    by_name = {b["name"]: b for b in saved["benchmarks"]}
    assert set(by_name) == {
        "test_registered[position]",
        "test_registered[admittance]",
        "test_unregistered_class",
        "test_overrides_and_seed",
        "test_a_failing_controller_is_recorded",
    }
    for bench in by_name.values():
        assert bench["stats"]["rounds"] == 1 and bench["stats"]["median"] > 0  # the timing ...
        info = bench["extra_info"]["touchbench"]  # ... beside the metrics and status
        assert {"status", "scenario", "controller", "seed", "pushes"} <= set(info)
        assert info["scenario"] == "tiny" and len(info["pushes"]) == 1

    # The stored metrics are exactly those of the same run made directly through the library.
    scenario = load_scenario(pytester.path / "tiny.yaml")
    direct = run_record(run_episode(scenario, "admittance"), scenario, None)
    stored = by_name["test_registered[admittance]"]["extra_info"]["touchbench"]
    assert stored["pushes"] == direct["pushes"] and stored["status"] == "ok" and stored["pushes"][0]["responded"]
    assert stored["false_motion_deg"] == direct["false_motion_deg"]
    assert by_name["test_registered[position]"]["extra_info"]["touchbench"]["pushes"][0]["responded"] is False
    larger_deadband = by_name["test_overrides_and_seed"]["extra_info"]["touchbench"]["pushes"][0]
    assert larger_deadband["delay_s"] > stored["pushes"][0]["delay_s"]
    failed = by_name["test_a_failing_controller_is_recorded"]["extra_info"]["touchbench"]
    assert failed["status"] == "failed" and failed["controller"] == "broken"

    # `touchbench compare` reads the saved file: against itself it passes ...
    assert main(["compare", str(pytester.path / "bench.json"), str(pytester.path / "bench.json")]) == 0
    # ... and it catches the larger deadband when that becomes the admittance run under test.
    edited = json.loads(json.dumps(saved))
    for bench in edited["benchmarks"]:
        if bench["name"] == "test_registered[admittance]":
            bench["extra_info"]["touchbench"]["pushes"] = [larger_deadband]
    (pytester.path / "slower.json").write_text(json.dumps(edited))
    code = main(["compare", str(pytester.path / "bench.json"), str(pytester.path / "slower.json")])
    out = capsys.readouterr().out
    assert code == 1 and "| tiny | admittance | 0 | 0 | delay_s |" in out
