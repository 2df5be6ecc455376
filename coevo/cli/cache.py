"""``coevo cache``: where coevo keeps what it reuses between processes, and clearing it."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Annotated

import typer

from coevo.cli.common import out

HELP = (
    "Show coevo's cache folder (compiled kernels, compositions of configs, sweep expansions, "
    "source digests) and its size, with the compiled code coevo left in NUMBA_CACHE_DIR when that "
    "is elsewhere; 'coevo cache clear' empties both. Every entry is keyed on what can change it, "
    "so clearing is never needed for correctness; the next run recompiles."
)


def numba_places() -> list[Path]:
    """The folders of ``NUMBA_CACHE_DIR`` (when it is outside coevo's cache folder) that hold
    numba's compiled code of coevo's sources: one per source folder (coevo's package, its
    generated kernels, installed tasks), named as numba names it."""
    from numba.core.caching import UserProvidedCacheLocator

    import coevo
    from coevo import cache, tasks

    place = os.environ.get("NUMBA_CACHE_DIR")
    if not place or Path(place).resolve().is_relative_to(cache.root().resolve()):
        return []
    package = Path(coevo.__file__).parent
    sources = {Path(d) for d, _, files in os.walk(package) if any(f.endswith(".py") for f in files)}
    sources |= {cache.folder("kernels"), *tasks.source_folders()}
    names = set()
    for folder in sources:  # numba keys a source's folder by its path as imported, and resolved
        for path in {folder.absolute(), folder.resolve()}:
            names.add(UserProvidedCacheLocator.get_suitable_cache_subpath(str(path / "x.py")))
    return sorted(Path(place) / name for name in names if (Path(place) / name).is_dir())


def command(
    action: Annotated[str, typer.Argument(metavar="clear", help="Empty the folder.")] = "",
) -> None:
    from coevo import cache
    from coevo.errors import CoevoError

    if action not in ("", "clear"):
        raise CoevoError(f"coevo cache {action}: unknown action; use 'coevo cache' or 'coevo cache "
                         "clear'")  # fmt: skip
    places = numba_places()
    files, size = cache.size()
    extra = ""
    if places:
        n, more = cache.size(places)
        files, size = files + n, size + more
        extra = (f" (of which {n} files, {more / 2**20:.1f} MiB of compiled code in "
                 f"NUMBA_CACHE_DIR={os.environ['NUMBA_CACHE_DIR']})")  # fmt: skip
    if action == "clear":
        out.print(f"cleared {cache.clear(places)}: {files} files, {size / 2**20:.1f} MiB{extra}")
    else:
        out.print(f"{cache.root()}: {files} files, {size / 2**20:.1f} MiB{extra}")
