"""Sweeps: Hydra sweep overrides -> a list of runs -> joblib workers (loky here, dask on a cluster).

- :func:`expand` is pure: the cartesian product of every sweep axis, by Hydra's own override parser
  and basic sweeper. ``seeds=A-B`` / ``seeds=A,B,C`` is sugar for a seed axis, and a sweep with no
  ``case`` runs all four cases (the paper's Fig. 3).
- :func:`plan` composes and validates every run in the parent before any work starts, and gives
  each its folder; two runs never share a folder.
- :func:`execute` sends the runs that are not complete to the workers. A worker gets a plain config
  dict, runs it through :func:`coevo.jobs.execute` (the code path of ``coevo run``), writes its own
  folder and returns a small summary. A run's numbers depend only on its config and seed, so the
  backend and the number of workers change nothing but the time taken.
"""

from __future__ import annotations

import contextlib
import copy
import io
import os
import re
import traceback
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from coevo.config import CASES, compose_many, to_dict
from coevo.jobs import Job, case_defaults, defaults_key, make_job
from coevo.results import override_key as _key

ALL_CASES = "case=" + ",".join(CASES)


class SweepError(ValueError):
    """A sweep that cannot start; the message is one line for the user."""


def _value(override: str) -> str:
    return override.split("=", 1)[1] if "=" in override else ""


def desugar_seeds(overrides: Sequence[str]) -> list[str]:
    """Rewrite ``seeds=A-B`` (inclusive), ``seeds=A,B,C`` or ``seeds=N`` as a ``seed=`` axis."""
    out = []
    given = [o for o in overrides if _key(o) == "seeds"]
    if len(given) > 1:
        raise SweepError("seeds= given more than once")
    if given and any(_key(o) == "seed" for o in overrides):
        raise SweepError("give either seed= or seeds=, not both")
    for o in overrides:
        if _key(o) != "seeds":
            out.append(o)
            continue
        text = _value(o).strip()
        if m := re.fullmatch(r"(\d+)\s*-\s*(\d+)", text):
            lo, hi = int(m[1]), int(m[2])
            if lo > hi:
                raise SweepError(f"seeds={text}: the range A-B needs A <= B")
            out.append(f"seed=range({lo},{hi + 1})")
        elif re.fullmatch(r"\d+(\s*,\s*\d+)*", text):
            out.append(f"seed={text.replace(' ', '')}")
        elif re.fullmatch(r"range\(.*\)", text):
            out.append(f"seed={text}")
        else:
            raise SweepError(
                f"seeds={text} is not understood; use seeds=A-B (inclusive), seeds=A,B,C or "
                "seeds=range(A,B)"
            )
    return out


def expand(overrides: Sequence[str]) -> list[list[str]]:
    """The runs of a sweep: one list of single-value overrides per run, in cartesian order."""
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import HydraException

    overrides = desugar_seeds(overrides)
    if not any(_key(o) == "case" for o in overrides):
        overrides = [ALL_CASES, *overrides]
    try:
        parsed = OverridesParser.create().parse_overrides(list(overrides))
        batches = BasicSweeper.split_arguments(parsed, max_batch_size=None)
    except (HydraException, ValueError, TypeError) as exc:  # e.g. range(0,3,0)
        raise SweepError(" ".join(str(exc).split()) or type(exc).__name__) from None
    return [list(run) for run in batches[0]] if batches else [[]]


def _seed_of(run: Sequence[str]) -> int | None:
    for o in run:
        if _key(o) == "seed":
            text = _value(o)
            if not re.fullmatch(r"\d+", text):
                raise SweepError(f"seed={text} is not a valid seed: seeds are integers >= 0")
            return int(text)
    return None


def plan(overrides: Sequence[str], out: Path | str) -> list[Job]:
    """Compose and validate every run of the sweep; raise ConfigError/SweepError before any work.

    Runs that differ only by seed share one Hydra composition (the seed is a plain value).
    """
    runs = expand(overrides)
    bases: dict[tuple[str, ...], int] = {}
    for run in runs:
        bases.setdefault(tuple(o for o in run if _key(o) != "seed"), len(bases))
    configs = [to_dict(c) for c in compose_many(list(bases))]
    defaults = case_defaults(defaults_key(c) for c in configs)
    jobs: list[Job] = []
    seen: dict[Path, Job] = {}
    for run in runs:
        config = copy.deepcopy(configs[bases[tuple(o for o in run if _key(o) != "seed")]])
        seed = _seed_of(run)
        if seed is not None:
            config["seed"] = seed
        job = make_job(config, run, out, defaults[defaults_key(config)])
        if job.path in seen:
            first = seen[job.path]
            if first.hash == job.hash:  # the same effective run: keep one
                first.notes = sorted({*first.notes, *job.notes})
                first.planned += 1
                continue
            raise SweepError(
                f"runs '{first.label}' and '{job.label}' would write the same folder {job.path}"
            )
        seen[job.path] = job
        jobs.append(job)
    return jobs


@dataclass
class Outcome:
    """What a worker returns (small: it crosses process and network boundaries)."""

    path: str
    case: str
    seed: int
    label: str
    ok: bool
    error: str = ""


def worker(
    config: dict, overrides: list[str], path: str, threads: int, quiet: bool = True
) -> Outcome:
    """Run one job; never raises for a failing run. ``quiet``: swallow anything printed (in a
    worker process, where it would garble the parent's progress bar)."""
    from coevo import results
    from coevo.jobs import Job, RunBusy, execute

    job = Job(config, overrides, Path(path))
    outcome = Outcome(path, config["case"], config["seed"], job.label, ok=False)
    mute = contextlib.ExitStack()
    if quiet:
        sink = io.StringIO()
        mute.enter_context(contextlib.redirect_stdout(sink))
        mute.enter_context(contextlib.redirect_stderr(sink))
    try:
        with mute:
            execute(job, threads=threads)
        outcome.ok = True
    except RunBusy as exc:  # another sweep is writing it: leave the folder to that one
        outcome.error = str(exc)
    except Exception as exc:
        outcome.error = f"{type(exc).__name__}: {exc}".splitlines()[0]
        with contextlib.suppress(OSError):
            results.mark_failed(job.path, outcome.error, overrides, traceback.format_exc())
    return outcome


def threads_per_worker(jobs: int, threads: int | None = None) -> int:
    """Numba threads for each worker, so that workers x threads <= cores."""
    if threads:
        return threads
    return max(1, (os.cpu_count() or 1) // max(1, jobs))


@contextlib.contextmanager
def _backend(backend: str, scheduler: str | None, jobs: int) -> Iterator[int]:
    """Configure joblib's backend; yields the n_jobs to pass to Parallel."""
    import joblib

    if backend == "loky":
        with joblib.parallel_config(backend="loky", n_jobs=jobs):
            yield jobs
        return
    distributed = _distributed()
    cluster = None
    try:
        if scheduler:
            client = _connect(scheduler)
        else:
            cluster = distributed.LocalCluster(
                n_workers=jobs, threads_per_worker=1, processes=True, dashboard_address=None
            )
            client = distributed.Client(cluster)
    except SweepError:
        raise
    except Exception as exc:
        raise SweepError(f"cannot start a local dask cluster: {exc}") from None
    try:
        with joblib.parallel_config(backend="dask", n_jobs=-1):
            yield -1
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _distributed():
    try:
        import dask.distributed
    except ImportError:
        raise SweepError(
            "--backend dask needs dask.distributed: pip install 'coevo[dask]'"
        ) from None
    return dask.distributed


def _connect(scheduler: str):
    distributed = _distributed()
    try:
        return distributed.Client(scheduler, timeout="10s")
    except Exception as exc:  # OSError, TimeoutError, ValueError for a malformed address ...
        reason = " ".join(str(exc).split()) or type(exc).__name__
        raise SweepError(f"cannot reach the dask scheduler {scheduler}: {reason}") from None


def check_scheduler(scheduler: str) -> None:
    """Raise SweepError unless the dask scheduler answers (before any work or output)."""
    try:
        import dask.distributed  # noqa: F401
    except ImportError:
        raise SweepError(
            "--backend dask needs dask.distributed: pip install 'coevo[dask]'"
        ) from None
    _connect(scheduler).close()


def execute(
    jobs: Sequence[Job],
    *,
    n_jobs: int,
    backend: str = "loky",
    scheduler: str | None = None,
    threads: int | None = None,
    on_outcome: Callable[[Outcome], None] | None = None,
) -> list[Outcome]:
    """Run ``jobs`` over joblib workers, calling ``on_outcome`` as each one finishes."""
    from joblib import Parallel, delayed

    per_worker = threads_per_worker(n_jobs, threads) if not scheduler else (threads or 1)
    outcomes = []
    with _backend(backend, scheduler, n_jobs) as n:
        if n == 1 and backend == "loky":  # in-process: same code path, no worker to start
            stream = (worker(j.config, j.overrides, str(j.path), per_worker, False) for j in jobs)
        else:
            tasks = (delayed(worker)(j.config, j.overrides, str(j.path), per_worker) for j in jobs)
            stream = Parallel(n_jobs=n, return_as="generator_unordered", batch_size=1)(tasks)
        for outcome in stream:
            outcomes.append(outcome)
            if on_outcome is not None:
                on_outcome(outcome)
    return outcomes
