"""``coevo sweep``: a grid of experiments over joblib workers; running it again resumes."""

from __future__ import annotations

import os
import time
from collections import Counter
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.markup import escape

from coevo.cli.common import Quiet, err, fail, note, out, progress

HELP = (
    "Run a grid of experiments over joblib workers; re-running resumes.\n\n"
    "OVERRIDES use Hydra's sweep grammar: case=evolve_learn,hand_fixed  seed=range(0,30)  "
    "ga.population=20,40. seeds=A-B (inclusive) or seeds=A,B,C is a seed axis. With no case= "
    "the sweep runs every case. Every run is composed and checked before any starts; runs "
    "already complete (same config) are skipped, incomplete or failed ones are redone."
)
EPILOG = (
    "\b\nExamples:\n"
    "  coevo sweep seeds=0-29                  (the paper: 4 cases x 30 seeds)\n"
    "  coevo sweep case=evolve_learn seeds=0-9 structure.search=stochastic,exact\n"
    "  coevo sweep seeds=0-29 --dry-run        (list the runs and their state)\n"
    "  coevo sweep seeds=0-29 --backend dask --scheduler tcp://10.0.0.5:8786"
)
OVERRIDES_HELP = "Hydra sweep overrides, e.g. seeds=0-29"
JOBS_HELP = "Parallel workers (0: all cores; at most one a run)."
SCHEDULER_HELP = "Dask scheduler address (with --backend dask)."
VERIFY_HELP = (
    "Check each complete run's files by their SHA-256 too, as coevo verify does, and redo those "
    "that differ (a resume checks their sizes)."
)


def command(
    overrides: Annotated[list[str] | None, typer.Argument(help=OVERRIDES_HELP)] = None,
    out_dir: Annotated[Path, typer.Option("--out", "-o", help="Results folder.")] = Path("outputs"),
    jobs: Annotated[int, typer.Option("--jobs", "-j", min=0, help=JOBS_HELP)] = 0,
    backend: Annotated[
        str, typer.Option("--backend", "-b", help="joblib backend: loky or dask.")
    ] = "loky",
    scheduler: Annotated[str | None, typer.Option("--scheduler", help=SCHEDULER_HELP)] = None,
    threads: Annotated[
        int, typer.Option("--threads", "-t", min=0, help="Numba threads per worker (0: auto).")
    ] = 0,
    dry_run: Annotated[
        bool, typer.Option("--dry-run", "-n", help="List the runs and their state; run nothing.")
    ] = False,
    force: Annotated[
        bool, typer.Option("--force", help="Redo every run, complete or not.")
    ] = False,
    verify: Annotated[bool, typer.Option("--verify", help=VERIFY_HELP)] = False,
    quiet: Quiet = False,
) -> None:
    from coevo import api
    from coevo.results.durable import check_writable
    from coevo.sweeps import check_scheduler, execute

    if backend not in ("loky", "dask"):
        fail(f"--backend {backend} is unknown; choose one of: loky, dask")
    if scheduler and backend != "dask":
        fail("--scheduler needs --backend dask")
    planned = api.plan_sweep(overrides or [], out_dir, force, verify)
    if dry_run:
        print_folding(planned.jobs)
        print_plan(planned.jobs, planned.states)
        return
    check_writable(out_dir)
    if scheduler:
        check_scheduler(scheduler)
    print_folding(planned.jobs)  # only once the sweep goes ahead: a refusal is one line
    todo, states = planned.todo, planned.states
    if len(todo) < len(planned.jobs):
        note(f"{len(planned.jobs) - len(todo)} of {len(planned.jobs)} runs already complete")
    for state in ("stale", "damaged"):
        if n := states.count(state):
            why = "were made by other coevo code" if state == "stale" else "are damaged"
            note(f"{n} runs {why}: redoing them")
    n_jobs = api.workers(jobs, len(todo))
    cores = os.cpu_count() or 1
    if jobs > cores and backend == "loky":
        note(f"--jobs {jobs} is more than the {cores} cores here: {n_jobs} workers share them")

    def on_wait(n: int) -> None:
        note(f"waiting for {n} run(s) that another coevo process is writing")

    t0 = time.perf_counter()
    try:
        with progress(quiet or not todo, "failed {task.fields[failed]}") as bar:
            task = bar.add_task("sweep", total=len(todo), failed=0)
            failures = 0

            def on_outcome(outcome) -> None:
                nonlocal failures
                failures += not outcome.ok
                bar.update(task, advance=1, failed=failures)

            outcomes = execute(
                todo, n_jobs=n_jobs, backend=backend, scheduler=scheduler,
                threads=threads or None, force=force, on_outcome=on_outcome, on_wait=on_wait,
                announce=note,
            )  # fmt: skip
    except KeyboardInterrupt:
        done = sum(job.status() == "complete" for job in todo)
        err.print(
            f"[bold red]interrupted[/]: {done} of {len(todo)} runs finished and kept; run the same "
            "command again to resume"
        )
        raise typer.Exit(130) from None
    failed = [o for o in outcomes if not o.ok]
    print_summary(planned.jobs, outcomes, time.perf_counter() - t0)
    computed = sum(o.computed for o in outcomes)
    out.print(
        f"{len(planned.jobs)} runs: {computed} computed now, "
        f"{len(planned.jobs) - computed - len(failed)} complete already or by another process, "
        f"{len(failed)} failed"
    )
    for o in failed:
        err.print(f"[bold red]failed:[/] {escape(f'{o.label}: {o.error} ({o.path})')}")
    if failed:
        fail(f"{len(failed)} run(s) failed; run the same command again to retry them", code=1)


def print_folding(planned) -> None:
    """The keys folded out of the runs' identity, once each, and how many planned runs that
    merged."""
    for n in sorted({n for job in planned for n in job.notes}):
        note(f"note: {n}")
    total = sum(job.planned for job in planned)
    if total > len(planned):
        note(
            f"{total} planned runs fold into {len(planned)} distinct runs (keys a case ignores "
            "do not make a new run)"
        )


def print_plan(planned, states) -> None:
    """The planned runs, a row per case, variant and state, with their seeds (``0-29``) and the
    folder they go to; then the count per state."""
    from rich.table import Table

    from coevo.config.convert import seed_list

    rows: dict[tuple, list] = {}
    for job, state in zip(planned, states, strict=True):
        key = (job.config["case"], job.variant or "", state, str(job.path.parent))
        rows.setdefault(key, []).append(job.config["seed"])
    table = Table(title=f"{len(planned)} runs")
    for col in ("runs", "case", "seeds", "state"):
        table.add_column(col, justify="right" if col == "runs" else "left")
    table.add_column("folders (the variant's segment names what differs)", overflow="fold")
    for (case, _, state, parent), seeds in rows.items():
        folders = f"{parent}/seed=<k>" if len(seeds) > 1 else f"{parent}/seed={seeds[0]}"
        table.add_row(str(len(seeds)), case, seed_list(seeds), state, folders)
    out.print(table)
    out.print(", ".join(f"{n} {s}" for s, n in sorted(Counter(states).items())))


def group_names(planned) -> dict[tuple[str, str, str], str]:
    """(task, case, variant) -> the group's name among the sweep's groups of its task: its label,
    as coevo plot, coevo report and coevo.load name it (docs/figures.md, "How runs are
    grouped")."""
    from coevo.analysis.names import group_key, labels_by_task, member
    from coevo.config.case_defaults import shared

    first: dict[tuple, Any] = {}
    for job in planned:
        first.setdefault((job.task, job.config["case"], job.variant or ""), job)
    names = labels_by_task(
        [(t, member(c, v, job.config, shared(c, t))) for (t, c, v), job in first.items()]
    )
    return {(t, c, v): names[(t, group_key(c, v))] for t, c, v in first}


def print_summary(planned, outcomes, wall: float) -> None:
    """Per task, case and variant (named by [`group_names`][]): complete runs, failed runs,
    mean +- std of the final fitness over the complete runs, their summed run time."""
    import statistics

    from rich.table import Table

    from coevo.results import MANIFEST, read_json

    failed = {o.path for o in outcomes if not o.ok}
    groups: dict[tuple[str, str, str], list] = {}
    for job in planned:
        groups.setdefault((job.task, job.config["case"], job.variant or ""), []).append(job)
    names = group_names(planned)
    tasks = len({task for task, _, _ in groups}) > 1
    table = Table(title=f"sweep: {len(planned)} runs, {len(outcomes)} run now in {wall:.1f} s")
    columns = ("task",) * tasks + ("case", "variant", "runs", "failed")
    for col in (*columns, "final fitness (mean +- std)", "run time"):
        table.add_column(col, justify="right" if col in ("runs", "failed", "run time") else "left")
    for (task, case, variant), members in groups.items():
        kept = [read_json(j.path / MANIFEST) for j in members if str(j.path) not in failed]
        done = [m for m in kept if m is not None and m.get("status") == "complete"]
        finals = [m["final_fitness_mean"] for m in done]
        seconds = sum(m.get("timings", {}).get("seconds", 0.0) for m in done)
        fitness = f"{statistics.mean(finals):+.4f}" if finals else "-"
        if len(finals) > 1:
            fitness += f" +- {statistics.stdev(finals):.4f}"
        n_failed = len(members) - len(kept)
        name = names[(task, case, variant)]
        row = (task,) * tasks + (case, name, str(len(finals)), str(n_failed))
        table.add_row(*row, fitness, f"{seconds:.1f} s")
    out.print(table)
