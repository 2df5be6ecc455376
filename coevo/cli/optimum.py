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
    "simulator=NAME the task; seed=N the draws.\n\n"
    "--every-structure: the ceiling, the best over every structure and behaviour set (a fixed "
    "structure's case; structure.order is ignored): every controller of every structure through "
    "the same stages, the screen raced. Writes DIR/ceiling.json and DIR/ceiling.csv."
)
EPILOG = (
    "\b\nExamples:\n"
    "  coevo optimum case=evolve_fixed --out outputs/optimum/fixed\n"
    "  coevo optimum case=evolve_learn --out outputs/optimum/learned\n"
    "  coevo optimum simulator=navigation case=hand_fixed --out outputs/optimum/navigation\n"
    "  coevo optimum case=evolve_fixed --every-structure --out outputs/ceiling/lifting"
)
OVERRIDES_HELP = "Hydra overrides, e.g. case=evolve_fixed"


def command(
    overrides: Annotated[list[str] | None, typer.Argument(help=OVERRIDES_HELP)] = None,
    out_dir: Annotated[
        Path,
        typer.Option("--out", "-o", help="Folder for optimum.json/.parquet (ceiling.json/.csv)."),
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
    every_structure: Annotated[
        bool, typer.Option("--every-structure", help="The ceiling: search every structure.")
    ] = False,
    race_rounds: Annotated[
        str | None,
        typer.Option(help="Screen trials after which the race cuts, or none [1,2,4]."),
    ] = None,
    race_z: Annotated[
        float | None, typer.Option(help="Cut this many SDs below the refine cut [4].")
    ] = None,
    table: Annotated[
        Path | None, typer.Option(help="Also write the ceiling's one-row table here.")
    ] = None,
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
    race = {"--race-rounds": race_rounds, "--race-z": race_z, "--table": table}
    if every_structure:
        ceiling(config, cfg, proc, race, out_dir, force, threads, quiet)
        return
    given = [name for name, value in race.items() if value is not None]
    if given:
        fail(f"{given[0]} is an option of --every-structure; add it or leave {given[0]} out")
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
        result = optimum.search(cfg, proc, _bars(bar))
    optimum.write(out_dir, result)
    show(result.summary, out_dir)


def _bars(bar):
    """A progress function that keeps one bar a stage."""
    stages: dict[str, int] = {}

    def on_progress(stage: str, done: int, total: int) -> None:
        if stage not in stages:
            stages[stage] = bar.add_task(f"{stage:<8}", total=total)
        bar.update(stages[stage], completed=done, total=total)

    return on_progress


def _rounds(text: str) -> tuple[int, ...]:
    """``--race-rounds``: ``1,2,4`` or ``none``."""
    from coevo.errors import OptimumError

    if text.strip().lower() == "none":
        return ()
    try:
        return tuple(int(word) for word in text.split(","))
    except ValueError:
        raise OptimumError(
            f"--race-rounds {text} is not a list of trial counts (such as 1,2,4) or none"
        ) from None


def ceiling(config, cfg, proc, race: dict, out_dir: Path, force: bool, threads: int, quiet: bool):
    """``--every-structure``: the ceiling into ``out_dir`` (and ``--table``)."""
    from coevo.optimum import ceiling as search
    from coevo.optimum.race import Race
    from coevo.results import read_json
    from coevo.results.durable import check_writable

    rounds, z, table = race["--race-rounds"], race["--race-z"], race["--table"]
    rule = Race(
        rounds=Race.rounds if rounds is None else _rounds(rounds), z=Race.z if z is None else z
    )
    search.check(cfg)
    rule.check(proc.screen_trials)
    if table is not None:
        check_writable(table.parent)
    procedure = search.procedure_of(proc, rule)
    held = search.previous(out_dir, config, procedure) if not force else "absent"
    path = out_dir / search.CEILING_JSON
    if held == "complete":
        out.print(f"already complete: {path} (use --force to redo it)")
        summary = read_json(path)
    else:
        if held == "other":
            fail(f"{path} holds the ceiling of another task or other options; use --force or "
                 "another --out")  # fmt: skip
        if held == "stale":
            note(f"{path} was made by other coevo code: redoing it")
        if threads:
            from coevo.lifetime import set_threads

            set_threads(threads)
        with progress(quiet) as bar:
            summary = search.every_structure(cfg, proc, rule, _bars(bar))
        search.write(out_dir, summary)
        show_ceiling(summary, out_dir)
    if table is not None:
        out.print(f"table: {search.write_table(table, summary)}")


def show_ceiling(s: dict, folder: Path) -> None:
    out.print(
        f"ceiling of {s['task']} (every structure): {s['best_fitness']:+.4f} +- "
        f"{s['best_se']:.4f} (SE, {s['best_trials']} fresh lifetimes; 95 % CI "
        f"[{s['ci_low']:.4f}, {s['ci_high']:.4f}]); hand design {s['hand_fitness']:+.4f}, "
        f"best - hand {s['best_minus_hand']:+.4f} +- {s['best_minus_hand_se']:.4f}"
    )
    trials, raced = s["stage_trials"], bool(s["procedure"]["race_rounds"])
    screen = (
        f"the race screened {trials['screen']:,} lifetimes of the exhaustive "
        f"{trials['screen_exhaustive']:,}, {s['screen_survivors']:,} survived"
        if raced
        else f"the screen (no race) gave each all its trials, {trials['screen']:,} lifetimes"
    )
    out.print(
        f"{s['controllers']:,} controllers of {s['structures']} structures "
        f"({s['structure_classes']:,} structure classes); {screen}; {s['seconds']:.1f} s, "
        f"{s['robot_steps'] / 1e9:.2f} G robot-steps"
    )
    hand = s["hand_structure_best"]
    if hand:
        out.print(
            f"the hand structure's best (select rank {hand['select_rank']}): "
            f"{hand['fitness']:+.4f} +- {hand['se']:.4f}, best - it {hand['best_minus_this']:+.4f}"
            f" +- {hand['best_minus_this_se']:.4f} (same draws)"
        )
    out.print(f"  structure: {' > '.join(s['best_structure'])}")
    for name, table in s["best_behaviours"].items():
        out.print(f"  {name}: {''.join(map(str, table))}")
    out.print(f"results: {folder / 'ceiling.json'}")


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
