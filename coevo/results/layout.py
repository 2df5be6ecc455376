"""Where everything of a results tree lives: the run folders, their files, their locks and the
staging area in which runs are built (docs/results.md, "The tree")."""

from __future__ import annotations

import hashlib
import os
import re
from pathlib import Path

from coevo.config.convert import LATER_KEYS, flatten, format_value

TABLES = ("generations", "trials", "trajectory")
CONFIG = "config.yaml"
OVERRIDES = "overrides.yaml"
CHAMPION = "champion.json"
MANIFEST = "manifest.json"  # written last: a folder without it holds no run
FAILED = "failed.json"  # a run that failed, in a folder that holds no run
HOME = ".coevo"  # coevo's own folder in a results tree (staging)
PART = ".part"  # the suffix of a table being built: a glob of *.parquet never meets one
DEFAULT_TASK = "lifting"  # the paper's task: its runs' variants do not name it
_OWN_KEYS = {"case", "seed"}  # what the folder layout encodes itself


def table_file(name: str) -> str:
    """The file of a table: ``generations.parquet``."""
    return f"{name}.parquet"


def run_dir(out: Path | str, case: str, seed: int, variant: str | None = None) -> Path:
    """The folder of one run: ``<out>/<case>/[<variant>/]seed=<k>``."""
    return Path(out, case, variant or "", f"seed={seed}")


def variant(config: dict, reference: dict) -> str | None:
    """The folder segment of a resolved config: ``simulator=<task>`` for a task not the paper's,
    then its keys that differ from ``reference`` (its case's and task's defaults), sorted, as
    ``key=value,...`` (a key of [`LATER_KEYS`][coevo.config.convert.LATER_KEYS] a config lacks
    has its earlier value); None when only case and seed differ; a long one ends in a hash."""
    ours, theirs = {**LATER_KEYS, **flatten(config)}, {**LATER_KEYS, **flatten(reference)}
    keys = (ours.keys() | theirs.keys()) - _OWN_KEYS
    diff = sorted(k for k in keys if ours.get(k) != theirs.get(k))
    task = config.get("simulator", {}).get("name", DEFAULT_TASK)
    parts = [] if task == DEFAULT_TASK else [f"simulator={task}"]
    parts += [f"{k}={format_value(ours.get(k, '~'))}" for k in diff]
    if not parts:
        return None
    name = re.sub(r"[/\\\s]+", "_", ",".join(parts))
    if len(name) > 120:  # too long for a folder name: keep a readable head and a hash
        name = f"{name[:80]}..{hashlib.sha256(name.encode()).hexdigest()[:10]}"
    return name


def lock_path(path: Path) -> Path:
    """The lock file of a run folder, beside it (``.seed=<k>.lock``): the same file across swaps."""
    return path.with_name(f".{path.name}.lock")


def staging_dir(out: Path | str, path: Path) -> Path:
    """The folder in which the run of ``path`` is built: ``<out>/.coevo/staging/<id>``, one per
    run folder (only the holder of its lock builds there)."""
    out = Path(out)
    try:
        relative = path.resolve().relative_to(out.resolve()).as_posix()
    except ValueError:
        relative = str(path.resolve())
    name = hashlib.sha256(relative.encode()).hexdigest()[:20]
    return out / HOME / "staging" / name


def legacy_leftovers(path: Path, siblings: list[str] | None = None) -> list[Path]:
    """Build folders that coevo before 0.2 left beside a run folder (``.seed=<k>.new-<pid>``,
    ``.seed=<k>.old-<pid>``) when it was killed; ``siblings``: the [`listing`][] of its parent
    (listed once for many runs)."""
    heads = (f".{path.name}.new-", f".{path.name}.old-")
    names = siblings if siblings is not None else listing(path.parent)
    return sorted(path.parent / n for n in names if n.startswith(heads))


def listing(folder: Path) -> list[str]:
    """The names in a folder ([] if it cannot be listed)."""
    try:
        return [entry.name for entry in os.scandir(folder)]
    except OSError:
        return []
