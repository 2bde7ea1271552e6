"""Running jobs on Dask distributed: an existing cluster, or an embedded LocalCluster on the loopback interface."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

from bench.execution.jobs import OnDone, RunJob, RunOutcome, crashed_outcome, execute
from bench.util.stdio import stdout_to_stderr
from bench.util.threads import single_threaded_numerics


def _dask_execute(job: RunJob) -> RunOutcome:
    """`execute` on a Dask worker, its stdout pointed at its stderr meanwhile."""
    with stdout_to_stderr():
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
                dashboard_address=":0",  # a free port: two clusters at once (parallel tests) never clash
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
