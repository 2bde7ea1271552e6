"""The suite facade, one way in for the CLI and the pytest plugin: load scenarios and sweeps with every check,
make the executor, prepare what runs share, run jobs into a results directory, and time a single episode.

A run's way: make_jobs -> an executor runs `execute(job)` (episode -> scoring -> record) -> `run_suite` hands
each outcome to the results writer, which writes its trace and record atomically, as it finishes.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bench import controllers
from bench.controllers.base import Controller
from bench.episode.run import EpisodeResult, build_controller, simulate
from bench.execution.dask import DaskExecutor
from bench.execution.jobs import Executor, RunJob, RunOutcome
from bench.execution.local import LocalPool, SerialExecutor
from bench.execution.prepare import prepare_for
from bench.results.schema import BAD_STATUSES
from bench.spec import scenario as spec_scenario
from bench.spec import sweep as spec_sweep
from bench.spec.scenario import LoadedScenario


def load_scenarios(paths: list[Path]) -> list[LoadedScenario]:
    """Every scenario under paths, validated with the controller overrides checked (InputError lists all)."""
    return spec_scenario.load_scenarios(paths, params_for=controllers.params_for)


def load_scenario(path: Path) -> LoadedScenario:
    """One scenario file, validated with the controller overrides checked."""
    return spec_scenario.load_scenario(path, params_for=controllers.params_for)


def load_sweep(path: Path) -> spec_sweep.Sweep:
    """A sweep file, expanded and validated with its controllers and overrides checked."""
    return spec_sweep.load_sweep(path, params_for=controllers.params_for)


@dataclass
class SuiteCounts:
    total: int
    resumed: int = 0
    done: int = 0
    failed: int = 0

    @property
    def remaining(self) -> int:
        return self.total - self.resumed - self.done


def run_suite(
    jobs: Sequence[RunJob],
    executor: Executor,
    writer,
    *,
    resume: bool = False,
    on_record: Callable[[dict[str, Any], SuiteCounts], None] | None = None,
) -> SuiteCounts:
    """Run the jobs (with --resume, not those already complete in the writer's directory with the same key),
    writing each finished run as it comes; summary.json is rebuilt at the end, also on an interrupt."""
    counts = SuiteCounts(total=len(jobs))
    todo = []
    for job in jobs:
        record = writer.completed(job.scenario_name, job.controller, job.seed, job.key, job.variant) if resume else None
        if record is None:
            todo.append(job)
            continue
        writer.keep(record, index=job.index)
        counts.resumed += 1
        counts.failed += record["status"] in BAD_STATUSES

    def done(outcome: RunOutcome) -> None:
        writer.add_record(outcome.record, outcome.trace_csv, index=outcome.index)
        counts.done += 1
        counts.failed += outcome.record["status"] in BAD_STATUSES
        if on_record is not None:
            on_record(outcome.record, counts)

    try:
        executor.run(todo, done)
    finally:
        writer.write_summary()
    return counts


def make_executor(
    *, serial: bool = False, workers: int | None = None, scheduler: str | None = None, dask_local: int | None = None
) -> SerialExecutor | LocalPool | DaskExecutor:
    """The executor the command line asked for (default: a local pool with a worker per core)."""
    if serial:
        return SerialExecutor()
    if scheduler is not None or dask_local is not None:
        return DaskExecutor(scheduler=scheduler, local_workers=dask_local)
    return LocalPool(workers)


def prepare_episode(
    scenario: LoadedScenario,
    controller: str | type[Controller],
    *,
    seed: int | None = None,
    overrides: Mapping[str, Any] | None = None,
) -> Callable[[], EpisodeResult]:
    """Everything before the episode, done now: shared preparation and the controller built as a run builds it
    (scenario overrides, then these); returns the episode to run (or time). A run the controller does not
    support, or cannot be built for, is no error here either: it comes back skipped or failed."""
    cls = controllers.get(controller) if isinstance(controller, str) else controller
    if not (isinstance(cls, type) and issubclass(cls, Controller)):
        raise TypeError(f"controller must be a registered name or a Controller subclass, not {controller!r}")
    seed = scenario.spec.seed if seed is None else seed
    options = {cls.name: dict(overrides or {})}
    prepare_for(scenario, cls, options)
    built = build_controller(scenario, cls, seed, options)
    if isinstance(built, EpisodeResult):
        return lambda: built
    return lambda: simulate(scenario, built, seed=seed)
