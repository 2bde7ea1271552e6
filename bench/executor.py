"""Where runs execute: in this process, in a pool of spawned worker processes, or on a Dask cluster.

A job is plain data (the scenario's file or, for an expanded sweep run, its YAML text; controller, seed,
options, key). The worker loads and runs it and sends back the run's record and trace CSV; the parent
writes them (`run_suite`). Runs are independent and results are kept in job order, so they depend neither
on the number of workers nor on the order runs finish in. A run that kills its worker process (PyBullet
can segfault) comes back as a `crashed` record; the worker is replaced and the suite goes on.
"""

from __future__ import annotations

import dataclasses
import importlib
import os
import signal
import sys
import tempfile
import traceback
from collections import deque
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from bench.scenario import LoadedScenario

OnDone = Callable[["RunOutcome"], None]


@dataclass(frozen=True, eq=False)
class RunJob:
    """One run to execute: everything a worker needs, as plain (picklable) data."""

    index: int  # place in the suite: the summary's order
    scenario_name: str
    scenario_file: str  # the scenario's file: what the record names, and what is loaded if there is no text
    scenario_text: str | None  # an expanded sweep scenario's YAML, loaded by the worker (no shared files needed)
    controller: str
    seed: int
    key: str
    options: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    controller_class: str | None = None  # "module:Class", registered by a worker that does not know the controller
    gui: bool = False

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
    controller_names: Sequence[str],
    *,
    seeds: Sequence[int | None] = (None,),
    options: Mapping[str, Mapping[str, Any]] | None = None,
    texts: Mapping[str, str] | None = None,
    gui: bool = False,
) -> list[RunJob]:
    """Every scenario with every seed (None: the scenario's own) and every controller, in that order.

    texts: scenario name -> YAML text, for scenarios that exist only in memory (expanded sweep runs).
    """
    from bench import controllers
    from bench.results import run_key

    options = {name: dict(values) for name, values in (options or {}).items()}
    jobs = []
    for scenario in scenarios:
        for seed_override in seeds:
            seed = scenario.spec.seed if seed_override is None else seed_override
            for name in controller_names:
                cls = controllers.get(name)
                builtin = cls.__module__.startswith("bench.")
                jobs.append(
                    RunJob(
                        index=len(jobs),
                        scenario_name=scenario.name,
                        scenario_file=str(scenario.path),
                        scenario_text=(texts or {}).get(scenario.name),
                        controller=name,
                        seed=seed,
                        key=run_key(scenario, name, seed, options),
                        options=options,
                        controller_class=None if builtin else f"{cls.__module__}:{cls.__qualname__}",
                        gui=gui,
                    )
                )
    return jobs


# --- One run (in a worker, or here) --------------------------------------------------------------------


def load_job_scenario(job: RunJob) -> LoadedScenario:
    """The job's scenario, validated again where it runs (from its text if it has one)."""
    from bench.scenario import load_scenario

    if job.scenario_text is None:
        return load_scenario(Path(job.scenario_file))
    with tempfile.TemporaryDirectory(prefix="touchbench-") as tmp:
        path = Path(tmp) / f"{job.scenario_name}.yaml"
        path.write_text(job.scenario_text, encoding="utf-8")
        loaded = load_scenario(path)
    return dataclasses.replace(loaded, path=Path(job.scenario_file))


def execute(job: RunJob) -> RunOutcome:
    """Run one job and make its record and trace CSV; never raises for a bad run (a bench bug: crashed)."""
    from bench import controllers
    from bench.results import run_record, trace_filename
    from bench.runner import run_episode

    try:
        if job.controller_class is not None and job.controller not in controllers.names():
            controllers.register(_import_class(job.controller_class))  # one registered at run time in the parent
        scenario = load_job_scenario(job)
        result = run_episode(scenario, job.controller, seed=job.seed, gui=job.gui, options=job.options)
        trace_file = (
            None if result.trace is None else f"traces/{trace_filename(scenario.name, job.controller, job.seed)}"
        )
        record = {**run_record(result, scenario, trace_file), "key": job.key}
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
    from bench.results import run_record
    from bench.runner import EpisodeResult

    result = EpisodeResult(job.scenario_name, job.controller, job.seed, "crashed", error, None, 0.0, 0.0)
    try:
        record = run_record(result, load_job_scenario(job), None)
    except Exception:  # the scenario itself cannot be loaded here: the identity alone
        record = {
            "scenario": job.scenario_name,
            "scenario_file": job.scenario_file,
            "controller": job.controller,
            "seed": job.seed,
            "status": "crashed",
            "error": error,
            "wall_time_s": 0.0,
            "sim_time_s": 0.0,
            "real_time_factor": None,
            "trace": None,
            "pushes": [],
        }
    return RunOutcome(job.index, {**record, "key": job.key}, None)


def _stdout_to_stderr() -> None:
    """In a worker process: nothing may reach the parent's stdout (pybullet prints on fd 1), and pybullet's
    banner ("pybullet build time", on fd 2 at import) does not break into the progress bar once per worker."""
    sys.stdout.flush()
    os.dup2(2, 1)
    saved, devnull = os.dup(2), os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        import pybullet  # noqa: F401
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)


# --- Executors -----------------------------------------------------------------------------------------


class Executor(Protocol):
    """Runs jobs and calls on_done(outcome) in this process once per job, as each finishes."""

    description: str

    def start(self) -> None: ...

    def run(self, jobs: Sequence[RunJob], on_done: OnDone) -> None: ...

    def close(self) -> None: ...


class SerialExecutor:
    """In this process, one run after another: no isolation (a segfault ends the suite), for --gui and debugging."""

    description = "serial (in this process)"

    def start(self) -> None:
        pass

    def run(self, jobs: Sequence[RunJob], on_done: OnDone) -> None:
        for job in jobs:
            on_done(execute(job))

    def close(self) -> None:
        pass

    def __enter__(self) -> SerialExecutor:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _worker_loop(conn) -> None:
    """A pool worker: receive a job, send its outcome, until told to stop (None) or the pipe closes."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    _stdout_to_stderr()
    while True:
        try:
            job = conn.recv()
        except (EOFError, OSError):
            return
        if job is None:
            return
        conn.send(execute(job))


@dataclass(eq=False)
class _Worker:
    process: Any
    conn: Any
    job: RunJob | None = None


# One run is one thread's work; BLAS/OpenMP pools in each worker only fight over the cores (measured here: two
# concurrent runs each 18% slower with OpenBLAS's default threads, not slower at all with one).
NUMERIC_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def single_threaded_numerics() -> None:
    """Make worker processes started from now on use one BLAS/OpenMP thread each (unless the user set these
    variables): spawned workers inherit the environment and read it when numpy loads."""
    for name in NUMERIC_THREAD_VARIABLES:
        os.environ.setdefault(name, "1")


class LocalPool:
    """A pool of worker processes (spawn start method: PyBullet state must not be forked), each reused across
    runs; a worker that dies takes only its own run with it (recorded as crashed) and is replaced."""

    def __init__(self, workers: int | None = None):
        self.workers = max(1, workers or os.cpu_count() or 1)
        self.description = f"local pool of {self.workers} worker process{'es' if self.workers > 1 else ''}"
        self._pool: list[_Worker] = []
        import multiprocessing

        self._context = multiprocessing.get_context("spawn")

    def _start_worker(self) -> _Worker:
        single_threaded_numerics()
        parent, child = self._context.Pipe(duplex=True)
        process = self._context.Process(target=_worker_loop, args=(child,), name="touchbench-worker", daemon=True)
        process.start()
        child.close()
        return _Worker(process, parent)

    def run(self, jobs: Sequence[RunJob], on_done: OnDone) -> None:
        from multiprocessing.connection import wait

        pending = deque(jobs)
        while len(self._pool) < min(self.workers, len(pending)):
            self._pool.append(self._start_worker())
        while pending or any(w.job is not None for w in self._pool):
            self._dispatch_all(pending)
            busy = [w for w in self._pool if w.job is not None]
            ready = set(wait([w.conn for w in busy] + [w.process.sentinel for w in busy]))
            finished = []
            for worker in busy:
                if worker.conn not in ready and worker.process.sentinel not in ready:
                    continue
                job, outcome = worker.job, self._receive(worker)
                worker.job = None
                if outcome is None:
                    outcome = crashed_outcome(job, self._death_reason(worker))
                    self._replace(worker)
                finished.append(outcome)
            self._dispatch_all(pending)  # the next runs start before this process writes the finished ones
            for outcome in finished:
                on_done(outcome)

    def _dispatch_all(self, pending: deque[RunJob]) -> None:
        for worker in self._pool:
            if worker.job is None and pending:
                self._dispatch(worker, pending)

    def _dispatch(self, worker: _Worker, pending: deque[RunJob]) -> None:
        job = pending.popleft()
        try:
            worker.conn.send(job)
        except (BrokenPipeError, EOFError, OSError):  # it died while idle: a new one takes the job
            self._replace(worker)
            worker.conn.send(job)
        worker.job = job

    @staticmethod
    def _receive(worker: _Worker) -> RunOutcome | None:
        try:
            return worker.conn.recv() if worker.conn.poll() else None
        except Exception:  # EOF from a dead worker, or a message torn by its death
            return None

    @staticmethod
    def _death_reason(worker: _Worker) -> str:
        worker.process.join(timeout=5)
        code = worker.process.exitcode
        if code is None:
            return "the worker process stopped answering while running this run"
        if code < 0:
            try:
                name = signal.Signals(-code).name
            except ValueError:
                name = f"signal {-code}"
            hint = " (a crash in native code, e.g. PyBullet)" if -code in (signal.SIGSEGV, signal.SIGABRT) else ""
            return f"the worker process was killed by {name}{hint} while running this run"
        return f"the worker process exited with code {code} while running this run"

    def _replace(self, worker: _Worker) -> None:
        self._stop(worker)
        fresh = self._start_worker()
        worker.process, worker.conn = fresh.process, fresh.conn

    @staticmethod
    def _stop(worker: _Worker, graceful: bool = False) -> None:
        if graceful and worker.process.is_alive():
            try:
                worker.conn.send(None)
                worker.process.join(timeout=5)
            except (BrokenPipeError, EOFError, OSError):
                pass
        if worker.process.is_alive():
            worker.process.kill()
        worker.process.join(timeout=5)
        worker.conn.close()

    def close(self) -> None:
        """Stop the workers: idle ones are asked to finish, busy ones (an interrupt) are killed."""
        for worker in self._pool:
            self._stop(worker, graceful=worker.job is None)
        self._pool = []

    def start(self) -> None:
        """Workers start with the first run() (as many as it has jobs, at most `workers`)."""

    def __enter__(self) -> LocalPool:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


_WORKER_STDOUT_MOVED = False


def _dask_execute(job: RunJob) -> RunOutcome:
    """`execute` on a Dask worker, whose stdout is first pointed at its stderr."""
    global _WORKER_STDOUT_MOVED
    if not _WORKER_STDOUT_MOVED:
        _stdout_to_stderr()
        _WORKER_STDOUT_MOVED = True
    return execute(job)


class DaskExecutor:
    """Dask distributed: an existing cluster (`scheduler`, tcp://HOST:PORT) or an embedded LocalCluster of
    `local_workers` single-threaded worker processes on the loopback interface.

    At most as many runs are in flight as the cluster has threads, and each result is released as soon as
    it is read, so a dying worker takes only its own run. On the embedded cluster a run whose worker dies
    is not retried (allowed-failures 0: a segfault repeats); on an existing cluster its scheduler's
    `allowed-failures` applies. Either way it ends as `crashed` and the suite goes on.
    """

    def __init__(self, scheduler: str | None = None, local_workers: int | None = None):
        if (scheduler is None) == (local_workers is None):
            raise ValueError("give exactly one of scheduler and local_workers")
        self.scheduler, self.local_workers = scheduler, local_workers
        self.description = (
            f"Dask cluster at {scheduler}" if scheduler else f"Dask LocalCluster of {local_workers} worker(s)"
        )
        self._cluster = None
        self._client = None

    def start(self) -> None:
        """Connect to the cluster (or start the embedded one)."""
        self._connect()

    def _connect(self):
        if self._client is not None:
            return self._client
        import dask
        from distributed import Client, LocalCluster

        if self.scheduler is not None:
            self._client = Client(self.scheduler, timeout="20s")
            return self._client
        config = {"distributed.scheduler.allowed-failures": 0, "distributed.scheduler.worker-saturation": 1.0}
        single_threaded_numerics()
        with dask.config.set(config):
            self._cluster = LocalCluster(
                n_workers=self.local_workers,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=None,
            )
            self._client = Client(self._cluster)
        return self._client

    def run(self, jobs: Sequence[RunJob], on_done: OnDone) -> None:
        from distributed import as_completed

        client = self._connect()
        limit = max(1, sum(client.nthreads().values()))
        queue = iter(jobs)
        running: dict[Any, RunJob] = {}
        completed = as_completed()

        def submit(batch: Iterable[RunJob]) -> None:
            for job in batch:
                future = client.submit(_dask_execute, job, key=f"touchbench-run-{job.index}-{job.key}", pure=False)
                running[future] = job
                completed.add(future)

        submit(_take(queue, limit))
        for future in completed:
            job = running.pop(future)
            try:
                outcome = future.result()
            except Exception as exc:  # KilledWorker (the worker died running it), or a lost worker or cluster
                outcome = crashed_outcome(job, _dask_failure(exc))
            future.release()
            on_done(outcome)
            submit(_take(queue, 1))

    def close(self) -> None:
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        self._client = self._cluster = None

    def __enter__(self) -> DaskExecutor:
        self.start()
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _take(items, n: int) -> list:
    out = []
    for _ in range(n):
        item = next(items, None)
        if item is None:
            break
        out.append(item)
    return out


def _dask_failure(exc: BaseException) -> str:
    from distributed import KilledWorker

    if isinstance(exc, KilledWorker):
        return "the Dask worker process died while running this run (killed, or a crash in native code)"
    return f"the run did not come back from Dask: {type(exc).__name__}: {exc}"


def make_executor(
    *, serial: bool = False, workers: int | None = None, scheduler: str | None = None, dask_local: int | None = None
) -> SerialExecutor | LocalPool | DaskExecutor:
    """The executor the command line asked for (default: a local pool with a worker per core)."""
    if serial:
        return SerialExecutor()
    if scheduler is not None or dask_local is not None:
        return DaskExecutor(scheduler=scheduler, local_workers=dask_local)
    return LocalPool(workers)


# --- Shared preparation --------------------------------------------------------------------------------


def prepare_shared(jobs: Sequence[RunJob], scenarios: Mapping[str, LoadedScenario]) -> list[str]:
    """Build, once and here, what runs share through the cache (bench.cache.cache_dir()): the EIT skin's
    precomputation for each robot a skin-sensing run uses and the default skin model, so that workers only
    read them. Returns what was prepared, for the log."""
    from bench import controllers
    from bench.cache import cache_dir

    prepared: list[str] = []
    seen: set[tuple[str, str]] = set()
    for job in jobs:
        scenario = scenarios[job.scenario_name]
        if (job.controller, scenario.robot.name) in seen:
            continue
        seen.add((job.controller, scenario.robot.name))
        try:
            cls = controllers.get(job.controller)
        except KeyError:
            continue
        if cls.unsupported_reason(scenario.robot, scenario.kind) is not None:
            continue
        if "eit_skin" in cls.observations:
            from bench.sensors.eit_skin import skin_model_for

            skin_model_for(scenario.robot)
            prepared.append(f"EIT skin precomputation for {scenario.robot.name}")
        overrides = {**scenario.spec.controllers.get(job.controller, {}), **job.options.get(job.controller, {})}
        try:
            params = cls.Params.model_validate(overrides)
        except Exception:  # the run fails on its own, with the reason
            continue
        if "model_path" in type(params).model_fields and params.model_path is None:
            from bench.skin_training import default_model, default_model_path

            if not default_model_path().exists():
                print(f"touchbench: training the default skin model once (cached in {cache_dir()})", file=sys.stderr)
            default_model()
            prepared.append("default skin model")
    return list(dict.fromkeys(prepared))


# --- A suite: executor + results directory ------------------------------------------------------------


@dataclass
class SuiteCounts:
    total: int
    resumed: int = 0
    done: int = 0
    failed: int = 0

    @property
    def remaining(self) -> int:
        return self.total - self.resumed - self.done


BAD_STATUSES = frozenset({"failed", "diverged", "crashed"})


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
        record = writer.completed(job.scenario_name, job.controller, job.seed, job.key) if resume else None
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
