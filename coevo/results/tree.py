"""Finding the run folders of a results tree (a folder holding one of [`MARKERS`][]): complete,
damaged and other (incomplete or failed) ones. Hidden folders and ``figures/`` are not searched."""

from __future__ import annotations

import os
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from coevo.results.durable import read_json
from coevo.results.layout import CONFIG, FAILED, MANIFEST
from coevo.results.state import damage, load_config

MARKERS = frozenset({MANIFEST, FAILED, CONFIG})  # the files that make a folder a run folder


@dataclass
class Run:
    """A complete run folder: its path, manifest and config."""

    path: Path
    manifest: dict
    config: dict


@dataclass
class Found:
    """The run folders below a root, sorted by path."""

    complete: list[Run] = field(default_factory=list)
    other: list[Path] = field(default_factory=list)  # incomplete or failed
    damaged: list[tuple[Path, str]] = field(default_factory=list)  # with the reason


def find_runs(root: Path | str, hashes: bool = False) -> Found:
    """Every run folder below ``root``. A complete run's files have the sizes its manifest
    records; ``hashes``: their SHA-256 too (what ``coevo verify`` checks)."""
    found = Found()
    for folder in sorted(Path(d) for d, files in walk(root) if MARKERS.intersection(files)):
        if not (folder / MANIFEST).exists():
            found.other.append(folder)
            continue
        manifest, config = read_json(folder / MANIFEST), load_config(folder)
        reason: str | None
        if manifest is None or manifest.get("status") != "complete":
            reason = f"{MANIFEST} is unreadable"
        elif config is None:
            reason = f"{CONFIG} is unreadable"
        else:
            reason = damage(folder, manifest, hashes=hashes)
        if reason:
            found.damaged.append((folder, reason))
        else:
            found.complete.append(Run(folder, manifest or {}, config or {}))
    return found


def walk_followed(root: Path | str) -> Iterator[tuple[str, list[str], list[str]]]:
    """``os.walk(root)`` in sorted order without hidden folders, following symbolic links to
    folders, each real folder once (a link back up the tree, a loop, is not entered twice). The
    caller may prune ``dirnames`` in place, as with ``os.walk``."""
    seen: set[str] = set()
    for dirpath, dirnames, filenames in os.walk(root, followlinks=True):
        real = os.path.realpath(dirpath)
        if real in seen:
            dirnames[:] = []
            continue
        seen.add(real)
        dirnames[:] = sorted(d for d in dirnames if not d.startswith("."))
        yield dirpath, dirnames, filenames


def walk(root: Path | str) -> Iterator[tuple[str, list[str]]]:
    """(folder, file names) of every folder below ``root`` but hidden ones and ``figures/``, and
    below none that holds a run; symbolic links to folders are followed, each real folder once."""
    for dirpath, dirnames, filenames in walk_followed(root):
        dirnames[:] = [d for d in dirnames if d != "figures"]
        if MARKERS.intersection(filenames):
            dirnames[:] = []
        yield dirpath, filenames
