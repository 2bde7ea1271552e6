"""Jobs: one run as plain, picklable data (the scenario, validated once in the parent and sent whole; controller,
seed, options, key), and what a worker does with one: run it and make its record and trace CSV. Runs are
independent, so where they run changes nothing (bench.execution.local, bench.execution.dask)."""

from __future__ import annotations

import dataclasses
import importlib
import traceback
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from bench import controllers
from bench.episode.run import EpisodeResult, run_episode
from bench.results.keys import run_key
from bench.results.schema import CRASHED, TRACES_DIR, trace_filename
from bench.scoring.record import run_record
from bench.spec.kinds import DEFAULT_KIND
from bench.spec.labels import choices
from bench.spec.scenario import LoadedScenario, effective_overrides, load_scenario, load_scenario_text

OnDone = Callable[["RunOutcome"], None]


@dataclass(frozen=True, eq=False)
class RunJob:
    """One run to execute: everything a worker needs, as plain (picklable) data."""

    index: int  # place in the suite: the summary's order
    scenario_name: str
    scenario_file: str  # the scenario's file: what the record names, and what is loaded if there is no scenario
    scenario_text: str | None  # an expanded sweep scenario's YAML, loaded if there is no scenario
    controller: str  # its label as written: a registered name, or NAME[param=value,...] (bench.spec.labels)
    seed: int
    key: str
    options: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    controller_class: str | None = None  # "module:Class", registered by a worker that does not know the controller
    gui: bool = False
    controller_name: str = ""  # the registered name ("": the label is the name)
    label_overrides: Mapping[str, Any] = field(default_factory=dict)  # the label's, applied last
    kind: str = DEFAULT_KIND  # the scenario's kind, for the record of a run whose scenario cannot be reloaded
    variant: str | None = None  # the claims variant it runs under (bench.claims), None for an ordinary run
    # The validated scenario itself (it pickles): a worker runs it as the parent checked it, without parsing its
    # YAML again. None: loaded from scenario_text or scenario_file where it runs.
    scenario: LoadedScenario | None = None

    @property
    def name(self) -> str:
        return self.controller_name or self.controller

    def run_options(self) -> dict[str, dict[str, Any]]:
        """The options with the label's overrides over its controller's (the label wins)."""
        merged = {name: dict(values) for name, values in self.options.items()}
        merged[self.name] = {**merged.get(self.name, {}), **dict(self.label_overrides)}
        return merged

    @property
    def label(self) -> str:
        return f"{self.scenario_name} / {self.controller} / seed {self.seed}"


@dataclass(frozen=True)
class RunOutcome:
    """A finished run: its summary record (with its key) and its trace as CSV text (None if it has none)."""

    index: int
    record: dict[str, Any]
    trace_csv: str | None


def make_jobs(
    scenarios: Sequence[LoadedScenario],
    controller_labels: Sequence[str],
    *,
    seeds: Sequence[int | None] = (None,),
    options: Mapping[str, Mapping[str, Any]] | None = None,
    texts: Mapping[str, str] | None = None,
    gui: bool = False,
    variant: str | None = None,
    first_index: int = 0,
) -> list[RunJob]:
    """Every scenario with every seed (None: the scenario's own) and every controller label, in that order.

    texts: scenario name -> YAML text, for scenarios that exist only in memory (expanded sweep runs).
    """
    options = {name: dict(values) for name, values in (options or {}).items()}
    jobs = []
    for scenario in scenarios:
        for seed_override in seeds:
            seed = scenario.spec.seed if seed_override is None else seed_override
            for choice in choices(list(controller_labels)):
                cls = controllers.get(choice.name)
                builtin = cls.__module__.startswith("bench.")
                job = RunJob(
                    index=first_index + len(jobs),
                    scenario_name=scenario.name,
                    scenario_file=str(scenario.path),
                    scenario_text=(texts or {}).get(scenario.name),
                    controller=choice.label,
                    seed=seed,
                    key="",
                    options=options,
                    controller_class=None if builtin else f"{cls.__module__}:{cls.__qualname__}",
                    gui=gui,
                    controller_name=choice.name,
                    label_overrides=choice.overrides,
                    kind=scenario.kind,
                    variant=variant,
                    scenario=scenario,
                )
                key = run_key(scenario, choice.name, seed, job.run_options(), label=choice.label, variant=variant)
                jobs.append(dataclasses.replace(job, key=key))
    return jobs


def load_job_scenario(job: RunJob) -> LoadedScenario:
    """The job's scenario: the one validated in the parent, else loaded where it runs (from its text if it has
    one, else its file)."""
    if job.scenario is not None:
        return job.scenario
    if job.scenario_text is None:
        return load_scenario(Path(job.scenario_file), params_for=controllers.params_for)
    return load_scenario_text(job.scenario_text, Path(job.scenario_file), params_for=controllers.params_for)


def execute(job: RunJob) -> RunOutcome:
    """Run one job and make its record and trace CSV; never raises for a bad run (a bench bug: crashed)."""
    try:
        if job.controller_class is not None and job.name not in controllers.names():
            controllers.register(_import_class(job.controller_class))  # one registered at run time in the parent
        scenario = load_job_scenario(job)
        options = job.run_options()
        result = run_episode(scenario, job.name, seed=job.seed, gui=job.gui, options=options)
        trace = trace_filename(scenario.name, job.controller, job.seed, job.variant)
        trace_file = None if result.trace is None else f"{TRACES_DIR}/{trace}"
        overrides = effective_overrides(scenario, job.name, options)
        record = run_record(
            result, scenario, trace_file, label=job.controller, overrides=overrides, variant=job.variant
        )
        record = {**record, "key": job.key}
        return RunOutcome(job.index, record, None if result.trace is None else result.trace.to_csv_text())
    except Exception as exc:
        return crashed_outcome(job, "".join(traceback.format_exception_only(exc)).strip())


def _import_class(spec: str) -> type:
    module, _, qualname = spec.partition(":")
    found: Any = importlib.import_module(module)
    for part in qualname.split("."):
        found = getattr(found, part)
    return found


def crashed_outcome(job: RunJob, error: str) -> RunOutcome:
    """The record of a run that did not finish (its worker died, or the bench failed around it)."""
    result = EpisodeResult(job.scenario_name, job.name, job.seed, CRASHED, error, None, 0.0, 0.0)
    try:
        scenario = load_job_scenario(job)
        overrides = effective_overrides(scenario, job.name, job.run_options())
        record = run_record(result, scenario, None, label=job.controller, overrides=overrides, variant=job.variant)
    except Exception:  # the scenario itself cannot be loaded here: the identity alone, its kind from the job
        record = {
            "scenario": job.scenario_name,
            "scenario_file": job.scenario_file,
            "kind": job.kind,
            "controller": job.controller,
            "controller_name": job.name,
            "overrides": job.run_options().get(job.name, {}),
            "variant": job.variant,
            "seed": job.seed,
            "status": CRASHED,
            "error": error,
            "wall_time_s": 0.0,
            "sim_time_s": 0.0,
            "real_time_factor": None,
            "trace": None,
            "pushes": [],
        }
    return RunOutcome(job.index, {**record, "key": job.key}, None)


class Executor(Protocol):
    """Runs jobs and calls on_done(outcome) in this process once per job, as each finishes."""

    description: str

    def start(self) -> None: ...

    def run(self, jobs: Sequence[RunJob], on_done: OnDone) -> None: ...

    def close(self) -> None: ...
