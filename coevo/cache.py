"""coevo's cache folder (``$XDG_CACHE_HOME/coevo``, or ``COEVO_CACHE_DIR``) and its small JSON
files; every entry is keyed on what can change it ([`coevo.identity`][]), so a cache that cannot be
read or written only makes coevo slower (docs/commands.md, coevo cache)."""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any


def root() -> Path:
    """The cache folder (created if needed); a temporary one when the usual one is not writable."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    chosen = os.environ.get("COEVO_CACHE_DIR") or os.path.join(base, "coevo")
    for folder in (chosen, os.path.join(tempfile.gettempdir(), "coevo-cache")):
        try:
            os.makedirs(folder, exist_ok=True)
            if os.access(folder, os.W_OK):
                return Path(folder)
        except OSError:
            continue
    return Path(tempfile.gettempdir())


def folder(name: str) -> Path:
    """A subfolder of the cache (created if needed)."""
    path = root() / name
    path.mkdir(parents=True, exist_ok=True)
    return path


def read(path: Path) -> Any:
    """The JSON value in ``path``; None if it is missing or unreadable."""
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def write(path: Path, value: Any) -> None:
    """Write ``value`` to ``path`` through a temporary file and a rename; errors are ignored."""
    with contextlib.suppress(OSError):
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(fd, "w") as f:
            json.dump(value, f)
        os.replace(tmp, path)


def size(places: Sequence[Path] | None = None) -> tuple[int, int]:
    """(files, bytes) in the cache folder, or in ``places``."""
    files = total = 0
    for place in [root()] if places is None else places:
        for dirpath, _, names in os.walk(place):
            for name in names:
                with contextlib.suppress(OSError):  # gone meanwhile
                    total += os.path.getsize(os.path.join(dirpath, name))
                    files += 1
    return files, total


def clear(places: Sequence[Path] = ()) -> Path:
    """Remove everything in the cache folder, and the folders ``places``; returns the cache
    folder."""
    folder = root()
    for entry in [*folder.iterdir(), *places]:
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry, ignore_errors=True)
        else:
            entry.unlink(missing_ok=True)
    return folder
