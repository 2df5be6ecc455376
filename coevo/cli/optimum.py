"""``coevo optimum``: the yardstick, the best trial fitness any behaviour set reaches."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from coevo.cli.common import Quiet, Threads, fail, note, out, progress

HELP = (
    "The yardstick: the best trial fitness (eq 13) any behaviour set reaches under a config, by "
    "exhaustive search over every combination of greedy activity tables (or a large uniform "
    "sample when there are too many), screened on common draws, then the best re-evaluated on "
    "fresh draws until the winner's standard error is below --target-se. Writes "
    "DIR/optimum.json and DIR/optimum.parquet.\n\n"
    "OVERRIDES as for run: the case (or structure.*) picks a fixed or a learned structure, "
    "simulator=NAME the task; seed=N the draws."
)
EPILOG = (
    "\b\nExamples:\n"
    "  coevo optimum case=evolve_fixed --out outputs/optimum/fixed\n"
    "  coevo optimum case=evolve_learn --out outputs/optimum/learned\n"
    "  coevo optimum simulator=navigation case=hand_fixed --out outputs/optimum/navigation"
)
OVERRIDES_HELP = "Hydra overrides, e.g. case=evolve_fixed"


def command(
    overrides: Annotated[list[str] | None, typer.Argument(help=OVERRIDES_HELP)] = None,
    out_dir: Annotated[
        Path, typer.Option("--out", "-o", help="Folder for optimum.json/.parquet.")
    ] = ...,  # type: ignore[assignment]  # typer's "required"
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
    threads: Threads = 0,
    quiet: Quiet = False,
) -> None:
    from coevo import optimum
    from coevo.config import compose, to_config
    from coevo.config.overrides import check_single
    from coevo.results.durable import check_writable

    words = list(overrides or [])
    proc = optimum.Procedure(
        screen_trials=screen_trials, refine=refine, refine_trials=refine_trials, top=top,
        select_trials=select_trials, target_se=target_se, max_trials=max_trials,
        exhaustive_limit=exhaustive_limit, sample=sample,
    )  # fmt: skip
    check_single(words)
    config = compose(words)
    cfg = to_config(config)
    proc = proc.resolved(cfg.structure.mode.value == "learned")
    proc.check()
    check_writable(out_dir)
    held = optimum.previous(out_dir, config, proc) if not force else "absent"
    if held == "complete":
        out.print(f"already complete: {out_dir / optimum.JSON_NAME} (use --force to redo it)")
        return
    if held == "other":
        fail(f"{out_dir / optimum.JSON_NAME} holds the optimum of another config or other "
             "options; use --force or another --out")  # fmt: skip
    if held == "stale":
        note(f"{out_dir / optimum.JSON_NAME} was made by other coevo code: redoing it")
    if threads:
        from coevo.lifetime import set_threads

        set_threads(threads)
    with progress(quiet) as bar:
        stages: dict[str, int] = {}

        def on_progress(stage: str, done: int, total: int) -> None:
            if stage not in stages:
                stages[stage] = bar.add_task(f"{stage:<8}", total=total)
            bar.update(stages[stage], completed=done, total=total)

        result = optimum.search(cfg, proc, on_progress)
    optimum.write(out_dir, result)
    show(result.summary, out_dir)


def show(s: dict, folder: Path) -> None:
    how = "every" if s["exhaustive"] else "a uniform sample of"
    out.print(
        f"optimum of {s['task']} ({s['structure_mode']} structure): {s['best_fitness']:+.4f} "
        f"+- {s['best_se']:.4f} (SE, {s['best_trials']} fresh lifetimes); hand set "
        f"{s['hand_fitness']:+.4f}, best - hand {s['best_minus_hand']:+.4f} +- "
        f"{s['best_minus_hand_se']:.4f}"
    )
    out.print(
        f"searched {how} {s['sets_searched']:,} behaviour sets ({s['phenotype_classes']:,} "
        f"classes) in {s['seconds']:.1f} s, {s['robot_steps'] / 1e9:.2f} G robot-steps"
    )
    for name, table in s["best_behaviours"].items():
        out.print(f"  {name}: {''.join(map(str, table))}")
    out.print(f"results: {folder / 'optimum.json'}")
