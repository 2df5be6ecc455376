"""One job: a config becomes a run folder; the one code path of ``coevo run``, of every sweep worker
and of ``coevo.run``, and their resume policy ([`execute`][], docs/reliability.md)."""

from __future__ import annotations

import contextlib
import shutil
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

from coevo.config.case_defaults import shared
from coevo.config.convert import config_hash, to_config
from coevo.config.effective import fold
from coevo.errors import ResultsError
from coevo.results import durable, layout, state
from coevo.results.lock import locked


@dataclass
class Job:
    """A composed, validated run: its effective config, the overrides typed, where it goes."""

    config: dict  # the effective config (coevo.config.effective): what runs, what is hashed
    overrides: list[str]
    path: Path  # the run folder
    out: Path  # the results tree it belongs to (its staging area is there)
    variant: str | None = None  # the folder segment naming how the config differs from its case
    notes: list[str] = field(default_factory=list)  # keys folded out of the identity, and why
    planned: int = 1  # the planned runs of a sweep that fold into this one
    legacy: bool = True  # look for build folders older coevo may have left beside it
    hashes: bool = False  # a complete folder's files are checked by their SHA-256 too (--verify)

    @cached_property
    def hash(self) -> str:
        return config_hash(self.config)

    label = property(lambda self: " ".join(self.overrides) or "(defaults)")
    task = property(lambda self: self.config["simulator"]["name"])
    staging = property(lambda self: layout.staging_dir(self.out, self.path))

    @property
    def code(self) -> str:
        """The code digest of the run's task ([`coevo.identity.code_digest`][])."""
        from coevo.identity import code_digest

        return code_digest(self.task)

    def status(self) -> str:
        """The state of the job's folder ([`coevo.results.state.status`][])."""
        return state.status(self.path, self.hash, self.code, self.hashes)


@dataclass
class Done:
    """What [`execute`][] did: ``computed`` False when the run was complete already."""

    manifest: dict
    computed: bool
    state: str  # the folder's state when the job took its lock


def make_job(config: dict, overrides: Sequence[str], out: Path | str) -> Job:
    """The job of a composed config: folded to its case's and task's defaults first
    ([`coevo.config.effective.fold`][]), the keys still differing name its variant segment."""
    reference = shared(config["case"], config["simulator"]["name"])
    config, notes = fold(config, reference)
    variant = layout.variant(config, reference)
    path = layout.run_dir(out, config["case"], config["seed"], variant)
    return Job(config, list(overrides), path, Path(out), variant, notes)


def execute(
    job: Job,
    *,
    force: bool = False,
    threads: int | None = None,
    on_generation: Callable[[dict], None] | None = None,
    on_state: Callable[[str], None] | None = None,
    announce: Callable[[str], None] | None = None,
) -> Done:
    """Run ``job`` under its folder's lock (RunBusy if taken), in the staging area, then swap it in,
    unless the folder is complete (or ``force``); ResultsError for a ``mismatch``, ``unreadable`` or
    unwritable folder. ``on_state(state)`` first, ``announce(line)`` if the kernel compiles."""
    from coevo.experiment import run
    from coevo.results import tables  # numpy: only a job that runs writes tables

    cfg = to_config(job.config)
    staging = job.staging
    with contextlib.ExitStack() as stack:
        try:
            durable.check_folder(job.path)
            stack.enter_context(locked(job.path))
            state.recover(job.path, staging, legacy=job.legacy)
            now = job.status()
            if now == "complete" and not force:
                return Done(durable.read_json(job.path / layout.MANIFEST) or {}, False, now)
            if now in state.REFUSE and not force:
                raise ResultsError(state.explain(job.path, now))
            state.prepare(staging, job.config, job.overrides)
        except OSError as exc:
            shutil.rmtree(staging, ignore_errors=True)
            raise ResultsError(f"{job.path} cannot be written: {durable.reason(exc)}") from None
        if on_state is not None:
            on_state(now)
        try:
            result = run(cfg, threads=threads, on_generation=on_generation, announce=announce)
            who = tables.identity(job.config, job.variant)
            manifest = tables.write_run(staging, result, job.config, who, job.overrides, job.code)
            job.path.parent.mkdir(parents=True, exist_ok=True)
            state.publish(staging, job.path)
        except BaseException as exc:
            shutil.rmtree(staging, ignore_errors=True)
            if isinstance(exc, Exception):
                _mark_failed(job, exc)
            raise
        return Done(manifest, True, now)


def _mark_failed(job: Job, exc: Exception) -> None:
    """Record a failure in a folder that holds no run (a redo never costs the old results)."""
    error = f"{type(exc).__name__}: {exc}".splitlines()[0]
    with contextlib.suppress(OSError):
        if not state.has_manifest(job.path):
            state.prepare(job.path, job.config, job.overrides)
            state.mark_failed(job.path, error, job.overrides, traceback.format_exc())
