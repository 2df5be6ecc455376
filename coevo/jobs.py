"""One job: a config becomes a run folder. The single code path of ``coevo run`` and of every
sweep worker, and the resume policy of both: under the folder's lock, the job reads the folder's
state and skips it (complete), refuses it (another config, or unreadable: unless forced) or
(re)computes it beside the old one and swaps it in (see :mod:`coevo.results`)."""

from __future__ import annotations

import contextlib
import os
import shutil
import traceback
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from coevo import results

try:
    import fcntl
except ImportError:  # not POSIX: no folder locks
    fcntl = None
from coevo.config import config_hash, to_config


@dataclass
class Job:
    """A composed, validated run: plain config dict, the overrides that made it, its folder."""

    config: dict  # the effective config (coevo.effective): what runs, what is hashed
    overrides: list[str]
    path: Path
    variant: str | None = None  # the folder segment naming how the config differs from its case
    notes: list[str] = field(default_factory=list)  # keys folded out of the identity, and why
    planned: int = 1  # the planned runs of a sweep that fold into this one

    @property
    def hash(self) -> str:
        return config_hash(self.config)

    @property
    def label(self) -> str:
        return " ".join(self.overrides) or "(defaults)"


@dataclass
class Done:
    """What :func:`execute` did: ``computed`` False when the run was complete already."""

    manifest: dict
    computed: bool
    state: str  # the folder's state when the job took its lock


def make_job(config: dict, overrides: Sequence[str], out: Path | str, reference: dict) -> Job:
    """The job of a config; ``reference`` is the default config of its case and task. Keys that
    cannot change the run's numbers are folded to it first (:func:`coevo.effective.fold`); the
    rest name the folder's variant segment (the keys whose values differ from it)."""
    from coevo.effective import fold

    config, notes = fold(config, reference)
    variant = results.variant(config, reference)
    path = results.run_dir(out, config["case"], config["seed"], variant)
    return Job(config, list(overrides), path, variant, notes)


def defaults_key(config: dict) -> tuple[str, str]:
    """What a run's defaults depend on: its case and its task."""
    return config["case"], config["simulator"]["name"]


def case_defaults(keys) -> dict[tuple[str, str], dict]:
    """The default config of each (case, task), as plain dicts."""
    from coevo.config import compose_many, to_dict

    keys = sorted(set(keys))
    composed = compose_many([[f"case={c}", f"simulator={t}"] for c, t in keys])
    return {k: to_dict(cfg) for k, cfg in zip(keys, composed, strict=True)}


class RunBusy(RuntimeError):
    """Another process is writing this run folder right now."""


def lock_path(path: Path) -> Path:
    """The lock file of a run folder: beside it (``.seed=<k>.lock``), so that it stays the same
    file while the folder is swapped."""
    return path.with_name(f".{path.name}.lock")


@contextlib.contextmanager
def _lock(path: Path) -> Iterator[None]:
    """Hold an exclusive lock on a run folder while deciding and writing it (RunBusy if another
    process holds it); the OS drops it if we die. The lock file names the holder's pid."""
    lock = lock_path(path)
    lock.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        if fcntl is not None:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise RunBusy(f"{path} is being written by another coevo process") from None
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        yield
    finally:
        os.close(fd)


def holder(path: Path) -> int | None:
    """The pid that last took the folder's lock (None if unknown)."""
    try:
        return int(lock_path(path).read_text().strip())
    except (OSError, ValueError):
        return None


def wait_free(path: Path) -> None:
    """Block until no process holds the folder's lock (never call it while holding it)."""
    if fcntl is None or not lock_path(path).exists():
        return
    fd = os.open(lock_path(path), os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_SH)
    finally:
        os.close(fd)


def execute(
    job: Job,
    *,
    force: bool = False,
    threads: int | None = None,
    on_generation: Callable[[dict], None] | None = None,
    on_state: Callable[[str], None] | None = None,
) -> Done:
    """Run ``job`` unless its folder is complete (or ``force``); returns what was done.

    Under the folder's lock (RunBusy if taken): leftovers of killed processes are cleaned, the
    state is read, and a complete run is skipped; ``mismatch`` and ``unreadable`` folders raise
    ResultsError unless ``force``. ``on_state(state)`` is called before computing. The new run is
    built in a hidden sibling folder and swapped in once its manifest is written: an interrupted,
    failed or killed job leaves the folder as it was. A failure marks a folder that holds no run
    as failed, under the lock. ResultsError (one line) if the folder cannot be written, before any
    work."""
    from coevo.experiment import run

    cfg = to_config(job.config)
    build = results.build_dir(job.path)
    with contextlib.ExitStack() as stack:
        try:
            results.check_folder(job.path)
            stack.enter_context(_lock(job.path))
            results.clean_leftovers(job.path)
            state = results.status(job.path, job.hash)
            if state == "complete" and not force:
                return Done(results.read_json(job.path / results.MANIFEST) or {}, False, state)
            if state in results.REFUSE and not force:
                raise results.ResultsError(results.explain(job.path, state))
            results.prepare(build, job.config, job.overrides)
        except OSError as exc:
            shutil.rmtree(build, ignore_errors=True)
            raise results.ResultsError(f"{job.path} cannot be written: {_reason(exc)}") from None
        if on_state is not None:
            on_state(state)
        try:
            result = run(cfg, threads=threads, on_generation=on_generation)
            tag(result, job)
            manifest = results.write_run(build, result, job.config, job.hash, job.overrides)
            results.swap_in(build, job.path)
        except BaseException as exc:
            shutil.rmtree(build, ignore_errors=True)
            if isinstance(exc, Exception):
                _mark_failed(job, exc)
            raise
        return Done(manifest, True, state)


def tag(result, job: Job) -> None:
    """Give every table the run's identity beside ``case`` and ``seed``: ``variant`` (the folder
    segment, "" for a case's defaults) and ``config_hash``, so that the tables of a whole tree
    concatenate into one tidy frame."""
    import numpy as np

    for name, table in result.tables.items():
        columns = list(table.items())
        n = len(columns[0][1])
        ids = [
            ("variant", np.full(n, job.variant or "", dtype=object)),
            ("config_hash", np.full(n, job.hash, dtype=object)),
        ]
        result.tables[name] = dict(columns[:2] + ids + columns[2:])


def _mark_failed(job: Job, exc: Exception) -> None:
    """Record a failure in a folder that holds no run (a redo never costs the old results)."""
    error = f"{type(exc).__name__}: {exc}".splitlines()[0]
    with contextlib.suppress(OSError):
        if not (job.path / results.MANIFEST).exists():
            results.prepare(job.path, job.config, job.overrides)
            results.mark_failed(job.path, error, job.overrides, traceback.format_exc())


def _reason(exc: OSError) -> str:
    where = f" ({exc.filename})" if exc.filename else ""
    return f"{exc.strerror or exc}{where}"
