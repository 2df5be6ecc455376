"""Run folders: layout, atomic writes, completeness, and loading a tree of runs.

A run folder is ``<out>/<case>/[<variant>/]seed=<k>/`` and holds ``config.yaml``,
``overrides.yaml``, ``generations.parquet``, ``trials.parquet``, ``trajectory.parquet``,
``champion.json`` and, written last, ``manifest.json``. Every file is written to a temporary name in
the same folder and moved into place with ``os.replace``, so a folder without a manifest is
incomplete (it is redone, never read) and a folder's files always come from one config: the manifest
carries the config's hash."""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import os
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd
import yaml

from coevo import __version__, code_digest

TABLES = ("generations", "trials", "trajectory")
MANIFEST = "manifest.json"
FAILED = "failed.json"
CONFIG = "config.yaml"
OVERRIDES = "overrides.yaml"
CHAMPION = "champion.json"
_OWN_KEYS = {"case", "seed"}  # what the folder layout encodes itself


class ResultsError(ValueError):
    """A results folder that cannot be used; the message is one line for the user."""


def override_key(override: str) -> str:
    """The key of a Hydra override (``+a.b=1`` -> ``a.b``)."""
    return override.split("=", 1)[0].lstrip("+~")


def flatten(node: Any, prefix: str = "") -> dict[str, Any]:
    """A nested config as ``{"a.b.c": value}``."""
    if not isinstance(node, dict):
        return {prefix: node}
    out: dict[str, Any] = {}
    for key, value in node.items():
        out.update(
            flatten(value, f"{prefix}{key}." if isinstance(value, dict) else f"{prefix}{key}")
        )
    return out


def format_value(value: Any) -> str:
    """A config value as in an override: ``true``, ``[a,b]``, ``0.1``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list | tuple):
        return "[" + ",".join(format_value(v) for v in value) + "]"
    return str(value)


DEFAULT_TASK = "lifting"  # the paper's task: its runs' variants do not name it


def variant(config: dict, reference: dict) -> str | None:
    """The readable folder segment of a config: its keys that differ from ``reference`` (the
    defaults of its case and task), sorted, as ``key=value,...``, after ``simulator=<task>`` for a
    task other than the paper's; None when only case and seed differ. Named from the resolved
    config, so ``ga.generations=40`` (the default) is no variant."""
    ours, theirs = flatten(config), flatten(reference)
    keys = (ours.keys() | theirs.keys()) - _OWN_KEYS
    diff = sorted(k for k in keys if ours.get(k) != theirs.get(k))
    task = config.get("simulator", {}).get("name", DEFAULT_TASK)
    parts = [] if task == DEFAULT_TASK else [f"simulator={task}"]
    parts += [f"{k}={format_value(ours.get(k, '~'))}" for k in diff]
    if not parts:
        return None
    name = ",".join(parts)
    name = re.sub(r"[/\\\s]+", "_", name)
    if len(name) > 120:  # too long for a folder name: keep a readable head and a hash
        digest = hashlib.sha256(name.encode()).hexdigest()[:10]
        name = f"{name[:80]}..{digest}"
    return name


def run_dir(out: Path | str, case: str, seed: int, variant: str | None = None) -> Path:
    """The folder of one run: ``<out>/<case>/[<variant>/]seed=<k>``."""
    path = Path(out) / case
    if variant:
        path = path / variant
    return path / f"seed={seed}"


def write_atomic(path: Path, write) -> None:
    """``write(tmp)`` to a temporary name in the same folder, then move it into place."""
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_text(path: Path, text: str) -> None:
    write_atomic(path, lambda tmp: tmp.write_text(text))


def write_json(path: Path, data: Any) -> None:
    write_text(path, json.dumps(data, indent=2, sort_keys=False) + "\n")


def load_yaml(path: Path) -> Any:
    """A YAML file, with libyaml's C loader when there is one."""
    return yaml.load(path.read_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))


def read_json(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def status(path: Path, config_hash: str) -> str:
    """``absent``, ``complete`` (same config, same code), ``stale`` (same config, made by other
    coevo code: its numbers may differ), ``incomplete`` (same config, or no config yet),
    ``failed`` (same config, marked failed) or ``mismatch`` (the folder holds another config)."""
    if not path.exists():
        return "absent"
    manifest = read_json(path / MANIFEST)
    if manifest is not None:
        if manifest.get("config_hash") != config_hash:
            return "mismatch"
        return "complete" if manifest.get("code_digest") == code_digest() else "stale"
    stored = folder_hash(path)
    if stored is not None and stored != config_hash:
        return "mismatch"
    return "failed" if (path / FAILED).exists() else "incomplete"


def folder_hash(path: Path) -> str | None:
    """The config hash of a folder's ``config.yaml``, or None when it has none."""
    from coevo.config import config_hash

    try:
        data = load_yaml(path / CONFIG)
    except (OSError, yaml.YAMLError):
        return None
    return config_hash(data) if isinstance(data, dict) else None


def check_writable(out: Path | str) -> None:
    """Raise ResultsError unless ``out`` could be created and written; creates nothing."""
    out = Path(out).absolute()
    existing = out
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise ResultsError(f"--out {out} cannot be written: {existing} is not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise ResultsError(f"--out {out} cannot be written: {existing} is not writable")


def prepare(path: Path, config: dict, overrides: Sequence[str]) -> None:
    """Claim a run folder for this config: clear what an earlier attempt left, write the config."""
    path.mkdir(parents=True, exist_ok=True)
    for name in (MANIFEST, FAILED, CHAMPION, *(f"{t}.parquet" for t in TABLES)):
        (path / name).unlink(missing_ok=True)
    for stale in path.glob(".*.tmp-*"):  # left by a process killed while writing
        stale.unlink(missing_ok=True)
    write_text(path / CONFIG, yaml.safe_dump(config, sort_keys=False))
    write_text(path / OVERRIDES, yaml.safe_dump(list(overrides)))


def write_run(path: Path, result, config: dict, config_hash: str, overrides: Sequence[str]) -> dict:
    """Write a finished run's tables and champion into a folder claimed by :func:`prepare`, then the
    manifest, last; returns the manifest."""
    for name in TABLES:
        frame: pd.DataFrame = getattr(result, name)
        write_atomic(path / f"{name}.parquet", lambda tmp, f=frame: f.to_parquet(tmp, index=False))
    write_json(path / CHAMPION, result.champion)
    last = result.generations.iloc[-1]
    timings = dict(result.timings)
    if timings.get("seconds"):
        timings["robot_steps_per_s"] = timings["robot_steps"] / timings["seconds"]
    manifest = {
        "status": "complete",
        "coevo_version": __version__,
        "code_digest": code_digest(),
        "config_hash": config_hash,
        "case": config["case"],
        "seed": config["seed"],
        "overrides": list(overrides),
        "finished": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "final_fitness_mean": float(last["fitness_mean"]),
        "final_fitness_best": float(last["fitness_best"]),
        "timings": timings,
        "files": sorted(p.name for p in path.iterdir() if not p.name.startswith(".")),
    }
    write_json(path / MANIFEST, manifest)
    return manifest


def mark_failed(path: Path, error: str, overrides: Sequence[str], detail: str = "") -> None:
    """Mark a folder as failed (no manifest, so it is redone next time)."""
    path.mkdir(parents=True, exist_ok=True)
    (path / MANIFEST).unlink(missing_ok=True)
    record = {"status": "failed", "error": error, "overrides": list(overrides), "detail": detail}
    write_json(path / FAILED, record)


@dataclass
class Run:
    """A complete run folder found under a results tree."""

    path: Path
    manifest: dict
    config: dict


def find_runs(root: Path | str) -> tuple[list[Run], list[Path]]:
    """Complete runs below ``root`` (sorted by path), and the run folders that are not complete."""
    root = Path(root)
    complete, other = [], []
    for folder in sorted(_run_folders(root)):
        manifest = read_json(folder / MANIFEST)
        if manifest is None or manifest.get("status") != "complete":
            other.append(folder)
            continue
        try:
            config = load_yaml(folder / CONFIG)
        except (OSError, yaml.YAMLError):
            other.append(folder)
            continue
        complete.append(Run(folder, manifest, config))
    return complete, other


def _run_folders(root: Path) -> Iterator[Path]:
    markers = {MANIFEST, FAILED, CONFIG}
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = [d for d in dirnames if not d.startswith(".") and d != "figures"]
        if markers.intersection(filenames):
            yield Path(dirpath)
            dirnames[:] = []


def load_champion(path: Path | str) -> dict:
    """The champion of a run: Q-tables, activity tables, V tables and learned structures."""
    data = read_json(Path(path) / CHAMPION)
    if data is None:
        raise ResultsError(f"{path} has no readable {CHAMPION}")
    return data
