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
import decimal
import io
import math
import os
import re
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from coevo.config import CASES, SEED_MAX, ConfigError, compose_with_defaults
from coevo.jobs import Job, defaults_key, make_job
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
    """The runs of a sweep: one list of single-value overrides per run, in cartesian order.
    SweepError for an empty sweep or one of more than MAX_RUNS runs, counted before any is
    listed; ``glob(...)`` picks among a config group's options. A sweep expanded before (by the
    same conf/ files and code) is read from the composition cache (:mod:`coevo.config`): Hydra's
    parser costs 0.1 s to load."""
    from coevo.config import cache_get, cache_put

    word = ["#expand", str(MAX_RUNS), *overrides]
    runs = cache_get(word)
    if isinstance(runs, list):
        return runs
    runs = _expand(overrides)
    cache_put(word, runs)
    return runs


def _expand(overrides: Sequence[str]) -> list[list[str]]:
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import HydraException

    overrides = desugar_seeds(overrides)
    if not any(_key(o) == "case" for o in overrides):
        overrides = [ALL_CASES, *overrides]
    parser = OverridesParser.create()
    try:
        parsed = [_unglob(o, parser) for o in parser.parse_overrides(list(overrides))]
        last = {o.get_key_element(): o for o in parsed}  # a key given twice: the last one counts
        parsed = list(last.values())  # (Hydra would list the earlier ones too, however large)
        sizes = {o.input_line: _size(o) for o in parsed}
        if empty := [line for line, n in sizes.items() if n == 0]:
            raise SweepError(f"'{empty[0]}' has no values: the sweep would run nothing")
        if (total := math.prod(sizes.values())) > MAX_RUNS:
            raise SweepError(
                f"the sweep has {total:,} runs, more than the {MAX_RUNS:,} coevo plans at once; "
                "split it into smaller sweeps"
            )
        batches = BasicSweeper.split_arguments(parsed, max_batch_size=None)
    except (HydraException, ValueError, TypeError) as exc:  # e.g. range(0,3,0)
        if isinstance(exc, SweepError):
            raise
        raise SweepError(" ".join(str(exc).split()) or type(exc).__name__) from None
    return [list(run) for run in batches[0]] if batches else [[]]


MAX_RUNS = 100_000  # the largest sweep that is planned (every run composed and listed)


def _size(override) -> int:
    """The number of values of one override, counted without listing a range."""
    from hydra.core.override_parser.types import RangeSweep

    if not override.is_sweep_override():
        return 1
    if override.is_interval_sweep():
        raise SweepError(
            f"'{override.input_line}': interval() is a continuous range; coevo sweep takes "
            "a,b,c, choice(...), range(...) and glob(...)"
        )
    value = override.value()
    if isinstance(value, RangeSweep):
        try:
            start, stop, step = (decimal.Decimal(v) for v in (value.start, value.stop, value.step))
            count = None if step == 0 else max(0, math.ceil((stop - start) / step))
        except (ArithmeticError, ValueError, TypeError):
            raise SweepError(f"'{override.input_line}': range() needs finite numbers") from None
        if count is None:
            raise SweepError(f"'{override.input_line}': range() arg 3 must not be zero (the step)")
        return count
    return sum(1 for _ in override.sweep_string_iterator())


def _unglob(override, parser):
    """A ``glob(...)`` sweep of a config group, as the list of the group's matching options."""
    from hydra.core.override_parser.types import Glob

    value = override.value() if override.is_sweep_override() else None
    if not isinstance(value, Glob):
        return override
    from coevo.config import groups

    options = groups()
    key = override.key_or_group
    if key not in options:
        raise SweepError(
            f"'{override.input_line}': glob() picks options of a config group; groups: "
            f"{', '.join(options)}"
        )
    chosen = value.filter(options[key])
    if not chosen:
        raise SweepError(
            f"'{override.input_line}' matches no option of {key}: {', '.join(options[key])}"
        )
    line = f"{override.get_key_element()}={','.join(chosen)}"
    return parser.parse_overrides([line])[0]


def _seed_of(run: Sequence[str]) -> int | None:
    """The run's seed when it is a plain integer (else it is composed like any other value)."""
    for o in run:
        if o.split("=", 1)[0] == "seed" and re.fullmatch(r"\d+", _value(o)):
            return int(_value(o))
    return None


def _base(run: Sequence[str]) -> tuple[str, ...]:
    """The overrides of a run but a plain seed: runs that differ by seed share one composition."""
    seed = _seed_of(run)
    return tuple(o for o in run if seed is None or o.split("=", 1)[0] != "seed")


def plan(overrides: Sequence[str], out: Path | str) -> list[Job]:
    """Compose and validate every run of the sweep; raise ConfigError/SweepError before any work.

    Runs that differ only by seed share one Hydra composition (the seed is a plain value).
    """
    runs = expand(overrides)
    bases: dict[tuple[str, ...], int] = {}
    for run in runs:
        bases.setdefault(_base(run), len(bases))
    configs, defaults = compose_with_defaults(list(bases), plain=True)  # one Hydra init
    jobs: list[Job] = []
    seen: dict[Path, Job] = {}
    for run in runs:
        config = copy.deepcopy(configs[bases[_base(run)]])
        seed = _seed_of(run)
        if seed is not None:
            if seed > SEED_MAX:
                raise ConfigError(
                    f"seed={seed} is out of range: must be in [0, {SEED_MAX}] (int64)"
                )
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


def states_of(jobs: Sequence[Job]) -> list[str]:
    """The state of each job's folder (see :func:`coevo.results.status`)."""
    from coevo import results

    return [results.status(j.path, j.hash) for j in jobs]


def decide(jobs: Sequence[Job], states: Sequence[str], force: bool = False) -> list[Job]:
    """The resume policy, before any work: the jobs to send to the workers (all with ``force``,
    else those not complete). ResultsError (one line) for a folder holding another config or an
    unreadable one, unless ``force``. Each worker decides again under the folder's lock, so a run
    another process finished meanwhile is skipped there."""
    from coevo import results

    if not force:
        for job, state in zip(jobs, states, strict=True):
            if state in results.REFUSE:
                raise results.ResultsError(
                    results.explain(job.path, state).replace("--force", "--force or another --out")
                )
    # a complete run with a hidden leftover beside it (a crash right after its swap) goes to a
    # worker too, which cleans it under the lock and skips the run
    return [
        j
        for j, s in zip(jobs, states, strict=True)
        if force or s != "complete" or results.leftovers(j.path)
    ]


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


class SweepStopped(RuntimeError):
    """The sweep cannot go on (a full disk); the message is one line for the user."""


def worker(job: Job, threads: int, quiet: bool = True, force: bool = False) -> Outcome:
    """Run one job; never raises for a failing run (the job marks it failed, under its lock).
    ``quiet``: swallow anything printed (in a worker process, where it would garble the parent's
    progress bar)."""
    from coevo import results
    from coevo.jobs import RunBusy, execute

    config = job.config
    outcome = Outcome(str(job.path), config["case"], config["seed"], job.label, ok=False)
    mute = contextlib.ExitStack()
    if quiet:
        sink = io.StringIO()
        mute.enter_context(contextlib.redirect_stdout(sink))
        mute.enter_context(contextlib.redirect_stderr(sink))
    try:
        with mute:
            done = execute(job, threads=threads, force=force)
        outcome.ok, outcome.computed = True, done.computed
    except RunBusy as exc:  # another sweep is writing it: leave the folder to that one
        outcome.error, outcome.busy = str(exc), True
    except Exception as exc:
        outcome.error = f"{type(exc).__name__}: {exc}".splitlines()[0]
        outcome.disk_full = results.disk_full(exc)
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
    force: bool = False,
    on_outcome: Callable[[Outcome], None] | None = None,
    on_wait: Callable[[int], None] | None = None,
) -> list[Outcome]:
    """Run ``jobs`` over joblib workers, calling ``on_outcome`` as each one finishes.

    A run whose folder another process is writing is left to it: once the other runs are done,
    the sweep waits for those folders' locks (``on_wait(n)`` says how many) and sends them again,
    so a run the other process finished is skipped and one it gave up on is computed. A lock held
    by this very process cannot be waited for: such runs come back busy. A full disk stops the
    sweep (SweepStopped) after the runs in flight."""
    from coevo.jobs import holder, wait_free

    per_worker = threads_per_worker(n_jobs, threads) if not scheduler else (threads or 1)
    by_path = {str(j.path): j for j in jobs}
    outcomes: list[Outcome] = []
    pending = list(jobs)
    with _backend(backend, scheduler, n_jobs) as n:
        while pending:
            busy = []
            stream = _stream(pending, n, backend, per_worker, force)
            try:
                for outcome in stream:
                    if outcome.busy and holder(Path(outcome.path)) != os.getpid():
                        busy.append(outcome)
                        continue
                    outcomes.append(outcome)
                    if on_outcome is not None:
                        on_outcome(outcome)
                    if outcome.disk_full:
                        raise SweepStopped(
                            f"the disk is full ({outcome.error}); the sweep stopped, complete "
                            "runs are kept: free some space and run the same command to resume"
                        )
            finally:
                stream.close()
            if busy and on_wait is not None:
                on_wait(len(busy))
            for outcome in busy:
                wait_free(Path(outcome.path))
            pending, force = [by_path[o.path] for o in busy], False
    return outcomes


def _stream(jobs: Sequence[Job], n: int, backend: str, threads: int, force: bool):
    """The outcomes of ``jobs`` as they finish: in this process for one loky job, else workers."""
    from joblib import Parallel, delayed

    if n == 1 and backend == "loky":  # in-process: same code path, no worker to start
        return (worker(j, threads, False, force) for j in jobs)
    tasks = (delayed(worker)(j, threads, True, force) for j in jobs)
    return Parallel(n_jobs=n, return_as="generator_unordered", batch_size=1)(tasks)
