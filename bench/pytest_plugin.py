"""pytest plugin: a controller author's tests run touchbench scenarios as pytest-benchmark benchmarks.

Loaded wherever touchbench is installed (entry point `pytest11: touchbench`). The fixture `touchbench_run`
times one episode under pytest-benchmark (one round: the timing sits beside the control metrics) and
stores the run's record, as summary.json holds it, in `benchmark.extra_info["touchbench"]`, so that
`touchbench compare` can read the saved `--benchmark-json` file. Heavy imports wait until a test uses it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest

if TYPE_CHECKING:
    from bench.controllers.base import Controller
    from bench.runner import EpisodeResult
    from bench.scenario import LoadedScenario

EXTRA_INFO_KEY = "touchbench"  # bench/compare.py reads the same key


def _prepare(
    scenario: LoadedScenario, controller: str | type[Controller], seed: int, overrides: Mapping[str, Any] | None
) -> Callable[[], EpisodeResult]:
    """Build the controller as `run_episode` does (scenario overrides, then these), outside the timed part;
    return the episode to time. A run the controller does not support, or cannot be built for, is not an
    error here either: it is recorded as skipped or failed."""
    from bench import controllers
    from bench.controllers.base import Controller
    from bench.runner import EpisodeResult, simulate

    if isinstance(controller, str):
        cls = controllers.get(controller)  # an unknown name is the author's mistake: KeyError lists the names
    elif isinstance(controller, type) and issubclass(controller, Controller):
        cls = controller
    else:
        raise TypeError(f"controller must be a registered name or a Controller subclass, not {controller!r}")
    reason = cls.unsupported_reason(scenario.robot, scenario.kind)
    if reason is not None:
        skipped = EpisodeResult(scenario.name, cls.name, seed, "skipped", reason, None, 0.0, 0.0)
        return lambda: skipped
    merged = {**scenario.spec.controllers.get(cls.name, {}), **(overrides or {})}
    try:
        instance = cls(scenario.robot, cls.Params.model_validate(merged), sensor_profiles=scenario.sensor_profiles)
    except Exception as exc:
        failed = EpisodeResult(
            scenario.name, cls.name, seed, "failed", f"controller {cls.name} could not be built: {exc}", None, 0.0, 0.0
        )
        return lambda: failed
    return lambda: simulate(scenario, instance, seed=seed)


def bench_episode(
    benchmark: Any,
    scenario: str | Path | LoadedScenario,
    controller: str | type[Controller],
    *,
    seed: int | None = None,
    overrides: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Time one episode with `benchmark` (pedantic, 1 round) and return its run record (summary.json's
    form, no trace file), which is also stored in `benchmark.extra_info["touchbench"]`."""
    from bench.results import _json_safe, run_record
    from bench.scenario import LoadedScenario, load_scenario

    loaded = scenario if isinstance(scenario, LoadedScenario) else load_scenario(Path(scenario))
    episode = _prepare(loaded, controller, loaded.spec.seed if seed is None else seed, overrides)
    result = benchmark.pedantic(episode, rounds=1, iterations=1, warmup_rounds=0)
    record = _json_safe(run_record(result, loaded, None))
    benchmark.extra_info[EXTRA_INFO_KEY] = record
    return record


@pytest.fixture
def touchbench_run(benchmark) -> Callable[..., dict[str, Any]]:
    """`touchbench_run(scenario, controller, *, seed=None, overrides=None) -> run record`: run a scenario
    (a YAML path or a LoadedScenario) with a registered controller's name or any Controller subclass, as
    this test's benchmark. Call it once per test (pytest-benchmark times one thing per test)."""

    def run(
        scenario: str | Path | LoadedScenario,
        controller: str | type[Controller],
        *,
        seed: int | None = None,
        overrides: Mapping[str, Any] | None = None,
    ) -> dict[str, Any]:
        return bench_episode(benchmark, scenario, controller, seed=seed, overrides=overrides)

    return run
