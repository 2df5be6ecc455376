"""Running a sweep's jobs over joblib workers (loky processes here, or a Dask cluster), each
through [`coevo.job.execute`][], the code path of ``coevo run``: the backend changes no number."""

from __future__ import annotations

import contextlib
import io
import os
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from coevo.errors import RunBusy, Stopped, SweepError
from coevo.job import Job
from coevo.job import execute as execute_job
from coevo.results.durable import disk_full
from coevo.results.layout import MANIFEST, lock_path
from coevo.results.lock import holder, locked, wait_free
from coevo.results.state import finish


@dataclass
class Outcome:
    """What a worker returns (small: it crosses process and network boundaries)."""

    path: str
    case: str
    seed: int
    label: str
    ok: bool
    error: str = ""
    computed: bool = False  # False: complete already (another process finished it meanwhile)
    busy: bool = False  # another process holds the folder's lock
    disk_full: bool = False  # the disk is full: the sweep stops


def worker(job: Job, threads: int, quiet: bool, force: bool) -> Outcome:
    """Run one job; never raises for a failing run (the job marks it failed, under its lock).
    ``quiet``: swallow anything printed (it would garble the parent's progress bar)."""
    outcome = Outcome(str(job.path), job.config["case"], job.config["seed"], job.label, ok=False)
    mute = contextlib.ExitStack()
    if quiet:
        sink = io.StringIO()
        mute.enter_context(contextlib.redirect_stdout(sink))
        mute.enter_context(contextlib.redirect_stderr(sink))
    try:
        with mute:
            done = execute_job(job, threads=threads, force=force)
        outcome.ok, outcome.computed = True, done.computed
    except RunBusy as exc:  # another sweep is writing it: leave the folder to that one
        outcome.error, outcome.busy = str(exc), True
    except Exception as exc:
        outcome.error = f"{type(exc).__name__}: {exc}".splitlines()[0]
        outcome.disk_full = disk_full(exc)
    return outcome


@contextlib.contextmanager
def _backend(backend: str, scheduler: str | None, jobs: int) -> Iterator[int]:
    """Configure joblib's backend; yields the n_jobs to pass to Parallel."""
    import joblib

    if backend == "loky":
        with joblib.parallel_config(backend="loky", n_jobs=jobs):
            yield jobs
        return
    client = _client(scheduler, jobs)
    try:
        with joblib.parallel_config(backend="dask", n_jobs=-1):
            yield -1
    finally:
        client.close()
        if client.cluster is not None:  # the local cluster started for this sweep
            client.cluster.close()


def _client(scheduler: str | None, jobs: int = 1):
    """A dask client of ``scheduler``, or else of a new local cluster of ``jobs`` workers."""
    try:
        import dask.distributed as distributed
    except ImportError:
        raise SweepError(
            "--backend dask needs dask.distributed: pip install 'coevo[dask]'"
        ) from None
    if scheduler:
        try:
            return distributed.Client(scheduler, timeout="10s")
        except Exception as exc:  # OSError, TimeoutError, ValueError for a malformed address ...
            reason = " ".join(str(exc).split()) or type(exc).__name__
            raise SweepError(f"cannot reach the dask scheduler {scheduler}: {reason}") from None
    try:
        cluster = distributed.LocalCluster(
            n_workers=jobs, threads_per_worker=1, processes=True, dashboard_address=None
        )
        return distributed.Client(cluster)
    except Exception as exc:
        raise SweepError(f"cannot start a local dask cluster: {exc}") from None


def check_scheduler(scheduler: str) -> None:
    """Raise SweepError unless the dask scheduler answers (before any work or output)."""
    _client(scheduler).close()


def execute(
    jobs: Sequence[Job],
    *,
    n_jobs: int,
    backend: str = "loky",
    scheduler: str | None = None,
    threads: int | None = None,
    force: bool = False,
    on_outcome: Callable[[Outcome], None] | None = None,
    on_wait: Callable[[int], None] | None = None,
    announce: Callable[[str], None] | None = None,
) -> list[Outcome]:
    """Run ``jobs`` over joblib workers, calling ``on_outcome`` as each one finishes; runs another
    process writes are waited for and sent again (``on_wait(n)``), a full disk stops the sweep
    (Stopped) (docs/commands.md). Kernels are compiled here first (``announce(line)``)."""
    if jobs and not scheduler:  # a first use compiles here, once: the workers load the cache
        from coevo import kernel, tasks
        from coevo.lifetime import prepare

        for task in (tasks.get(name) for name in sorted({job.task for job in jobs})):
            if not kernel.is_compiled(task):
                prepare(task, announce)
    # numba threads a worker (unless given): workers x threads <= cores; 1 on a dask cluster
    per_worker = threads or (1 if scheduler else max(1, (os.cpu_count() or 1) // max(1, n_jobs)))
    pending, by_path = list(jobs), {str(j.path): j for j in jobs}
    outcomes: list[Outcome] = []
    try:
        with _backend(backend, scheduler, n_jobs) as n:
            while pending:
                busy = []
                with contextlib.closing(_stream(pending, n, backend, per_worker, force)) as stream:
                    for outcome in stream:
                        if outcome.busy and holder(Path(outcome.path)) != os.getpid():
                            busy.append(outcome)
                            continue
                        outcomes.append(outcome)
                        if on_outcome is not None:
                            on_outcome(outcome)
                        if outcome.disk_full:
                            raise Stopped(
                                f"the disk is full ({outcome.error}); the sweep stopped, complete "
                                "runs are kept: free some space and run the same command to resume"
                            )
                if busy and on_wait is not None:
                    on_wait(len(busy))
                for outcome in busy:
                    wait_free(Path(outcome.path))
                pending, force = [by_path[o.path] for o in busy], False
    except KeyboardInterrupt:
        settle(jobs)
        raise
    return outcomes


def settle(jobs: Sequence[Job], timeout: float = 10.0) -> None:
    """After an interruption: wait (up to ``timeout`` seconds in all) for the runs in flight to
    stop and drop their locks, and name the tables of a run swapped in by a worker stopped inside
    [`coevo.results.state.publish`][], so that every folder holding a manifest is complete."""
    deadline = time.monotonic() + timeout
    for job in jobs:
        if not lock_path(job.path).exists():
            continue  # never started
        try:
            with locked(job.path, wait=max(0.0, deadline - time.monotonic())):
                if (job.path / MANIFEST).exists():
                    finish(job.path)
        except RunBusy:  # another coevo process is writing it: its own business
            pass


def _stream(jobs: Sequence[Job], n: int, backend: str, threads: int, force: bool):
    """The outcomes of ``jobs`` as they finish: in this process for one loky job, else workers."""
    from joblib import Parallel, delayed

    if n == 1 and backend == "loky":  # in-process: same code path, no worker to start
        return (worker(j, threads, False, force) for j in jobs)
    tasks = (delayed(worker)(j, threads, True, force) for j in jobs)
    return Parallel(n_jobs=n, return_as="generator_unordered", batch_size=1)(tasks)
