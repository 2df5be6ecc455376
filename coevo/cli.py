"""The ``coevo`` command line: run, sweep, plot, report, bench. It parses, reports and exits; the
science lives elsewhere. Bad input exits with code 2 and one line on stderr, before anything is
written."""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Annotated, NoReturn

import typer
from rich.console import Console
from rich.markup import escape

from coevo import __version__

# Piped output (no terminal) gets 120 columns rather than rich's 80, so tables stay readable.
console = Console(stderr=True, highlight=False, width=None if sys.stderr.isatty() else 120)
out_console = Console(highlight=False, soft_wrap=True, width=None if sys.stdout.isatty() else 120)


def _groups_help() -> str:
    try:
        from coevo.config import groups

        lines = [f"  {g}: {', '.join(opts)}" for g, opts in groups().items()]
    except Exception:  # the help must render even when conf/ is broken
        return ""
    return "\n\n\b\nConfig groups (group=option):\n" + "\n".join(lines)


RUN_HELP = (
    "Run one experiment and write its folder under --out.\n\n"
    "OVERRIDES use Hydra's grammar: key=value for any config key, group=option for a config "
    "group. Print the composed config, with every key, using --cfg."
)
RUN_EPILOG = (
    "\b\nExamples:\n"
    "  coevo run case=evolve_learn\n"
    "  coevo run case=hand_learn seed=3 ga.generations=10 structure.search=exact\n"
    "  coevo run case=evolve_fixed --cfg     (print the composed config, run nothing)"
    + _groups_help()
)

app = typer.Typer(
    name="coevo",
    help="Hybrid behaviour co-evolution and structure learning (Farahmand et al.): run the "
    "paper's experiments, sweep them, plot them, report them.",
    no_args_is_help=True,
    add_completion=False,
    rich_markup_mode=None,
    context_settings={"help_option_names": ["-h", "--help"]},
)


class UsageError(Exception):
    """Bad input: reported in one line, exit code 2."""


def _fail(message: str, code: int = 2) -> NoReturn:
    console.print(f"[bold red]error:[/] {escape(message)}", soft_wrap=True)
    raise typer.Exit(code)


def _version(value: bool) -> None:
    if value:
        out_console.print(f"coevo {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Show the version.")
    ] = False,
) -> None:
    pass


def _check_run_overrides(overrides: list[str]) -> None:
    """``run`` takes single values only: no sweeps, no ``seeds=``."""
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import OverrideParseException

    try:
        parsed = OverridesParser.create().parse_overrides(overrides)
    except OverrideParseException as exc:
        raise UsageError(" ".join(str(exc).split())) from None
    for o in parsed:
        if o.key_or_group == "seeds":
            raise UsageError(f"'{o.input_line}': seeds= is a sweep axis; use seed=N with run")
        if o.is_sweep_override():
            raise UsageError(
                f"'{o.input_line}' is a sweep; run takes one value per key (use coevo sweep)"
            )


@app.command(help=RUN_HELP, epilog=RUN_EPILOG)
def run(
    overrides: Annotated[
        list[str] | None, typer.Argument(help="Hydra overrides, e.g. case=hand_fixed seed=3")
    ] = None,
    out: Annotated[Path, typer.Option("--out", "-o", help="Results folder.")] = Path("outputs"),
    force: Annotated[
        bool, typer.Option("--force", help="Redo the run even if its folder is complete.")
    ] = False,
    cfg: Annotated[
        bool, typer.Option("--cfg", help="Print the composed config and exit (like Hydra's).")
    ] = False,
    threads: Annotated[
        int, typer.Option("--threads", "-t", min=0, help="Numba threads (0: all cores).")
    ] = 0,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")] = False,
) -> None:
    from coevo import results
    from coevo.config import ConfigError, compose, to_dict
    from coevo.jobs import RunBusy, case_defaults, defaults_key, make_job

    overrides = list(overrides or [])
    try:
        _check_run_overrides(overrides)
        composed = compose(overrides)
    except (UsageError, ConfigError) as exc:
        _fail(str(exc))
    if cfg:
        from omegaconf import OmegaConf

        out_console.print(OmegaConf.to_yaml(composed), end="", markup=False)
        return
    config = to_dict(composed)
    key = defaults_key(config)
    job = make_job(config, overrides, out, case_defaults([key])[key])
    for note in job.notes:
        console.print(f"note: {escape(note)}; the run is the one without it", soft_wrap=True)
    state = results.status(job.path, job.hash)
    if state == "complete" and not force:
        out_console.print(f"already complete: {job.path} (use --force to redo it)")
        return
    if state == "mismatch" and not force:
        _fail(f"{job.path} holds the results of another config; use --force to replace them")
    if state == "stale":
        console.print(f"{job.path} was made by other coevo code: redoing it")
    try:
        results.check_writable(out)
    except results.ResultsError as exc:
        _fail(str(exc))
    try:
        manifest = _run_with_progress(job, threads, quiet)
    except RunBusy as exc:
        _fail(str(exc), code=1)
    _print_summary(job, manifest)


def _run_with_progress(job, threads: int, quiet: bool) -> dict:
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from coevo.jobs import execute

    if quiet:
        return execute(job, threads=threads or None)
    columns = (
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("mean {task.fields[mean]:+.3f}  best {task.fields[best]:+.3f}"),
        TextColumn("{task.fields[sps]:.1f} M robot-steps/s"),
        TimeElapsedColumn(),
    )
    with Progress(*columns, console=console) as progress:
        g = job.config["ga"]["generations"]
        task = progress.add_task(
            f"{job.config['case']} seed={job.config['seed']}", total=g, mean=0, best=0, sps=0
        )

        def on_generation(row: dict) -> None:
            progress.update(
                task,
                advance=1,
                mean=row["fitness_mean"],
                best=row["fitness_best"],
                sps=row["robot_steps_per_s"] / 1e6,
            )

        return execute(job, threads=threads or None, on_generation=on_generation)


def _print_summary(job, manifest: dict) -> None:
    t = manifest["timings"]
    out_console.print(
        f"{manifest['case']} seed={manifest['seed']}: final mean fitness "
        f"{manifest['final_fitness_mean']:+.4f}, best trial {manifest['final_fitness_best']:+.4f}; "
        f"{t['robot_steps'] / 1e6:.1f} M robot-steps in {t['seconds']:.2f} s "
        f"({t['robot_steps_per_s'] / 1e6:.0f} M/s)"
    )
    out_console.print(f"results: {job.path}")


SWEEP_HELP = (
    "Run a grid of experiments over joblib workers; re-running resumes.\n\n"
    "OVERRIDES use Hydra's sweep grammar: case=evolve_learn,hand_fixed  seed=range(0,30)  "
    "ga.population=20,40. seeds=A-B (inclusive) or seeds=A,B,C is a seed axis. With no case= "
    "the sweep runs all four cases. Every run is composed and checked before any starts; runs "
    "already complete (same config) are skipped, incomplete or failed ones are redone."
)
SWEEP_EPILOG = (
    "\b\nExamples:\n"
    "  coevo sweep seeds=0-29                  (the paper: 4 cases x 30 seeds)\n"
    "  coevo sweep case=evolve_learn seeds=0-9 structure.search=stochastic,exact\n"
    "  coevo sweep seeds=0-29 --dry-run        (list the runs and their state)\n"
    "  coevo sweep seeds=0-29 --backend dask --scheduler tcp://10.0.0.5:8786" + _groups_help()
)


@app.command(help=SWEEP_HELP, epilog=SWEEP_EPILOG)
def sweep(
    overrides: Annotated[
        list[str] | None, typer.Argument(help="Hydra sweep overrides, e.g. seeds=0-29")
    ] = None,
    out: Annotated[Path, typer.Option("--out", "-o", help="Results folder.")] = Path("outputs"),
    jobs: Annotated[
        int, typer.Option("--jobs", "-j", min=0, help="Parallel workers (0: all cores).")
    ] = 0,
    backend: Annotated[
        str, typer.Option("--backend", "-b", help="joblib backend: loky or dask.")
    ] = "loky",
    scheduler: Annotated[
        str | None,
        typer.Option("--scheduler", help="Dask scheduler address (with --backend dask)."),
    ] = None,
    threads: Annotated[
        int, typer.Option("--threads", "-t", min=0, help="Numba threads per worker (0: auto).")
    ] = 0,
    dry_run: Annotated[
        bool, typer.Option("--dry-run", "-n", help="List the runs and their state; run nothing.")
    ] = False,
    force: Annotated[
        bool, typer.Option("--force", help="Redo every run, complete or not.")
    ] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")] = False,
) -> None:
    import os

    from coevo import results
    from coevo.config import ConfigError
    from coevo.sweep import SweepError, check_scheduler, plan

    if backend not in ("loky", "dask"):
        _fail(f"--backend {backend} is unknown; choose one of: loky, dask")
    if scheduler and backend != "dask":
        _fail("--scheduler needs --backend dask")
    jobs = jobs or os.cpu_count() or 1
    try:
        planned = plan(list(overrides or []), out)
    except (ConfigError, SweepError) as exc:
        _fail(str(exc))
    _print_folding(planned)
    states = [results.status(j.path, j.hash) for j in planned]
    if dry_run:
        _print_plan(planned, states)
        return
    clash = next((j for j, s in zip(planned, states, strict=True) if s == "mismatch"), None)
    if clash is not None and not force:
        _fail(f"{clash.path} holds the results of another config; use --force or another --out")
    try:
        results.check_writable(out)
        if scheduler:
            check_scheduler(scheduler)
    except (results.ResultsError, SweepError) as exc:
        _fail(str(exc))
    todo = [j for j, s in zip(planned, states, strict=True) if force or s != "complete"]
    if len(todo) < len(planned):
        console.print(f"{len(planned) - len(todo)} of {len(planned)} runs already complete")
    if stale := states.count("stale"):
        console.print(f"{stale} runs were made by other coevo code: redoing them")
    t0 = time.perf_counter()
    try:
        outcomes = _sweep_with_progress(todo, jobs, backend, scheduler, threads, quiet)
    except SweepError as exc:
        _fail(str(exc))
    wall = time.perf_counter() - t0
    failed = [o for o in outcomes if not o.ok]
    _print_sweep_summary(planned, outcomes, wall)
    for o in failed:
        console.print(
            f"[bold red]failed:[/] {escape(f'{o.label}: {o.error} ({o.path})')}", soft_wrap=True
        )
    if failed:
        console.print(f"{len(failed)} run(s) failed; run the same command again to retry them")
        raise typer.Exit(1)


def _print_folding(planned) -> None:
    """Say which keys were folded out of the runs' identity, once each, and how many planned runs
    that merged."""
    notes = sorted({note for job in planned for note in job.notes})
    for note in notes:
        console.print(f"note: {escape(note)}", soft_wrap=True)
    total = sum(job.planned for job in planned)
    if total > len(planned):
        console.print(
            f"{total} planned runs fold into {len(planned)} distinct runs "
            "(keys a case ignores do not make a new run)"
        )


def _sweep_with_progress(todo, jobs, backend, scheduler, threads, quiet):
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    from coevo.sweep import execute

    kwargs = dict(n_jobs=jobs, backend=backend, scheduler=scheduler, threads=threads or None)
    if quiet or not todo:
        try:
            return execute(todo, **kwargs)
        except KeyboardInterrupt:
            _interrupted(todo)
    columns = (
        TextColumn("[bold]sweep"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("failed {task.fields[failed]}"),
        TextColumn("eta"),
        TimeRemainingColumn(),
        TimeElapsedColumn(),
    )
    with Progress(*columns, console=console) as progress:
        task = progress.add_task("sweep", total=len(todo), failed=0)
        failures = 0

        def on_outcome(outcome) -> None:
            nonlocal failures
            failures += not outcome.ok
            progress.update(task, advance=1, failed=failures)

        try:
            return execute(todo, on_outcome=on_outcome, **kwargs)
        except KeyboardInterrupt:
            progress.stop()
            _interrupted(todo)


def _interrupted(todo) -> NoReturn:
    from coevo import results

    done = sum(results.status(j.path, j.hash) == "complete" for j in todo)
    console.print(
        f"[bold red]interrupted[/]: {done} of {len(todo)} runs finished and kept; "
        "run the same command again to resume"
    )
    raise typer.Exit(130)


def _print_plan(planned, states) -> None:
    from collections import Counter

    from rich.table import Table

    table = Table(title=f"{len(planned)} runs")
    for col in ("#", "case", "seed", "variant", "state", "folder"):
        table.add_column(col)
    for i, (job, state) in enumerate(zip(planned, states, strict=True)):
        rest = job.variant or ""
        table.add_row(
            str(i), job.config["case"], str(job.config["seed"]), rest, state, str(job.path)
        )
    out_console.print(table)
    counts = Counter(states)
    out_console.print(", ".join(f"{n} {s}" for s, n in sorted(counts.items())))


def _print_sweep_summary(planned, outcomes, wall: float) -> None:
    """Per case (and variant): runs, failures, mean final fitness over seeds, time."""
    import statistics

    from rich.table import Table

    from coevo import results

    by_path = {o.path: o for o in outcomes}
    groups: dict[tuple[str, str], list] = {}
    for job in planned:
        key = (job.config["case"], job.variant or "")
        groups.setdefault(key, []).append(job)
    table = Table(title=f"sweep: {len(planned)} runs, {len(outcomes)} run now in {wall:.1f} s")
    for col in ("case", "variant", "runs", "failed", "final fitness (mean +- std)", "run time"):
        table.add_column(col, justify="right" if col in ("runs", "failed", "run time") else "left")
    for (case, var), members in groups.items():
        finals, seconds, failed = [], 0.0, 0
        for job in members:
            o = by_path.get(str(job.path))
            if o is not None and not o.ok:
                failed += 1
                continue
            manifest = results.read_json(job.path / results.MANIFEST) or {}
            if "final_fitness_mean" in manifest:
                finals.append(manifest["final_fitness_mean"])
                seconds += manifest.get("timings", {}).get("seconds", 0.0)
        spread = statistics.stdev(finals) if len(finals) > 1 else 0.0
        fitness = f"{statistics.mean(finals):+.4f} +- {spread:.4f}" if finals else "-"
        table.add_row(case, var, str(len(members)), str(failed), fitness, f"{seconds:.1f} s")
    out_console.print(table)


PLOT_HELP = (
    "Draw the paper's figures and a statistical summary from the Parquet results of every run "
    "folder below DIR (one run, a sweep, or several sweeps with variants)."
)
PLOT_EPILOG = (
    "\b\nWrites into DIR/figures (or --out):\n"
    "  fig3_fitness.png/.svg      Fig. 3: mean fitness over generations; a panel per variant\n"
    "  final_fitness.png/.svg     final fitness of every group: seeds, mean, 95 % CI\n"
    "  fig4_trajectory.png/.svg   Fig. 4: one episode of a champion (--run, or the best seed)\n"
    "  structures.png/.svg        learned structures: layers x behaviours, next to the hand one\n"
    "  mutation_rates.png/.svg    p_hard and p_soft over generations\n"
    "  summary.csv, comparisons.csv\n"
    "\b\nExamples:\n"
    "  coevo plot outputs/\n"
    "  coevo plot outputs/ --where structure.search=exact --where case=hand_learn\n"
    "  coevo plot outputs/ --by case          (a panel per case, its variants in it)\n"
    "  coevo plot outputs/ --run outputs/evolve_learn/seed=3 --out figures/"
)
WHERE_HELP = (
    "Only runs with KEY=VALUE: a config key (structure.search, ga.p_hard ...), task, case, "
    "variant, seed or code_digest. Repeat to require several."
)
BY_HELP = (
    "Panels of Fig. 3: variant (a panel per variant, the cases in it), case (a panel per case, "
    "its variants in it), none, or a config key (a panel per value)."
)


@app.command(help=PLOT_HELP, epilog=PLOT_EPILOG)
def plot(
    root: Annotated[
        Path, typer.Argument(metavar="DIR", help="A results folder (any tree of run folders).")
    ],
    where: Annotated[
        list[str] | None, typer.Option("--where", "-w", metavar="KEY=VALUE", help=WHERE_HELP)
    ] = None,
    by: Annotated[str, typer.Option("--by", metavar="KEY", help=BY_HELP)] = "variant",
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Figures folder (default DIR/figures).")
    ] = None,
    run: Annotated[
        Path | None, typer.Option("--run", help="The run folder whose champion Fig. 4 shows.")
    ] = None,
    dpi: Annotated[int, typer.Option("--dpi", min=30, max=600, help="PNG resolution.")] = 150,
) -> None:
    from coevo.analysis import AnalysisError
    from coevo.analysis.plot import make_figures
    from coevo.analysis.terminal import print_report

    try:
        report = make_figures(root, out=out, where=where or (), by=by, run=run, dpi=dpi)
    except AnalysisError as exc:
        _fail(str(exc))
    print_report(report, out_console, warn=console)


OPTIMUM_HELP = (
    "The yardstick: the best trial fitness (eq 13) any behaviour set reaches under a config, by "
    "exhaustive search over every combination of greedy activity tables (or a large uniform "
    "sample when there are too many), screened on common draws, then the best re-evaluated on "
    "fresh draws until the winner's standard error is below --target-se. Writes "
    "DIR/optimum.json and DIR/optimum.parquet.\n\n"
    "OVERRIDES as for run: the case (or structure.*) picks a fixed or a learned structure, "
    "simulator=NAME the task; seed=N the draws."
)
OPTIMUM_EPILOG = (
    "\b\nExamples:\n"
    "  coevo optimum case=evolve_fixed --out outputs/optimum/fixed\n"
    "  coevo optimum case=evolve_learn --out outputs/optimum/learned\n"
    "  coevo optimum simulator=navigation case=hand_fixed --out outputs/optimum/navigation"
)


@app.command(help=OPTIMUM_HELP, epilog=OPTIMUM_EPILOG)
def optimum(
    overrides: Annotated[
        list[str] | None, typer.Argument(help="Hydra overrides, e.g. case=evolve_fixed")
    ] = None,
    out: Annotated[
        Path, typer.Option("--out", "-o", help="Folder for optimum.json/.parquet.")
    ] = ...,
    screen_trials: Annotated[
        int | None, typer.Option(help="Lifetimes per set in the screen [fixed 8, learned 1].")
    ] = None,
    refine: Annotated[int, typer.Option(help="Classes kept after the screen.")] = 4096,
    refine_trials: Annotated[
        int | None, typer.Option(help="Lifetimes per class in the refine stage [64, 16].")
    ] = None,
    top: Annotated[int, typer.Option(help="Classes kept after the refine stage.")] = 256,
    select_trials: Annotated[
        int | None, typer.Option(help="Lifetimes per class in the select stage [512, 128].")
    ] = None,
    target_se: Annotated[float, typer.Option(help="The winner's standard error, at most.")] = 0.001,
    max_trials: Annotated[
        int, typer.Option(help="The confirm stage's lifetimes, at most.")
    ] = 400_000,
    exhaustive_limit: Annotated[
        int, typer.Option(help="Search every set when there are at most this many.")
    ] = 2**22,
    sample: Annotated[int, typer.Option(help="Otherwise, sets drawn uniformly.")] = 2**20,
    force: Annotated[bool, typer.Option("--force", help="Redo it even if DIR holds it.")] = False,
    threads: Annotated[
        int, typer.Option("--threads", "-t", min=0, help="Numba threads (0: all cores).")
    ] = 0,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")] = False,
) -> None:
    from dataclasses import asdict

    from coevo import code_digest, results
    from coevo.config import ConfigError, compose, to_config, to_dict
    from coevo.optimum import JSON_NAME, OptimumError, Procedure

    overrides = list(overrides or [])
    proc = Procedure(
        screen_trials=screen_trials,
        refine=refine,
        refine_trials=refine_trials,
        top=top,
        select_trials=select_trials,
        target_se=target_se,
        max_trials=max_trials,
        exhaustive_limit=exhaustive_limit,
        sample=sample,
    )
    try:
        _check_run_overrides(overrides)
        composed = compose(overrides)
        cfg = to_config(composed)
        proc = proc.resolved(cfg.structure.mode.value == "learned")
        proc.check()
        results.check_writable(out)
    except (UsageError, ConfigError, OptimumError, results.ResultsError) as exc:
        _fail(str(exc))
    config = to_dict(composed)
    existing = results.read_json(out / JSON_NAME)
    if existing is not None and not force:
        same = existing.get("config") == config and existing.get("procedure") == asdict(proc)
        if same and existing.get("code_digest") == code_digest():
            out_console.print(f"already complete: {out / JSON_NAME} (use --force to redo it)")
            return
        if not same:
            _fail(
                f"{out / JSON_NAME} holds the optimum of another config or other options; "
                "use --force or another --out"
            )
        console.print(f"{out / JSON_NAME} was made by other coevo code: redoing it")
    if threads:
        from coevo.lifetime import set_threads

        set_threads(threads)
    summary = _optimum_with_progress(cfg, proc, out, quiet)
    _print_optimum(summary, out)


def _optimum_with_progress(cfg, proc, out: Path, quiet: bool) -> dict:
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    from coevo import optimum

    if quiet:
        result = optimum.search(cfg, proc)
    else:
        columns = (
            TextColumn("[bold]{task.description:<8}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("eta"),
            TimeRemainingColumn(),
            TimeElapsedColumn(),
        )
        with Progress(*columns, console=console) as progress:
            bars: dict[str, int] = {}

            def on_progress(stage: str, done: int, total: int) -> None:
                if stage not in bars:
                    bars[stage] = progress.add_task(stage, total=total)
                progress.update(bars[stage], completed=done, total=total)

            result = optimum.search(cfg, proc, on_progress)
    optimum.write(out, result)
    return result.summary


def _print_optimum(s: dict, out: Path) -> None:
    how = "every" if s["exhaustive"] else "a uniform sample of"
    out_console.print(
        f"optimum of {s['task']} ({s['structure_mode']} structure): {s['best_fitness']:+.4f} "
        f"+- {s['best_se']:.4f} (SE, {s['best_trials']} fresh lifetimes); hand set "
        f"{s['hand_fitness']:+.4f}, best - hand {s['best_minus_hand']:+.4f} +- "
        f"{s['best_minus_hand_se']:.4f}"
    )
    out_console.print(
        f"searched {how} {s['sets_searched']:,} behaviour sets ({s['phenotype_classes']:,} "
        f"classes) in {s['seconds']:.1f} s, {s['robot_steps'] / 1e9:.2f} G robot-steps"
    )
    for name, table in s["best_behaviours"].items():
        out_console.print(f"  {name}: {''.join(map(str, table))}")
    out_console.print(f"results: {out / 'optimum.json'}")


TASKS_HELP = (
    "List the tasks coevo can run: built in, and from installed packages (entry-point group "
    "coevo.tasks; see docs/adding-a-task.md). With --check, run each task's conformance check: "
    "its description, and its kernel against its plain reference in the four cases."
)


@app.command("tasks", help=TASKS_HELP)
def tasks_command(
    name: Annotated[str | None, typer.Argument(help="Only this task.")] = None,
    check: Annotated[bool, typer.Option("--check", help="Run the conformance check.")] = False,
) -> None:
    import math

    from rich.table import Table

    from coevo import tasks

    names = tasks.names() if name is None else [name]
    table = Table(title="coevo tasks")
    columns = ["task", "robots", "behaviours", "structures", "defined in", "description"]
    for col in [*columns, *(["check"] if check else [])]:
        table.add_column(col)
    failed = 0
    for task_name in names:
        try:
            task = tasks.get(task_name)
        except tasks.TaskError as exc:
            if name is not None:
                _fail(str(exc))
            table.add_row(task_name, "", "", "", "", escape(str(exc)), *(["failed"] * check))
            failed += 1
            continue
        row = [
            task.name,
            str(task.robots),
            ", ".join(task.behaviours),
            str(math.factorial(task.n)),
            task.params.__module__,
            task.description,
        ]
        if check:
            from coevo.tasks.check import check_task

            problems = check_task(task)
            failed += bool(problems)
            row.append("[green]ok[/]" if not problems else escape("; ".join(problems)))
        table.add_row(*row)
    out_console.print(table)
    if failed:
        raise typer.Exit(1)


REPORT_HELP = (
    "Write one self-contained HTML page of the results below DIR, to send to a colleague: the "
    "figures, the summary and the comparisons, each group's config and how it differs from the "
    "paper's defaults, code digests, and the commands that reproduce the runs."
)


@app.command(help=REPORT_HELP)
def report(
    root: Annotated[
        Path, typer.Argument(metavar="DIR", help="A results folder (any tree of run folders).")
    ],
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="The HTML file (default DIR/report.html).")
    ] = None,
    where: Annotated[
        list[str] | None, typer.Option("--where", "-w", metavar="KEY=VALUE", help=WHERE_HELP)
    ] = None,
    by: Annotated[str, typer.Option("--by", metavar="KEY", help=BY_HELP)] = "variant",
    run: Annotated[
        Path | None, typer.Option("--run", help="The run folder whose champion Fig. 4 shows.")
    ] = None,
    dpi: Annotated[int, typer.Option("--dpi", min=30, max=300, help="Figure resolution.")] = 90,
) -> None:
    from coevo.analysis import AnalysisError
    from coevo.analysis.report import write_report

    try:
        path = write_report(root, out=out, where=where or (), by=by, run=run, dpi=dpi)
    except AnalysisError as exc:
        _fail(str(exc))
    out_console.print(f"report: {path}")


@app.command(help="Measure the kernel, a paper-size run and the speed-up over the reference.")
def bench(
    repeats: Annotated[int, typer.Option("--repeats", "-r", min=1, help="Timed repeats.")] = 5,
    sweep: Annotated[
        bool, typer.Option("--sweep", help="Also time the paper's full sweep (4 x 30 runs).")
    ] = False,
    seeds: Annotated[int, typer.Option("--seeds", min=1, help="Seeds of the timed sweep.")] = 30,
) -> None:
    from coevo import bench as b

    try:
        b.main(repeats=repeats, sweep=sweep, seeds=seeds, console=out_console)
    except b.BenchError as exc:
        _fail(str(exc), code=1)


def main() -> None:
    """Console-script entry point: click's usage errors also become one line, exit code 2."""
    try:
        code = app(standalone_mode=False)
    except typer.TyperException as exc:  # click's (vendored by typer) usage and parameter errors
        if type(exc).__name__ == "NoArgsIsHelpError":
            out_console.print(exc.format_message(), markup=False)
            sys.exit(0)
        ctx = getattr(exc, "ctx", None)
        hint = f" (see {ctx.command_path} --help)" if ctx is not None else ""
        console.print(f"[bold red]error:[/] {escape(exc.format_message())}{hint}", soft_wrap=True)
        sys.exit(getattr(exc, "exit_code", 2))
    except (KeyboardInterrupt, typer.Abort):
        console.print("[bold red]interrupted[/]")
        sys.exit(130)
    sys.exit(code if isinstance(code, int) else 0)


if __name__ == "__main__":
    main()
