"""``coevo run``: one experiment into its run folder."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape

from coevo.cli.common import Quiet, Threads, err, fail, interruptible, note, out, progress
from coevo.errors import ConfigError

HELP = (
    "Run one experiment and write its folder under --out.\n\n"
    "OVERRIDES use Hydra's grammar: key=value for any config key, group=option for a config "
    "group. Print the config that runs, with every key, using --cfg."
)
EPILOG = (
    "\b\nExamples:\n"
    "  coevo run case=evolve_learn\n"
    "  coevo run case=hand_learn seed=3 ga.generations=10 structure.search=exact\n"
    "  coevo run case=evolve_fixed --cfg     (print the config that runs, run nothing)"
)
OVERRIDES_HELP = "Hydra overrides, e.g. case=hand_fixed seed=3"
FORCE_HELP = (
    "Redo the run even if its folder is complete (or holds another config, or is unreadable)."
)


def cfg_words(overrides: list[str]) -> list[str]:
    """Hydra spells it ``--cfg job``: drop that word (``all`` too) from the overrides."""
    if "hydra" in overrides:
        raise ConfigError("--cfg hydra: coevo has no Hydra run config; use --cfg or --cfg job")
    return [o for o in overrides if o not in ("job", "all")]


def print_config(job) -> None:
    """The effective config (what runs and what config.yaml records), the folded keys noted."""
    from coevo.results.durable import dump_yaml

    lines = ["# the config that runs (coevo/config/effective.py): keys the case ignores are"]
    lines.append("# folded to its defaults")
    lines += [f"# folded: {n}" for n in job.notes]
    out.print("\n".join(lines), markup=False)
    out.print(dump_yaml(job.config), end="", markup=False)


def command(
    overrides: Annotated[list[str] | None, typer.Argument(help=OVERRIDES_HELP)] = None,
    out_dir: Annotated[Path, typer.Option("--out", "-o", help="Results folder.")] = Path("outputs"),
    force: Annotated[bool, typer.Option("--force", help=FORCE_HELP)] = False,
    cfg: Annotated[
        bool, typer.Option("--cfg", help="Print the config that runs and exit (Hydra's --cfg job).")
    ] = False,
    threads: Threads = 0,
    quiet: Quiet = False,
) -> None:
    from coevo import api
    from coevo.results import MANIFEST
    from coevo.results.durable import check_writable, disk_full

    words = cfg_words(overrides or []) if cfg else overrides or []
    job = api.plan_run(words, out_dir)
    if cfg:
        print_config(job)
        return
    check_writable(out_dir)
    try:
        done = work(job, force, threads, quiet)
    except KeyboardInterrupt:
        kept = "the run it held before" if (job.path / MANIFEST).exists() else "no run"
        err.print(f"[bold red]interrupted[/]: {escape(str(job.path))} is as it was: {kept}")
        raise typer.Exit(130) from None
    except OSError as exc:  # e.g. a full disk while writing the tables
        what = "the disk is full" if disk_full(exc) else "cannot write"
        fail(f"{what} ({exc.strerror or exc}) while writing {job.path}; it is as it was before: "
             "fix that and run the same command again", code=1)  # fmt: skip
    if not done.computed:
        announce(job, "complete")
        out.print(f"already complete: {job.path} (use --force to redo it)")
        return
    summary(job, done.manifest)


class Throughput:
    """The progress bar's robot-steps/s: the robot-steps so far over the wall time since the
    run's clock started, the quantity of the summary (docs/commands.md). That clock starts after
    the kernel is compiled or loaded: here at the first generation less its own ``seconds``, so
    neither a compile nor the kernel's load counts (they made the bar 4x slower than the
    summary for a short run)."""

    def __init__(self) -> None:
        self.steps: float = 0.0
        self.started: float | None = None

    def add(self, row: dict, now: float) -> float:
        """The rate, in M robot-steps/s, once the generation ``row`` is done at time ``now``."""
        if self.started is None:
            self.started = now - row["seconds"]
        started = self.started
        self.steps += row["robot_steps_per_s"] * row["seconds"]  # this generation's robot-steps
        return self.steps / max(now - started, 1e-9) / 1e6


def work(job, force: bool, threads: int, quiet: bool):
    """[`coevo.job.execute`][] under the progress bar; Ctrl-C stops it, even in numba's compiler."""
    from coevo.job import execute

    with interruptible() as hit, progress(quiet, "mean {task.fields[mean]:+.3f}  best "
                                          "{task.fields[best]:+.3f}  {task.fields[sps]:.1f} M "
                                          "robot-steps/s") as bar:  # fmt: skip
        task, rate = None, Throughput()

        def on_state(state: str) -> None:
            nonlocal task
            announce(job, state)
            name = f"{job.config['case']} seed={job.config['seed']}"
            task = bar.add_task(name, total=job.config["ga"]["generations"], mean=0, best=0, sps=0)

        def on_generation(row: dict) -> None:
            if hit:  # an interrupt numba's compiler swallowed: stop here
                raise KeyboardInterrupt
            sps = rate.add(row, time.perf_counter())
            bar.update(task, advance=1, mean=row["fitness_mean"], best=row["fitness_best"], sps=sps)

        return execute(job, force=force, threads=threads or None, on_generation=on_generation,
                       on_state=on_state, announce=note)  # fmt: skip


def announce(job, state: str) -> None:
    """The folded keys, and why a folder is (re)done, before the work starts or once it is found
    complete (a refused folder gets only its error)."""
    from coevo.results.state import explain

    for n in job.notes:
        note(f"note: {n}; the run is the one without it")
    if state == "stale":
        note(f"{job.path} was made by other coevo code: redoing it")
    elif state in ("damaged", "mismatch", "unreadable"):
        note(f"{explain(job.path, state).split('; use --force')[0]}: redoing it")


def summary(job, manifest: dict) -> None:
    t = manifest["timings"]
    out.print(
        f"{manifest['case']} seed={manifest['seed']}: final mean fitness "
        f"{manifest['final_fitness_mean']:+.4f}, best trial {manifest['final_fitness_best']:+.4f}; "
        f"{t['robot_steps'] / 1e6:.1f} M robot-steps in {t['seconds']:.2f} s "
        f"({t['robot_steps_per_s'] / 1e6:.1f} M robot-steps/s)"
    )
    out.print(f"results: {job.path}")
