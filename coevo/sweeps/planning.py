"""A sweep's plan: every run composed and validated before any work starts, each with its folder
(two runs never share one), and the resume decision: which runs go to the workers."""

from __future__ import annotations

import copy
import functools
import re
from collections.abc import Sequence
from pathlib import Path

from coevo.config.composition import compose_many
from coevo.config.overrides import key_of, value_of
from coevo.config.validate import RANGES
from coevo.errors import ConfigError, ResultsError, SweepError
from coevo.job import Job, make_job
from coevo.results import layout, state
from coevo.sweeps.grid import expand


def _seed_of(run: Sequence[str]) -> int | None:
    """The run's seed when it is a plain integer (else it is composed like any other value)."""
    for o in run:
        if key_of(o) == "seed" and re.fullmatch(r"\d+", value_of(o)):
            return int(value_of(o))
    return None


def _base(run: Sequence[str]) -> tuple[str, ...]:
    """The overrides of a run but a plain seed: runs that differ by seed share one composition."""
    seed = _seed_of(run)
    return tuple(o for o in run if seed is None or key_of(o) != "seed")


def plan(overrides: Sequence[str], out: Path | str, hashes: bool = False) -> list[Job]:
    """Compose and validate every run of the sweep; ConfigError or SweepError before any work.
    Runs that differ only by seed share one composition (the seed is a plain value); runs whose
    effective configs are the same (keys their case ignores) are one job. ``hashes``: the jobs
    check a complete folder's files by their SHA-256 too (``coevo sweep --verify``)."""
    runs = expand(overrides)
    bases = {base: i for i, base in enumerate(dict.fromkeys(_base(run) for run in runs))}
    configs = compose_many(list(bases))  # one Hydra initialisation at most
    seen: dict[Path, Job] = {}
    for run in runs:
        config = copy.deepcopy(configs[bases[_base(run)]])
        if (seed := _seed_of(run)) is not None:
            if not RANGES["seed"][0](seed):
                raise ConfigError(f"seed={seed} is out of range: {RANGES['seed'][1]}")
            config["seed"] = seed
        job = make_job(config, run, out)
        job.hashes = hashes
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
    jobs = list(seen.values())
    # the build folders older coevo left beside a job's folder: each parent folder listed once
    hidden = functools.cache(lambda parent: [n for n in layout.listing(parent) if n[:1] == "."])
    for job in jobs:
        job.legacy = bool(layout.legacy_leftovers(job.path, hidden(job.path.parent)))
    return jobs


def states_of(jobs: Sequence[Job]) -> list[str]:
    """The state of each job's folder ([`coevo.results.state.status`][])."""
    return [job.status() for job in jobs]


def decide(jobs: Sequence[Job], states: Sequence[str], force: bool = False) -> list[Job]:
    """The resume policy (docs/commands.md): the jobs to send to the workers (all with ``force``,
    else those not complete or beside a killed process's leftovers); ResultsError for a folder of
    another config or an unreadable one, unless ``force``."""
    if not force:
        for job, now in zip(jobs, states, strict=True):
            if now in state.REFUSE:
                raise ResultsError(
                    state.explain(job.path, now).replace("--force", "--force or another --out")
                )
    return [
        j
        for j, s in zip(jobs, states, strict=True)
        if force or s != "complete" or j.legacy or j.staging.exists()
    ]
