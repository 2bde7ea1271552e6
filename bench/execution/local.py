"""Running jobs here: in this process one after another (SerialExecutor), or in a pool of spawned worker
processes (LocalPool). A run that kills its worker process (PyBullet can segfault) comes back as a `crashed`
record; the worker is replaced and the suite goes on."""

from __future__ import annotations

import os
import signal
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from bench.execution.jobs import OnDone, RunJob, RunOutcome, crashed_outcome, execute
from bench.util.stdio import import_pybullet_quietly, stdout_to_stderr
from bench.util.threads import single_threaded_numerics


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
    import_pybullet_quietly()  # its banner would break into the parent's progress bar once per worker
    with stdout_to_stderr():  # nothing of a worker's may reach the parent's stdout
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
