"""``coevo verify``: every run folder against its manifest."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from coevo.cli.common import err, fail, out

HELP = (
    "Check every run folder below DIR against its manifest: each file's size and SHA-256, and "
    "that its tables name the run's variant. Lists the damaged runs (the same sweep run again "
    "redoes them, with --verify those only a SHA-256 tells; plot skips them). Exit code 0: all "
    "complete runs intact; 1: damaged runs found; 2: bad input."
)


ROOT_HELP = "A results folder; run and sweep write to outputs/."


def command(
    root: Annotated[Path, typer.Argument(metavar="DIR", help=ROOT_HELP)] = Path("outputs"),
) -> None:
    from coevo.results import find_runs
    from coevo.results.check import mislabelled

    if not root.is_dir():
        fail(f"{root} {'is not a folder' if root.exists() else 'does not exist'}")
    found = find_runs(root, hashes=True)
    if not (found.complete or found.damaged or found.other):
        fail(f"no run folders under {root} (looked for <case>/seed=<k>/ folders)")
    for path, why in found.damaged:
        out.print(f"damaged: {path}: {why}", markup=False)
    unchecked = sum(not isinstance(r.manifest.get("files"), dict) for r in found.complete)
    note = f" ({unchecked} made by older coevo record no hashes)" if unchecked else ""
    out.print(
        f"{len(found.complete)} complete runs intact{note}, {len(found.damaged)} damaged, "
        f"{len(found.other)} incomplete or failed"
    )
    wrong = mislabelled(found.complete)
    if wrong:
        out.print(
            f"{len(wrong)} runs carry an empty variant in their tables (written by a sweep of "
            f"coevo before 0.2), e.g. {wrong[0]}: coevo.load and coevo plot read the right one; "
            "run the same sweep again to rewrite them (they are stale, and redone)",
            markup=False,
        )
    if found.damaged:
        err.print(f"damaged runs found: {advice(found.damaged)}")
        raise typer.Exit(1)


def advice(damaged: list[tuple[Path, str]]) -> str:
    """The one command that redoes every damaged run listed: the same sweep again, with
    ``--verify`` when some differ only in a SHA-256 (a resume checks sizes; docs/commands.md)."""
    from coevo.results import find_runs

    cheap = {path for path, _ in damaged if any(p == path for p, _ in find_runs(path).damaged)}
    if all(path in cheap for path, _ in damaged):
        return "run the same sweep again to redo them"
    return "run the same sweep again with --verify to redo them"
