"""The state of a run folder and what ``run`` and ``sweep`` do with each, the resume policy
(docs/commands.md); every redo is built in the staging area and swapped in once complete."""

from __future__ import annotations

import os
import shutil
from collections.abc import Sequence
from pathlib import Path

import yaml

from coevo.results import durable
from coevo.results.durable import fsync, load_yaml, read_json, swap, write_json, write_text
from coevo.results.layout import (
    CHAMPION,
    CONFIG,
    FAILED,
    MANIFEST,
    OVERRIDES,
    PART,
    TABLES,
    legacy_leftovers,
    table_file,
)
from coevo.version import __version__

REFUSE = frozenset({"mismatch", "unreadable"})  # stop, unless --force
HASHED = frozenset({CONFIG})  # small, and says which run a folder holds: hashed in every check


def damage(path: Path, manifest: dict, hashes: bool = False) -> str | None:
    """Why a run folder's files do not match its manifest (sizes, and the SHA-256 of
    [`HASHED`][]; with ``hashes`` of every file), or None when they match. A manifest that
    records no sizes (older coevo) cannot be checked."""
    files = manifest.get("files")
    if not isinstance(files, dict):
        return None
    for name, record in sorted(files.items()):
        file = path / name
        if not file.is_file():
            return f"{name} is missing"
        record = record if isinstance(record, dict) else {}
        size = file.stat().st_size
        if record.get("size") not in (None, size):
            return f"{name} has {size} bytes, its manifest says {record['size']}"
        check = hashes or (name in HASHED and "sha256" in record)
        if check and record.get("sha256") != durable.file_record(file)["sha256"]:
            return f"{name} does not match its SHA-256 in the manifest"
    return None


def readable_manifest(path: Path) -> dict | None:
    """A folder's manifest, or None when it cannot be read or is not a complete run's."""
    manifest = read_json(path / MANIFEST)
    return manifest if manifest is not None and manifest.get("status") == "complete" else None


def folder_hash(path: Path) -> str | None:
    """The config hash of a folder's ``config.yaml``, or None when it cannot be read."""
    from coevo.config.convert import config_hash

    data = load_config(path)
    try:
        return None if data is None else config_hash(data)
    except (TypeError, ValueError):  # not JSON-able: not a config of ours
        return None


def status(path: Path, config_hash: str, code_digest: str, hashes: bool = False) -> str:
    """The state of a run folder for a config made by code ``code_digest`` (docs/commands.md);
    ``hashes``: a complete run's files are checked by their SHA-256 too (``coevo verify``'s
    check). A folder whose manifest cannot be read is damaged: coevo wrote a run there, at the
    folder of this config, and no command can use it (verify, plot and load say so too)."""
    if not path.exists():
        return "absent"
    if (path / MANIFEST).exists():
        manifest = readable_manifest(path)
        if manifest is None:
            return "damaged"
        version = manifest.get("coevo_version", __version__)
        if manifest.get("code_digest") != code_digest or version != __version__:
            return "stale"  # made by other coevo code
        if manifest.get("config_hash") != config_hash:
            return "mismatch"
        return "damaged" if damage(path, manifest, hashes) else "complete"
    if (path / CONFIG).exists():
        stored = folder_hash(path)
        if stored is None:
            return "unreadable"
        if stored != config_hash:
            return "mismatch"
    return "failed" if (path / FAILED).exists() else "incomplete"


def explain(path: Path, state: str) -> str:
    """One line for the user: why a folder in state ``state`` is not simply (re)done."""
    if state == "mismatch":
        return f"{path} holds the results of another config; use --force to replace them"
    if state == "unreadable":
        return (
            f"{path} is damaged: its {CONFIG} is unreadable and it holds no run ({MANIFEST}), so "
            "coevo cannot tell whose folder it is; use --force to replace it"
        )
    if state == "damaged":
        manifest = readable_manifest(path)
        if manifest is None:
            return f"{path} is damaged: its {MANIFEST} is unreadable"
        why = damage(path, manifest) or damage(path, manifest, hashes=True) or "its files changed"
        return f"{path} is damaged: {why}"
    return f"{path} is {state}"


def prepare(path: Path, config: dict, overrides: Sequence[str]) -> None:
    """Make ``path`` a fresh folder holding the config (the staging folder of a run)."""
    if path.exists():
        shutil.rmtree(path)
    path.mkdir(parents=True)
    write_text(path / CONFIG, durable.dump_yaml(config))
    write_text(path / OVERRIDES, durable.dump_yaml(list(overrides)))


def finish(folder: Path, hidden: str = PART, named: str = "") -> None:
    """Give a run's tables their names: ``X.parquet<hidden>`` -> ``X.parquet<named>``."""
    for name in TABLES:
        if (folder / (table_file(name) + hidden)).exists():
            os.replace(folder / (table_file(name) + hidden), folder / (table_file(name) + named))


def hide(folder: Path) -> None:
    """The reverse of [`finish`][]: ``X.parquet`` -> ``X.parquet.part``."""
    finish(folder, "", PART)


def publish(staging: Path, path: Path) -> None:
    """Swap a built run (its manifest written, its tables still ``X.parquet.part``) into ``path``
    and name its tables only there, the old run's hidden first (docs/results.md); a crash in
    between is mended by [`recover`][]."""
    if (path / MANIFEST).exists():
        hide(path)
    old = swap(staging, path)
    finish(path)
    fsync(path)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def recover(path: Path, staging: Path, legacy: bool = True) -> None:
    """Clear what killed processes left for the run of ``path`` (call it under the folder's lock):
    its staging folder and, with ``legacy``, the build folders older coevo left beside it. A
    complete run left there by a crash in the middle of a swap is moved into place first."""
    if (path / MANIFEST).exists():
        finish(path)  # a crash between the swap and the naming of the tables
    found = [p for p in (staging, staging.with_name(f"{staging.name}.old")) if p.is_dir()]
    if legacy:
        found += [p for p in legacy_leftovers(path) if p.is_dir()]
    if found and not (path / MANIFEST).exists():
        for candidate in found:
            finish(candidate)
            manifest = read_json(candidate / MANIFEST)
            if manifest is not None and not damage(candidate, manifest):
                hide(candidate)
                publish(candidate, path)
                break
    for folder in found:
        shutil.rmtree(folder, ignore_errors=True)


def mark_failed(path: Path, error: str, overrides: Sequence[str], detail: str = "") -> None:
    """Mark a folder as failed (no manifest, so it is redone next time). A folder that holds a
    run (a manifest) is left as it is: a failed redo never costs the old results."""
    if (path / MANIFEST).exists():
        return
    path.mkdir(parents=True, exist_ok=True)
    for name in (CHAMPION, *(table_file(t) for t in TABLES)):
        (path / name).unlink(missing_ok=True)
    record = {"status": "failed", "error": error, "overrides": list(overrides), "detail": detail}
    write_json(path / FAILED, record)


def has_manifest(path: Path) -> bool:
    return (path / MANIFEST).exists()


def load_config(path: Path) -> dict | None:
    """A run folder's ``config.yaml``, or None if it cannot be read."""
    try:
        data = load_yaml(path / CONFIG)
    except (OSError, yaml.YAMLError, ValueError):
        return None
    return data if isinstance(data, dict) else None
