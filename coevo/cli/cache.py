"""``coevo cache``: where coevo keeps what it reuses between processes, and clearing it."""

from __future__ import annotations

from typing import Annotated

import typer

from coevo.cli.common import out

HELP = (
    "Show coevo's cache folder (compiled kernels, compositions of configs, sweep expansions, "
    "source digests) and its size; 'coevo cache clear' empties it. Every entry is keyed on what "
    "can change it, so clearing is never needed for correctness; the next run recompiles."
)


def command(
    action: Annotated[str, typer.Argument(metavar="clear", help="Empty the folder.")] = "",
) -> None:
    from coevo import cache
    from coevo.errors import CoevoError

    if action not in ("", "clear"):
        raise CoevoError(f"coevo cache {action}: unknown action; use 'coevo cache' or 'coevo cache "
                         "clear'")  # fmt: skip
    files, size = cache.size()
    if action == "clear":
        out.print(f"cleared {cache.clear()}: {files} files, {size / 2**20:.1f} MiB")
    else:
        out.print(f"{cache.root()}: {files} files, {size / 2**20:.1f} MiB")
