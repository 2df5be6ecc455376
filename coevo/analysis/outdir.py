"""The figures folder of ``coevo plot``: created and checked, and the figures an earlier plot
left there that this one did not draw found (to be removed)."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from coevo.analysis import AnalysisError

FIGURES = ("fig3_fitness", "final_fitness", "fig4_trajectory", "structures", "mutation_rates")
OPTIONAL_FIGURES = ("best_so_far",)  # drawn for runs with ga.assess > 0 only


def prepare_out(out: Path) -> Path:
    """Create the output folder; AnalysisError (one line) if it cannot be created or written."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise AnalysisError(f"--out {out} cannot be created: {exc.strerror or exc}") from None
    if not os.access(out, os.W_OK):
        raise AnalysisError(f"--out {out} cannot be written")
    return out


def figure_names(tasks: Sequence[str]) -> set[str]:
    """Every file name a figure of coevo plot can have, for a tree of these tasks or of one of
    them: ``fig3_fitness.png``, ``fig3_fitness_<task>.svg`` ..."""
    stems, suffixes = (*FIGURES, *OPTIONAL_FIGURES), ["", *(f"_{t}" for t in tasks)]
    return {f"{stem}{s}.{ext}" for stem in stems for s in suffixes for ext in ("png", "svg")}


def earlier_tasks(out: Path) -> set[str]:
    """The tasks of the ``summary.csv`` an earlier ``coevo plot`` wrote into ``out``, if any."""
    import csv

    try:
        with open(out / "summary.csv", newline="") as f:
            return {row["task"] for row in csv.DictReader(f) if row.get("task")}
    except (OSError, csv.Error, KeyError, UnicodeDecodeError):
        return set()


def stale_figures(out: Path, written: Sequence[Path], tasks: Sequence[str]) -> list[Path]:
    """The figures an earlier ``coevo plot`` left in ``out`` that this one did not write: files
    whose names are coevo's own ([`figure_names`][]) for the tasks of this tree, of the
    earlier plot (``tasks``: both) and the installed ones; any other file is left alone."""
    from coevo import tasks as registry

    try:
        known = {*registry.names(), *tasks}
    except Exception:  # a broken task package: the others still count
        known = set(tasks)
    mine = figure_names(sorted(known)) - {p.name for p in written}
    return sorted(p for p in out.iterdir() if p.name in mine and p.is_file())
