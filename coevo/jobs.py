"""One job: a config becomes a run folder. The single code path of ``coevo run`` and of every
sweep worker."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator, Sequence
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


@contextlib.contextmanager
def _lock(path: Path) -> Iterator[None]:
    """Hold an exclusive lock on a run folder while writing it; the OS drops it if we die."""
    path.mkdir(parents=True, exist_ok=True)
    fd = os.open(path / ".lock", os.O_RDWR | os.O_CREAT, 0o644)
    try:
        if fcntl is not None:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise RunBusy(f"{path} is being written by another coevo process") from None
        yield
    finally:
        os.close(fd)


def execute(job: Job, *, threads: int | None = None, on_generation=None) -> dict:
    """Run ``job`` and write its folder; returns the manifest. The folder is locked, then claimed
    (config written, any earlier manifest removed), so an interrupted job leaves an incomplete
    folder and two processes never write one folder at once (RunBusy)."""
    from coevo.experiment import run

    cfg = to_config(job.config)
    with _lock(job.path):
        results.prepare(job.path, job.config, job.overrides)
        result = run(cfg, threads=threads, on_generation=on_generation)
        tag(result, job)
        return results.write_run(job.path, result, job.config, job.hash, job.overrides)


def tag(result, job: Job) -> None:
    """Give every table the run's identity beside ``case`` and ``seed``: ``variant`` (the folder
    segment, "" for a case's defaults) and ``config_hash``, so that the tables of a whole tree
    concatenate into one tidy frame."""
    for frame in (result.generations, result.trials, result.trajectory):
        frame.insert(2, "variant", job.variant or "")
        frame.insert(3, "config_hash", job.hash)
