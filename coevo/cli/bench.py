"""``coevo bench``: the speed figures, measured here and now, with their targets."""

from __future__ import annotations

from typing import Annotated

import typer

from coevo.cli.common import out

HELP = "Measure the kernel, a paper-size run, whole commands and the speed-up over the reference."


def command(
    repeats: Annotated[int, typer.Option("--repeats", "-r", min=1, help="Timed repeats.")] = 5,
    sweep: Annotated[
        bool, typer.Option("--sweep", help="Also time the paper's full sweep (4 x 30 runs).")
    ] = False,
    seeds: Annotated[int, typer.Option("--seeds", min=1, help="Seeds of the timed sweep.")] = 30,
) -> None:
    from coevo import bench

    bench.main(repeats=repeats, sweep=sweep, seeds=seeds, console=out)
