"""What the commands do, from Python (``coevo.run``, ``coevo.sweep``), with their decisions about
complete, stale and damaged runs; they return a [`Results`][coevo.analysis.load.Results] and raise
[`CoevoError`][coevo.errors.CoevoError] subclasses. Examples: docs/reference/api.md."""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from coevo.errors import RunsFailed


def plan_run(overrides: Sequence[str] = (), out: Path | str = "outputs"):
    """The job of ``coevo run OVERRIDES --out OUT``: composed, validated, folded and placed
    ([`coevo.job.Job`][]); nothing is written."""
    from coevo.config.composition import compose
    from coevo.config.overrides import check_single
    from coevo.job import make_job

    overrides = list(overrides)
    check_single(overrides)
    return make_job(compose(overrides), overrides, out)


def run(
    overrides: Sequence[str] = (),
    out: Path | str = "outputs",
    *,
    force: bool = False,
    threads: int = 0,
    on_generation: Callable[[dict], None] | None = None,
    on_state: Callable[[str], None] | None = None,
):
    """``coevo run``: one experiment (unless complete, or ``force``), its results returned;
    ``threads`` (0: all); ``on_generation(row)`` each generation, ``on_state(state)`` first."""
    from coevo.analysis.load import load
    from coevo.job import execute
    from coevo.results.durable import check_writable

    job = plan_run(overrides, out)
    check_writable(out)
    execute(job, force=force, threads=threads or None, on_generation=on_generation,
            on_state=on_state)  # fmt: skip
    return load(job.path)


@dataclass
class SweepPlan:
    """A planned sweep: every job, the state of its folder, and the jobs the workers get."""

    jobs: list
    states: list[str]
    todo: list


def plan_sweep(
    overrides: Sequence[str] = (),
    out: Path | str = "outputs",
    force: bool = False,
    verify: bool = False,
):
    """The plan of ``coevo sweep OVERRIDES --out OUT``: every run composed, validated, folded and
    placed, its folder's state read (``verify``: a complete run's files checked by their SHA-256
    too, as ``coevo verify`` does), and the resume decision made; nothing is written."""
    from coevo.sweeps import decide, plan, states_of

    jobs = plan(list(overrides), out, hashes=verify)
    states = states_of(jobs)
    return SweepPlan(jobs, states, decide(jobs, states, force))


def sweep(
    overrides: Sequence[str] = (),
    out: Path | str = "outputs",
    *,
    jobs: int = 0,
    backend: str = "loky",
    scheduler: str | None = None,
    threads: int = 0,
    force: bool = False,
    verify: bool = False,
    on_outcome: Callable | None = None,
    on_wait: Callable[[int], None] | None = None,
):
    """``coevo sweep``: run every run of the sweep that is not complete over ``jobs`` workers (0:
    all cores, at most one a run) and return the results of all its runs; ``verify``: a run whose
    files do not match their SHA-256 is redone too. RunsFailed after the others are done if some
    failed."""
    from coevo.analysis.load import load
    from coevo.results.durable import check_writable
    from coevo.sweeps import check_scheduler, execute

    planned = plan_sweep(overrides, out, force, verify)
    check_writable(out)
    if scheduler:
        check_scheduler(scheduler)
    outcomes = execute(
        planned.todo, n_jobs=workers(jobs, len(planned.todo)), backend=backend,
        scheduler=scheduler, threads=threads or None, force=force, on_outcome=on_outcome,
        on_wait=on_wait,
    )  # fmt: skip
    failed = [o for o in outcomes if not o.ok]
    if failed:
        raise RunsFailed(
            f"{len(failed)} run(s) failed, the first {failed[0].label}: {failed[0].error}; run "
            "the same sweep again to retry them"
        )
    return load(out).only({j.hash for j in planned.jobs})


def workers(jobs: int, runs: int) -> int:
    """The worker processes of a sweep: ``jobs`` (0: every core), never more than its runs."""
    return max(1, min(jobs or os.cpu_count() or 1, max(runs, 1)))
