"""``coevo bench``: the speed figures, measured here and now, with their targets."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from coevo.cli.common import out

HELP = "Measure the kernel, a paper-size run, whole commands and the speed-up over the reference."
PLOT_HELP = "Also time coevo plot and report of the paper's 120 runs."
PLOT_TREE_HELP = "Time plot and report of this tree (implies --plot)."


def command(
    repeats: Annotated[int, typer.Option("--repeats", "-r", min=1, help="Timed repeats.")] = 5,
    sweep: Annotated[
        bool, typer.Option("--sweep", help="Also time the paper's full sweep (4 x 30 runs).")
    ] = False,
    seeds: Annotated[int, typer.Option("--seeds", min=1, help="Seeds of the timed sweep.")] = 30,
    plot: Annotated[bool, typer.Option("--plot", help=PLOT_HELP)] = False,
    plot_tree: Annotated[Path | None, typer.Option("--plot-tree", help=PLOT_TREE_HELP)] = None,
    resume: Annotated[
        bool, typer.Option("--resume", help="Also time resuming 100 to 10,000 complete runs.")
    ] = False,
    csv: Annotated[
        Path | None, typer.Option("--csv", help="Also write the table to this CSV file.")
    ] = None,
) -> None:
    from coevo import bench

    bench.main(repeats=repeats, sweep=sweep, seeds=seeds, console=out, plot=plot,
               plot_tree=plot_tree, resume=resume, csv=csv)  # fmt: skip
