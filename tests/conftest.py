"""Shared fixtures. Figures use the Agg backend and are closed after each test."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"


def exit_code(argv: list[str]) -> int:
    """What `touchbench ARGV` exits with, in this process (main's code, or the SystemExit a bad input raises): the
    verdicts of a command without a process's start-up (tests/test_cli.py's invalid-input test keeps one real
    process's exit code)."""
    from bench.cli import main

    try:
        return main(argv)
    except SystemExit as exc:
        return exc.code


SUITE_SEEDS = (0, 1)  # the pinned baseline's (scripts/regenerate_baseline.py)


@pytest.fixture(scope="session", autouse=True)
def _skin_models():
    """The `skin` controller loads a trained model and never trains it: prepare the two the tests read (the default
    skin's and the `ideal` skin's, bench.testing.contract) once, as a run would. Under pytest-xdist the second
    worker takes them in the opposite order, so that on a fresh checkout the two train side by side (each worker
    then finds the other's in the cache, or waits on its lock) instead of one after the other."""
    import os

    from bench.execution.prepare import prepare_skin_model
    from bench.spec.sensors import DEFAULT_SKIN_PROFILE, IDEAL_SKIN_PROFILE

    profiles = [DEFAULT_SKIN_PROFILE, IDEAL_SKIN_PROFILE]
    if os.environ.get("PYTEST_XDIST_WORKER", "gw0") != "gw0":
        profiles.reverse()
    for profile in profiles:
        prepare_skin_model(profile)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


@pytest.fixture
def write_scenario(tmp_path):
    """Write a scenario file into a fresh directory and return its path."""

    def write(text: str, name: str = "scenario.yaml") -> Path:
        path = tmp_path / name
        path.write_text(text, encoding="utf-8")
        return path

    return write


@pytest.fixture(scope="session")
def shipped_suite(tmp_path_factory) -> tuple[subprocess.CompletedProcess, Path]:
    """README's main job once for the whole session, at the pinned baseline's seeds: `touchbench run scenarios
    --seeds 0:2` in its own process (stdout, stderr and exit code kept), and its results directory. The results
    contract, stdout and the pinned baseline are all checked on this one run (it is the slowest thing the tests
    do)."""
    out = tmp_path_factory.mktemp("shipped") / "suite"
    seeds = f"{SUITE_SEEDS[0]}:{SUITE_SEEDS[-1] + 1}"
    proc = subprocess.run(
        [sys.executable, "-m", "bench", "run", "scenarios", "--seeds", seeds, "--out", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=1800,
    )
    return proc, out


# Fixtures that run suites (seconds each): under pytest-xdist (`-n 2 --dist loadgroup`) every test that uses one
# goes to one worker, so that the fixture runs once, not once per worker (test_compare's `results` ran twice: 7 s).
SHARED_RUN_FIXTURES = ("shipped_suite", "results")


def pytest_collection_modifyitems(config, items):
    """Each test using a SHARED_RUN_FIXTURES fixture joins that fixture's xdist group."""
    for item in items:
        for fixture in SHARED_RUN_FIXTURES:
            if fixture in getattr(item, "fixturenames", ()):
                item.add_marker(pytest.mark.xdist_group(fixture))
                break
