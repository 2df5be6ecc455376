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
import shutil
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd
import yaml

from coevo import __version__

TABLES = ("generations", "trials", "trajectory")
MANIFEST = "manifest.json"
FAILED = "failed.json"
CONFIG = "config.yaml"
OVERRIDES = "overrides.yaml"
CHAMPION = "champion.json"
_OWN_KEYS = ("case", "seed", "seeds")  # overrides that the folder layout itself encodes


class ResultsError(ValueError):
    """A results folder that cannot be used; the message is one line for the user."""


def _key(override: str) -> str:
    return override.split("=", 1)[0].lstrip("+~")


def variant(overrides: Sequence[str]) -> str | None:
    """The readable folder segment for overrides other than case and seed (sorted), or None."""
    rest = sorted(o for o in overrides if _key(o) not in _OWN_KEYS)
    if not rest:
        return None
    name = re.sub(r"[/\\\s]+", "_", ",".join(rest))
    if len(name) > 120:  # too long for a folder name: keep a readable head and a hash
        digest = hashlib.sha256(name.encode()).hexdigest()[:10]
        name = f"{name[:80]}..{digest}"
    return name


def run_dir(out: Path | str, case: str, seed: int, overrides: Sequence[str] = ()) -> Path:
    """The folder of one run, deterministic from its case, seed and other overrides."""
    path = Path(out) / case
    v = variant(overrides)
    if v:
        path = path / v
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


def read_json(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def status(path: Path, config_hash: str) -> str:
    """``absent``, ``complete`` (same config), ``incomplete`` (same config, or no config yet),
    ``failed`` (same config, marked failed) or ``mismatch`` (the folder holds another config)."""
    if not path.exists():
        return "absent"
    manifest = read_json(path / MANIFEST)
    if manifest is not None:
        return "complete" if manifest.get("config_hash") == config_hash else "mismatch"
    stored = folder_hash(path)
    if stored is not None and stored != config_hash:
        return "mismatch"
    return "failed" if (path / FAILED).exists() else "incomplete"


def folder_hash(path: Path) -> str | None:
    """The config hash of a folder's ``config.yaml``, or None when it has none."""
    from coevo.config import config_hash

    try:
        data = yaml.safe_load((path / CONFIG).read_text())
    except (OSError, yaml.YAMLError):
        return None
    return config_hash(data) if isinstance(data, dict) else None


def check_writable(out: Path | str) -> None:
    """Raise ResultsError unless ``out`` can be created and written."""
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / f".coevo-write-test-{os.getpid()}"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise ResultsError(f"--out {out} cannot be written: {reason}") from None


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


def remove(path: Path) -> None:
    shutil.rmtree(path, ignore_errors=True)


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
            config = yaml.safe_load((folder / CONFIG).read_text())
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


def load_table(run: Run | Path, name: str) -> pd.DataFrame:
    """One table of one run."""
    path = run.path if isinstance(run, Run) else Path(run)
    return pd.read_parquet(path / f"{name}.parquet")


def load_champion(path: Path | str) -> dict:
    """The champion of a run: Q-tables, activity tables, V tables and learned structures."""
    data = read_json(Path(path) / CHAMPION)
    if data is None:
        raise ResultsError(f"{path} has no readable {CHAMPION}")
    return data
