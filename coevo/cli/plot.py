"""``coevo plot`` and ``coevo report``: figures, tables and a self-contained page of a tree of
results."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from coevo.cli.common import BY_HELP, WHERE_HELP, err, out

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
    "A tree of several tasks gets fig3_fitness_<task>.png ...; figures an earlier plot wrote\n"
    "there and this one did not draw are removed (coevo's figure names only).\n"
    "\b\nExamples:\n"
    "  coevo plot outputs/\n"
    "  coevo plot outputs/ --where structure.search=exact --where case=hand_learn\n"
    "  coevo plot outputs/ --by case          (a panel per case, its variants in it)\n"
    "  coevo plot outputs/ --digest 93f3f62c0c7e   (only the runs of one code version)\n"
    "  coevo plot outputs/ --run outputs/evolve_learn/seed=3 --out figures/"
)
REPORT_HELP = (
    "Write one self-contained HTML page of the results below DIR, to send to a colleague: the "
    "figures, the summary and the comparisons, each group's config and how it differs from the "
    "paper's defaults, code digests, and the commands that reproduce the runs."
)
OUT_HELP = "Figures folder (default DIR/figures; beside a single run folder: <DIR>-figures)."
DIGEST_HELP = "Only runs made by this code digest (--where code_digest=)."
ROOT_HELP = "A results folder (any tree of run folders); run and sweep write to outputs/."
Root = Annotated[Path, typer.Argument(metavar="DIR", help=ROOT_HELP)]
OUTPUTS = Path("outputs")  # where coevo run and coevo sweep write by default
Where = Annotated[
    list[str] | None, typer.Option("--where", "-w", metavar="KEY=VALUE", help=WHERE_HELP)
]
By = Annotated[str, typer.Option("--by", metavar="KEY", help=BY_HELP)]
Run = Annotated[
    Path | None, typer.Option("--run", help="The run folder whose champion Fig. 4 shows.")
]


def plot(
    root: Root = OUTPUTS,
    where: Where = None,
    by: By = "variant",
    out_dir: Annotated[Path | None, typer.Option("--out", "-o", help=OUT_HELP)] = None,
    run: Run = None,
    digest: Annotated[str | None, typer.Option("--digest", help=DIGEST_HELP)] = None,
    dpi: Annotated[int, typer.Option("--dpi", min=30, max=600, help="PNG resolution.")] = 150,
) -> None:
    from coevo.analysis.draw import no_collections

    with no_collections():
        from coevo.analysis.plot import make_figures
        from coevo.analysis.terminal import print_report
    from coevo.results import CONFIG, MANIFEST

    where = [*(where or []), *([f"code_digest={digest}"] * bool(digest))]
    if out_dir is None and any((root / n).exists() for n in (MANIFEST, CONFIG)):
        out_dir = root.parent / f"{root.name}-figures"  # never write into a run folder
    report = make_figures(root, out=out_dir, where=where, by=by, run=run, dpi=dpi)
    print_report(report, out, warn=err)


def report(
    root: Root = OUTPUTS,
    out_file: Annotated[
        Path | None, typer.Option("--out", "-o", help="The HTML file (default DIR/report.html).")
    ] = None,
    where: Where = None,
    by: By = "variant",
    run: Run = None,
    dpi: Annotated[int, typer.Option("--dpi", min=30, max=300, help="Figure resolution.")] = 90,
) -> None:
    from coevo.analysis.draw import no_collections

    with no_collections():
        from coevo.analysis.report import write_report

    path = write_report(root, out=out_file, where=where or (), by=by, run=run, dpi=dpi)
    out.print(f"report: {path}")
