"""The ``coevo`` command line: run, sweep, plot, report, bench. It parses, reports and exits; the
science lives elsewhere. Bad input exits with code 2 and one line on stderr, before anything is
written."""

from __future__ import annotations

import contextlib
import re
import signal
import sys
import threading
import time
from pathlib import Path
from typing import Annotated, NoReturn

import typer
from rich.console import Console
from rich.markup import escape

from coevo import __version__, _typer

# Piped output (no terminal) gets 120 columns rather than rich's 80, so tables stay readable.
console = Console(stderr=True, highlight=False, width=None if sys.stderr.isatty() else 120)
out_console = Console(highlight=False, soft_wrap=True, width=None if sys.stdout.isatty() else 120)


def _groups_help() -> str:
    try:
        from coevo.conf_files import groups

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


def _patch_completion() -> None:
    """``--show-completion``/``--install-completion`` write for the shell detected from the
    process tree (Typer's way), else ``$SHELL``, else bash: the script is shown wherever coevo is
    started (a CI job, an IDE) rather than 'Shell not supported'."""
    import os

    import typer.completion
    from typer import _completion_shared

    detect = _completion_shared._get_shell_name

    def shell_name() -> str:
        return detect() or Path(os.environ.get("SHELL") or "bash").name

    typer.completion._get_shell_name = shell_name  # type: ignore[attr-defined]
    _completion_shared._get_shell_name = shell_name  # type: ignore[attr-defined]


_patch_completion()  # typer imported both modules already: this costs nothing

_typer.install()  # plain option values without pydantic (60-80 ms of every command)
app = typer.Typer(
    name="coevo",
    help="Hybrid behaviour co-evolution and structure learning (Farahmand et al.): run the "
    "paper's experiments, sweep them, plot them, report them.",
    no_args_is_help=True,
    add_completion=True,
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


_PLAIN = re.compile(r"[A-Za-z_][\w.]*=[\w.+-]*")  # key=value with nothing to parse in it


def _check_run_overrides(overrides: list[str]) -> None:
    """``run`` takes single values only: no sweeps, no ``seeds=``. Plain ``key=value`` words
    need no parser (Hydra's costs 0.1 s to import)."""
    plain = [o for o in overrides if _PLAIN.fullmatch(o)]
    if len(plain) == len(overrides):
        for o in plain:
            if o.split("=", 1)[0] == "seeds":
                raise UsageError(f"'{o}': seeds= is a sweep axis; use seed=N with run")
        return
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
        bool,
        typer.Option(
            "--force",
            help="Redo the run even if its folder is complete (or holds "
            "another config, or is unreadable).",
        ),
    ] = False,
    cfg: Annotated[
        bool,
        typer.Option("--cfg", help="Print the composed config and exit (Hydra's --cfg job)."),
    ] = False,
    threads: Annotated[
        int, typer.Option("--threads", "-t", min=0, help="Numba threads (0: all cores).")
    ] = 0,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")] = False,
) -> None:
    from coevo.config import ConfigError, compose, compose_with_defaults, to_dict

    overrides = list(overrides or [])
    try:
        if cfg:
            overrides = _cfg_target(overrides)
        _check_run_overrides(overrides)
        if cfg:  # the config only: no defaults to compare with, no results, no kernel
            composed = compose(overrides)
        else:  # one Hydra initialisation for the config and its case's defaults
            (composed,), defaults = compose_with_defaults([overrides], plain=True)
    except (UsageError, ConfigError) as exc:
        _fail(str(exc))
    if cfg:
        from omegaconf import OmegaConf

        out_console.print(OmegaConf.to_yaml(composed), end="", markup=False)
        return
    from coevo import results
    from coevo.jobs import RunBusy, defaults_key, make_job

    config = to_dict(composed)
    job = make_job(config, overrides, out, defaults[defaults_key(config)])
    try:
        results.check_writable(out)
    except results.ResultsError as exc:
        _fail(str(exc))
    try:
        done = _run_with_progress(job, threads, quiet, force)
    except RunBusy as exc:
        _fail(str(exc), code=1)
    except results.ResultsError as exc:
        _fail(str(exc))
    except KeyboardInterrupt:
        kept = "the run it held before" if (job.path / results.MANIFEST).exists() else "no run"
        console.print(
            f"[bold red]interrupted[/]: {escape(str(job.path))} is as it was: {kept}",
            soft_wrap=True,
        )
        raise typer.Exit(130) from None
    except OSError as exc:  # e.g. a full disk while writing the tables
        what = "the disk is full" if results.disk_full(exc) else "cannot write"
        _fail(
            f"{what} ({exc.strerror or exc}) while writing {job.path}; it is as it was before: "
            "fix that and run the same command again",
            code=1,
        )
    if not done.computed:
        _print_notes(job)
        out_console.print(f"already complete: {job.path} (use --force to redo it)")
        return
    _print_summary(job, done.manifest)


def _cfg_target(overrides: list[str]) -> list[str]:
    """Hydra spells it ``--cfg job``: drop that word (``all`` too) from the overrides."""
    words = [o for o in overrides if o in ("job", "all", "hydra")]
    if "hydra" in words:
        raise UsageError("--cfg hydra: coevo has no Hydra run config; use --cfg or --cfg job")
    return [o for o in overrides if o not in ("job", "all")]


def _print_notes(job) -> None:
    """The keys folded out of the run's identity (:mod:`coevo.effective`), one line each."""
    for note in job.notes:
        console.print(f"note: {escape(note)}; the run is the one without it", soft_wrap=True)


def _announce(job, state: str) -> None:
    """Say which keys were folded and why a folder is (re)done, before the work starts (not
    when the run is refused: then the error is the only line)."""
    from coevo import results

    _print_notes(job)

    if state == "stale":
        console.print(
            f"{escape(str(job.path))} was made by other coevo code: redoing it", soft_wrap=True
        )
    elif state in ("damaged", "mismatch", "unreadable"):
        why = results.explain(job.path, state).split("; use --force")[0]
        console.print(f"{escape(why)}: redoing it", soft_wrap=True)


@contextlib.contextmanager
def _interruptible():
    """Ctrl-C raises KeyboardInterrupt as usual and is remembered (the yielded list): one that
    lands in a callback of numba's compiler, which swallows exceptions, still stops the run, at
    the end of the generation."""
    hit: list[int] = []

    def handler(signum, frame):
        hit.append(signum)
        raise KeyboardInterrupt

    if threading.current_thread() is not threading.main_thread():
        yield hit
        return

    def unraisable(info) -> None:  # the swallowed interrupt is reported by us, not traced
        if not isinstance(info.exc_value, KeyboardInterrupt):
            hook(info)

    previous, hook = signal.signal(signal.SIGINT, handler), sys.unraisablehook
    sys.unraisablehook = unraisable
    try:
        yield hit
    finally:
        signal.signal(signal.SIGINT, previous)
        sys.unraisablehook = hook


def _run_with_progress(job, threads: int, quiet: bool, force: bool):
    """Run the job with a progress bar. Throughput, in the bar as in the summary: robot-steps
    simulated so far / wall time since the run started."""
    from coevo.jobs import execute

    def announce(state: str) -> None:
        _announce(job, state)

    with _interruptible() as hit:

        def check(row: dict) -> None:
            if hit:  # an interrupt numba's compiler swallowed: stop here
                raise KeyboardInterrupt

        if quiet:
            return execute(
                job, force=force, threads=threads or None, on_state=announce, on_generation=check
            )
        return _with_bar(job, threads, force, announce, check)


def _with_bar(job, threads, force, announce, check):
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from coevo.jobs import execute

    columns = (
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("mean {task.fields[mean]:+.3f}  best {task.fields[best]:+.3f}"),
        TextColumn("{task.fields[sps]:.1f} M robot-steps/s"),
        TimeElapsedColumn(),
    )
    progress = Progress(*columns, console=console)
    task, started, steps = None, 0.0, 0.0

    def on_state(state: str) -> None:
        nonlocal task, started
        announce(state)
        progress.start()
        g = job.config["ga"]["generations"]
        name = f"{job.config['case']} seed={job.config['seed']}"
        task = progress.add_task(name, total=g, mean=0, best=0, sps=0)
        started = time.perf_counter()

    def on_generation(row: dict) -> None:
        nonlocal steps
        check(row)
        steps += row["robot_steps_per_s"] * row["seconds"]  # this generation's robot-steps
        progress.update(
            task,
            advance=1,
            mean=row["fitness_mean"],
            best=row["fitness_best"],
            sps=steps / max(time.perf_counter() - started, 1e-9) / 1e6,
        )

    try:
        return execute(
            job, force=force, threads=threads or None, on_generation=on_generation,
            on_state=on_state,
        )  # fmt: skip
    finally:
        progress.stop()


def _print_summary(job, manifest: dict) -> None:
    t = manifest["timings"]
    out_console.print(
        f"{manifest['case']} seed={manifest['seed']}: final mean fitness "
        f"{manifest['final_fitness_mean']:+.4f}, best trial {manifest['final_fitness_best']:+.4f}; "
        f"{t['robot_steps'] / 1e6:.1f} M robot-steps in {t['seconds']:.2f} s "
        f"({t['robot_steps_per_s'] / 1e6:.1f} M robot-steps/s)"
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
    from coevo.sweep import SweepError, SweepStopped, check_scheduler, decide, plan, states_of

    if backend not in ("loky", "dask"):
        _fail(f"--backend {backend} is unknown; choose one of: loky, dask")
    if scheduler and backend != "dask":
        _fail("--scheduler needs --backend dask")
    jobs = jobs or os.cpu_count() or 1
    try:
        planned = plan(list(overrides or []), out)
    except (ConfigError, SweepError) as exc:
        _fail(str(exc))
    states = states_of(planned)
    if dry_run:
        _print_folding(planned)
        _print_plan(planned, states)
        return
    try:
        todo = decide(planned, states, force)
        results.check_writable(out)
        if scheduler:
            check_scheduler(scheduler)
    except (results.ResultsError, SweepError) as exc:
        _fail(str(exc))
    _print_folding(planned)  # only once the sweep goes ahead: a refusal is one line
    if len(todo) < len(planned):
        console.print(f"{len(planned) - len(todo)} of {len(planned)} runs already complete")
    for state in ("stale", "damaged"):
        if n := states.count(state):
            why = "were made by other coevo code" if state == "stale" else "are damaged"
            console.print(f"{n} runs {why}: redoing them")
    t0 = time.perf_counter()
    try:
        outcomes = _sweep_with_progress(todo, jobs, backend, scheduler, threads, quiet, force)
    except SweepError as exc:
        _fail(str(exc))
    except SweepStopped as exc:
        _fail(str(exc), code=1)
    wall = time.perf_counter() - t0
    failed = [o for o in outcomes if not o.ok]
    _print_sweep_summary(planned, outcomes, wall)
    computed = sum(o.computed for o in outcomes)
    out_console.print(
        f"{len(planned)} runs: {computed} computed now, {len(planned) - computed - len(failed)} "
        f"complete already or by another process, {len(failed)} failed"
    )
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


def _sweep_with_progress(todo, jobs, backend, scheduler, threads, quiet, force):
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    from coevo.sweep import execute

    def on_wait(n: int) -> None:
        console.print(f"waiting for {n} run(s) that another coevo process is writing")

    kwargs = dict(
        n_jobs=jobs, backend=backend, scheduler=scheduler, threads=threads or None, force=force,
        on_wait=on_wait,
    )  # fmt: skip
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
    """The planned runs, a row per case, variant and state, with their seeds (``0-29``) and the
    folder they go to; then the count per state."""
    from collections import Counter

    from rich.table import Table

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
        table.add_row(str(len(seeds)), case, _ranges(seeds), state, folders)
    out_console.print(table)
    counts = Counter(states)
    out_console.print(", ".join(f"{n} {s}" for s, n in sorted(counts.items())))


def _ranges(values: list[int]) -> str:
    """``0-4,7,9-11``: sorted integers as runs of consecutive ones."""
    values = sorted(set(values))
    parts, start = [], 0
    for i in range(1, len(values) + 1):
        if i == len(values) or values[i] != values[i - 1] + 1:
            a, b = values[start], values[i - 1]
            parts.append(str(a) if a == b else f"{a}-{b}")
            start = i
    return ",".join(parts)


def _print_sweep_summary(planned, outcomes, wall: float) -> None:
    """Per case (and variant): complete runs, failed runs, mean +- std of the final fitness over
    the complete runs, their summed run time."""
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
            if results.status(job.path, job.hash) != "complete":
                continue
            manifest = results.read_json(job.path / results.MANIFEST) or {}
            finals.append(manifest["final_fitness_mean"])
            seconds += manifest.get("timings", {}).get("seconds", 0.0)
        fitness = "-"
        if finals:
            fitness = f"{statistics.mean(finals):+.4f}"
            if len(finals) > 1:
                fitness += f" +- {statistics.stdev(finals):.4f}"
        table.add_row(case, var, str(len(finals)), str(failed), fitness, f"{seconds:.1f} s")
    out_console.print(table)


PLOT_HELP = (
    "Draw the paper's figures and a statistical summary from the Parquet results of every run "
    "folder below DIR (one run, a sweep, or several sweeps with variants). Damaged runs are "
    "skipped with a warning; runs made by several versions of coevo's code get a warning too "
    "(pick one with --digest)."
)
PLOT_EPILOG = (
    "\b\nWrites into DIR/figures, or <DIR>-figures beside a single run folder (or --out):\n"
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
    "  coevo plot outputs/ --digest 93f3f62c0c7e   (only the runs of one code version)\n"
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
        Path | None,
        typer.Option(
            "--out",
            "-o",
            help="Figures folder (default DIR/figures; beside a single run folder: <DIR>-figures).",
        ),
    ] = None,
    run: Annotated[
        Path | None, typer.Option("--run", help="The run folder whose champion Fig. 4 shows.")
    ] = None,
    digest: Annotated[
        str | None,
        typer.Option("--digest", help="Only runs made by this code digest (--where code_digest=)."),
    ] = None,
    dpi: Annotated[int, typer.Option("--dpi", min=30, max=600, help="PNG resolution.")] = 150,
) -> None:
    from coevo import results
    from coevo.analysis import AnalysisError
    from coevo.analysis.plot import make_figures
    from coevo.analysis.terminal import print_report

    where = [*(where or []), *([f"code_digest={digest}"] * bool(digest))]
    if out is None and any((root / n).exists() for n in (results.MANIFEST, results.CONFIG)):
        out = root.parent / f"{root.name}-figures"  # never write into a run folder
    try:
        report = make_figures(root, out=out, where=where, by=by, run=run, dpi=dpi)
    except (AnalysisError, results.ResultsError) as exc:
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


VERIFY_HELP = (
    "Check every run folder below DIR against its manifest: each file's size and SHA-256. Lists "
    "the damaged runs (the next sweep redoes them; plot skips them). Exit code 0: all complete "
    "runs intact; 1: damaged runs found; 2: bad input."
)


@app.command(help=VERIFY_HELP)
def verify(
    root: Annotated[Path, typer.Argument(metavar="DIR", help="A results folder.")],
) -> None:
    from coevo import results

    if not root.is_dir():
        _fail(f"{root} {'is not a folder' if root.exists() else 'does not exist'}")
    found = results.find_runs(root, hashes=True)
    if not (found.complete or found.damaged or found.other):
        _fail(f"no run folders under {root} (looked for <case>/seed=<k>/ folders)")
    for path, why in found.damaged:
        out_console.print(f"damaged: {path}: {why}", markup=False)
    unchecked = sum(not isinstance(r.manifest.get("files"), dict) for r in found.complete)
    note = f" ({unchecked} made by older coevo record no hashes)" if unchecked else ""
    out_console.print(
        f"{len(found.complete)} complete runs intact{note}, {len(found.damaged)} damaged, "
        f"{len(found.other)} incomplete or failed"
    )
    if found.damaged:
        console.print("damaged runs found: run the same sweep again to redo them")
        raise typer.Exit(1)


@app.command(help="Measure the kernel, a paper-size run and the speed-up over the reference.")
def bench(
    repeats: Annotated[int, typer.Option("--repeats", "-r", min=1, help="Timed repeats.")] = 5,
    sweep: Annotated[
        bool, typer.Option("--sweep", help="Also time the paper's full sweep (4 x 30 runs).")
    ] = False,
    seeds: Annotated[int, typer.Option("--seeds", min=1, help="Seeds of the timed sweep.")] = 30,
    plot: Annotated[
        bool,
        typer.Option("--plot", help="Also time coevo plot and report of the paper's 120 runs."),
    ] = False,
    plot_tree: Annotated[
        Path | None,
        typer.Option("--plot-tree", help="Time plot and report of this tree (implies --plot)."),
    ] = None,
) -> None:
    from coevo import bench as b

    try:
        b.main(
            repeats=repeats,
            sweep=sweep,
            seeds=seeds,
            console=out_console,
            plot=plot,
            plot_tree=plot_tree,
        )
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
        code = 130
    code = code if isinstance(code, int) else 0
    if code == 130:  # interrupted and reported: leave at once. The interpreter's shutdown can
        # otherwise still die of the signal (exit status -2 instead of 130), as seen after numba
        import os

        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(130)
    sys.exit(code)


def entry() -> NoReturn:
    """The console script (and ``python -m coevo.cli``): :func:`main`, then :func:`_leave`."""
    code: object = 0
    try:
        main()
    except SystemExit as exc:
        code = exc.code
    except OSError as exc:  # e.g. the output on a full disk: one line, not a traceback
        with contextlib.suppress(OSError, ValueError):
            print(f"error: cannot go on: {exc.strerror or exc}", file=sys.stderr, flush=True)
        code = 1
    if code is not None and not isinstance(code, int):  # sys.exit("message"), as Python does
        print(code, file=sys.stderr)
        code = 1
    _leave(code or 0)


def _leave(code: int) -> NoReturn:
    """Exit with ``code`` the way the interpreter does, but for its teardown of every module
    (0.2 s once numba is loaded): flush the streams, run threading's exit hooks and wait for the
    non-daemon threads (joblib's executors stop their workers there), run the atexit handlers
    (coverage, temporary folders, ...), then leave. Where these hooks are not there (not
    CPython), exit the ordinary way."""
    import atexit
    import os

    shutdown = getattr(threading, "_shutdown", None)
    run_exitfuncs = getattr(atexit, "_run_exitfuncs", None)
    if shutdown is None or run_exitfuncs is None:
        sys.exit(code)
    flushed = _flush()
    if code == 0:
        _stop_idle_workers()
    shutdown()
    run_exitfuncs()
    flushed = _flush() and flushed
    os._exit(code if flushed or code else 120)  # 120: what Python exits with when it cannot


def _flush() -> bool:
    """Flush stdout and stderr; False if one cannot be (a closed pipe, a full disk)."""
    ok = True
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            ok = False
    return ok


def _stop_idle_workers() -> None:
    """After a command that succeeded, joblib's loky workers (kept for reuse) have no work left:
    stop them at once instead of waiting for each to tear its interpreter down (0.2 s once numba
    is loaded). After a failure they stop the ordinary way, finishing what they hold."""
    loky = sys.modules.get("joblib.externals.loky.reusable_executor")
    executor = getattr(loky, "_executor", None)
    if executor is not None:
        executor.shutdown(wait=True, kill_workers=True)


if __name__ == "__main__":
    entry()
