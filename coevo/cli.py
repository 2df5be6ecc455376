"""The ``coevo`` command line: run, sweep, plot, bench. It parses, reports and exits; the science
lives elsewhere. Bad input exits with code 2 and one line on stderr, before anything is written."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from coevo import __version__

console = Console(stderr=True, highlight=False)
out_console = Console(highlight=False, soft_wrap=True)


def _groups_help() -> str:
    try:
        from coevo.config import groups

        lines = [f"  {g}: {', '.join(opts)}" for g, opts in groups().items()]
    except Exception:  # the help must render even when conf/ is broken
        return ""
    return "\n\nConfig groups (group=option):\n\n" + "\n\n".join(lines)


RUN_HELP = (
    "Run one experiment and write its folder under --out.\n\n"
    "OVERRIDES use Hydra's grammar: key=value for any config key, group=option for a config "
    "group."
)
RUN_EPILOG = (
    "Examples:\n\n"
    "  coevo run case=evolve_learn\n\n"
    "  coevo run case=hand_learn seed=3 ga.generations=10 structure.search=exact\n\n"
    "  coevo run case=evolve_fixed --cfg      (print the composed config, run nothing)"
    + _groups_help()
)

app = typer.Typer(
    name="coevo",
    help="Hybrid behaviour co-evolution and structure learning (Farahmand et al.): run the "
    "paper's experiments, sweep them, plot them.",
    no_args_is_help=True,
    add_completion=False,
    rich_markup_mode=None,
    context_settings={"help_option_names": ["-h", "--help"]},
)


class UsageError(Exception):
    """Bad input: reported in one line, exit code 2."""


def _fail(message: str, code: int = 2) -> None:
    console.print(f"[bold red]error:[/] {message}", soft_wrap=True)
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
    from coevo.jobs import make_job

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
    job = make_job(to_dict(composed), overrides, out)
    state = results.status(job.path, job.hash)
    if state == "complete" and not force:
        out_console.print(f"already complete: {job.path} (use --force to redo it)")
        return
    if state == "mismatch" and not force:
        _fail(f"{job.path} holds the results of another config; use --force to replace them")
    try:
        results.check_writable(out)
    except results.ResultsError as exc:
        _fail(str(exc))
    manifest = _run_with_progress(job, threads, quiet)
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


@app.command(help="Measure the kernel, a paper-size run and the speed-up over the reference.")
def bench(
    repeats: Annotated[int, typer.Option("--repeats", "-r", min=1, help="Timed repeats.")] = 5,
    sweep: Annotated[
        bool, typer.Option("--sweep", help="Also time the paper's full sweep (4 x 30 runs).")
    ] = False,
    seeds: Annotated[int, typer.Option("--seeds", min=1, help="Seeds of the timed sweep.")] = 30,
) -> None:
    from coevo import bench as b

    b.main(repeats=repeats, sweep=sweep, seeds=seeds, console=out_console)


def main() -> None:
    """Console-script entry point."""
    try:
        app()
    except KeyboardInterrupt:
        console.print("[bold red]interrupted[/]")
        sys.exit(130)


if __name__ == "__main__":
    main()
