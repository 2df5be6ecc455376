"""``coevo.load(DIR)``: every complete run below a folder, as tidy pandas frames; docs/results.md,
"Reading a tree in Python", says what each frame holds and which runs are skipped."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from coevo import results as R
from coevo.analysis.cases import case_rank
from coevo.analysis.names import group_key, labels_by_task, member
from coevo.analysis.parquet import final_structures, parquet_rows, read_present
from coevo.analysis.where import hashable, parse_condition, plain, unknown_key, value_matches
from coevo.config.case_defaults import defaults_or_none
from coevo.config.convert import config_hash, flatten, format_value, group_hash
from coevo.errors import AnalysisError
from coevo.results import IDENTITY

_MANIFEST_COLUMNS = ("code_digest", "coevo_version", "finished")
_RESULT_COLUMNS = ("final_fitness_mean", "final_fitness_best")
_TIMINGS = ("seconds", "kernel_seconds", "robot_steps", "robot_steps_per_s")
_OWN = {"seed", "case"}  # config keys that are identity columns already


def load(root: Path | str) -> Results:
    """Every complete run below ``root`` (a run folder, a sweep, or a tree of sweeps);
    AnalysisError (one line) if ``root`` is missing or holds no usable run."""
    root = Path(root)
    if not root.exists():
        raise AnalysisError(f"{root} does not exist")
    if not root.is_dir():
        raise AnalysisError(f"{root} is not a folder")
    found = R.find_runs(root)
    skipped = [(p, skip_reason(p)) for p in found.other]
    redo = "run the same sweep again to redo it"  # as verify and the resume say (docs/commands.md)
    skipped += [(p, f"damaged ({why}): {redo}") for p, why in found.damaged]
    by_hash, configs, manifests = {}, {}, {}  # by config hash: its first run's row, config, ...
    for run in found.complete:
        try:
            row = _identify(run)
        except ValueError as exc:
            skipped.append((run.path, str(exc)))
            continue
        h = row["config_hash"]
        if h in by_hash:
            skipped.append((run.path, f"duplicate of {by_hash[h]['path']} (same config)"))
            continue
        by_hash[h], configs[h], manifests[h] = row, run.config, run.manifest
    rows = list(by_hash.values())
    if not rows:
        if not found.complete and not found.other and not found.damaged:
            raise AnalysisError(
                f"no run folders under {root} (looked for <case>/seed=<k>/ folders)"
            )
        detail = f": {skipped[0][0]}: {skipped[0][1]}" if skipped else ""
        more = f" (and {len(skipped) - 1} more)" if len(skipped) > 1 else ""
        raise AnalysisError(f"no complete runs under {root}{detail}{more}")
    defaults = {(r["task"], r["case"]): defaults_or_none(r["case"], r["task"]) for r in rows}
    for row in rows:
        if row["variant"] is None:
            config = configs[row["config_hash"]]
            reference = defaults.get((row["task"], row["case"]))
            if reference is not None:
                row["variant"] = R.variant(config, reference) or ""
            else:  # no defaults to compare with (a task not installed): the folder's segment
                path = Path(row["path"])
                inside = path.parent.name != row["case"] and path.parent.parent.name == row["case"]
                row["variant"] = path.parent.name if inside else ""
    return Results(
        root, named(_runs_frame(rows, configs), configs, defaults), configs, manifests, skipped,
        defaults,
    )  # fmt: skip


def named(runs: pd.DataFrame, configs: dict[str, dict], defaults: dict) -> pd.DataFrame:
    """``runs`` with its ``label`` column (after the identity): each group's one name among the
    groups of its task in ``runs`` ([`coevo.analysis.names.labels`][]; docs/figures.md, "How
    runs are grouped")."""
    runs = runs.drop(columns="label", errors="ignore")
    first = runs.drop_duplicates(["task", "case", "variant"])
    columns = ("task", "case", "variant", "config_hash")
    members = [
        (t, member(c, v, configs[h], defaults.get((t, c))))
        for t, c, v, h in first[list(columns)].itertuples(index=False)
    ]
    names = labels_by_task(members)
    keys = zip(runs["task"], runs["case"], runs["variant"], strict=True)
    runs.insert(len(IDENTITY), "label", [names[(t, group_key(c, v))] for t, c, v in keys])
    return runs


@dataclass(eq=False)
class Results:
    """The complete runs of a tree: [`runs`][], the lazily read tables [`generations`][],
    [`trials`][] and [`trajectory`][], and what was skipped ([`warnings`][])."""

    root: Path
    runs: pd.DataFrame
    _configs: dict[str, dict]  # config hash -> config.yaml
    _manifests: dict[str, dict]  # config hash -> manifest.json
    skipped: list[tuple[Path, str]]
    _defaults: dict[tuple[str, str], dict | None]  # (task, case) -> its default config

    def __len__(self) -> int:
        return len(self.runs)

    def __repr__(self) -> str:
        groups = self.runs.groupby(["task", "case", "variant"]).ngroups
        return (
            f"<coevo results {self.root}: {len(self.runs)} runs in {groups} groups, "
            f"{len(self.skipped)} skipped>"
        )

    @property
    def warnings(self) -> list[str]:
        """One line per skipped run folder."""
        return [f"skipped {path}: {reason}" for path, reason in self.skipped]

    def config(self, config_hash: str) -> dict:
        """The config (``config.yaml``) of a run."""
        return self._configs[config_hash]

    def manifest(self, config_hash: str) -> dict:
        """The ``manifest.json`` of a run."""
        return self._manifests[config_hash]

    def defaults(self, task: str, case: str) -> dict | None:
        """The default config of a case of a task (flattened), or None when it cannot be composed
        here (a task that is not installed)."""
        if (task, case) not in self._defaults:
            self._defaults[(task, case)] = defaults_or_none(case, task)
        return self._defaults[(task, case)]

    @cached_property
    def generations(self) -> pd.DataFrame:
        """Every run's ``generations.parquet`` (a row per run and generation)."""
        return self.table("generations")

    @cached_property
    def trials(self) -> pd.DataFrame:
        """Every run's ``trials.parquet`` (large for a big tree: see [`table`][])."""
        return self.table("trials")

    @cached_property
    def trajectory(self) -> pd.DataFrame:
        """Every run's ``trajectory.parquet`` (a row per run, step and robot)."""
        return self.table("trajectory")

    def table(self, name: str, columns: Sequence[str] | None = None) -> pd.DataFrame:
        """One table of every run, concatenated, the identity columns first; ``columns``: only
        these (identity columns are always included; a column a run lacks is null there)."""
        import pyarrow as pa

        if name not in R.TABLES:
            raise AnalysisError(f"no table {name!r}; tables: {', '.join(R.TABLES)}")
        parts = [
            _read_run_table(Path(row.path) / f"{name}.parquet", row, columns)
            for row in self.runs[["path", *IDENTITY, "label"]].itertuples(index=False)
        ]
        if not parts:
            return pd.DataFrame(columns=[*IDENTITY, "label"])
        return pa.concat_tables(parts, promote_options="permissive").to_pandas()

    def final_structures(self) -> pd.DataFrame:
        """How many robots of the final generation of every structure-learning run ended with
        each structure: ``config_hash``, ``structure`` (``"A>B>..."``), ``robots``."""
        columns = ["config_hash", "structure", "robots"]
        if "structure.mode" not in self.runs.columns:
            return pd.DataFrame(columns=columns)
        frames = []
        learning = self.runs[self.runs["structure.mode"] == "learned"]
        for path, run_hash in zip(learning["path"], learning["config_hash"], strict=True):
            last = parquet_rows(Path(path) / "generations.parquet")
            counts = final_structures(Path(path) / "trials.parquet", last)
            frames.append(
                pd.DataFrame({"config_hash": run_hash, "structure": counts.index, "robots": counts})
            )
        if not frames:
            return pd.DataFrame(columns=columns)
        return pd.concat(frames, ignore_index=True)[columns]

    def only(self, config_hashes) -> Results:
        """The runs with these config hashes (e.g. the runs of one sweep), with their tables."""
        return self._subset(self.runs["config_hash"].isin(set(config_hashes)).to_numpy(bool))

    def where(self, *conditions: str) -> Results:
        """The runs matching every ``KEY=VALUE`` (a column of [`runs`][], the value as written in
        an override: ``60``, ``exact``, ``[2.0,3.0]``); AnalysisError (one line) for a malformed
        condition, an unknown key or a condition no run meets."""
        keep = np.ones(len(self.runs), dtype=bool)
        for condition in conditions:
            key, value = parse_condition(condition)
            if key not in self.runs.columns or key == "path":
                raise AnalysisError(unknown_key(key, self.runs.columns, "--where"))
            column = self.runs[key]
            hit = column.map(lambda v, value=value: value_matches(v, value)).to_numpy(bool)
            if not (keep & hit).any():
                present = sorted({format_value(plain(v)) for v in column[keep]})
                shown = ", ".join(present[:8]) + (", ..." if len(present) > 8 else "")
                raise AnalysisError(
                    f"--where {condition} matches no run ({key} here: {shown or 'none'})"
                )
            keep &= hit
        return self._subset(keep)

    def _subset(self, keep: np.ndarray) -> Results:
        runs = self.runs[keep].reset_index(drop=True)
        hashes = set(runs["config_hash"])
        return Results(
            self.root,
            named(runs, self._configs, self._defaults),
            {h: c for h, c in self._configs.items() if h in hashes},
            {h: m for h, m in self._manifests.items() if h in hashes},
            list(self.skipped),
            self._defaults,
        )


# --------------------------------------------------------------------------- runs


def _identify(run: R.Run) -> dict:
    """The runs-frame row of a complete run (no config keys); ValueError (one line) if unusable."""
    config, manifest = run.config, run.manifest
    if not isinstance(config, dict):
        raise ValueError("config.yaml is not a mapping")
    case = config.get("case", manifest.get("case"))
    seed = config.get("seed", manifest.get("seed"))
    if not case or seed is None:
        raise ValueError("config.yaml has no case or seed")
    simulator = config.get("simulator")
    task = str(simulator.get("name", "lifting")) if isinstance(simulator, dict) else "lifting"
    rows = {name: parquet_rows(run.path / R.table_file(name)) for name in R.TABLES}
    expected = (config.get("ga") or {}).get("generations")
    if expected is not None and rows["generations"] != int(expected):
        raise ValueError(f"generations.parquet has {rows['generations']} of {expected} generations")
    if rows["generations"] == 0:
        raise ValueError("generations.parquet has no rows")
    variant = manifest.get("variant")
    row: dict[str, Any] = {
        "task": task,
        "case": str(case),
        "variant": variant if isinstance(variant, str) else None,
        "seed": int(seed),
        "group_hash": str(manifest.get("group_hash") or group_hash(config)),
        "config_hash": str(manifest.get("config_hash") or config_hash(config)),
    }
    row.update({key: manifest.get(key) for key in _MANIFEST_COLUMNS + _RESULT_COLUMNS})
    timings = manifest.get("timings") if isinstance(manifest.get("timings"), dict) else {}
    return row | {key: timings.get(key) for key in _TIMINGS} | {"path": str(run.path)}


def _runs_frame(rows: list[dict], configs: dict[str, dict]) -> pd.DataFrame:
    """Identity, then every config key flattened (in the config's own order), then the manifest's
    fields and the path; sorted by task, case (paper order), variant (defaults first, then by
    the number of keys changed), seed."""
    flat = [{k: hashable(v) for k, v in flatten(configs[r["config_hash"]]).items()} for r in rows]
    keys = list(dict.fromkeys(k for f in flat for k in f if k not in _OWN))
    info = [*_MANIFEST_COLUMNS, *_RESULT_COLUMNS, *_TIMINGS, "path"]
    records = [
        {
            **{k: row[k] for k in IDENTITY},
            **{k: f.get(k) for k in keys},
            **{k: row[k] for k in info},
        }
        for row, f in zip(rows, flat, strict=True)
    ]
    frame = pd.DataFrame.from_records(records, columns=[*IDENTITY, *keys, *info])

    def place(i: int) -> tuple:  # defaults first, then fewer changed keys first
        r, v = records[i], records[i]["variant"]
        return (r["task"], case_rank(r["case"]), r["case"], v != "", v.count("="), v, r["seed"])

    return frame.iloc[sorted(range(len(frame)), key=place)].reset_index(drop=True)


def _read_run_table(path: Path, run: Any, columns: Sequence[str] | None):
    """One run's table with the identity columns first, their values from the runs frame (a run
    written before a column existed, or with a wrong one, reads as the runs frame says)."""
    import pyarrow as pa

    table, n = read_present(path, [c for c in columns if c not in IDENTITY] if columns else None)
    own = [*IDENTITY, "label"]  # the identity, then the group's name
    identity = [
        pa.array(np.full(n, getattr(run, key), np.int64 if key == "seed" else object))
        for key in own
    ]
    rest = [c for c in table.column_names if c not in own]
    return pa.table(identity + [table[c] for c in rest], names=[*own, *rest])


def skip_reason(path: Path) -> str:
    """Why a run folder that [`coevo.results.find_runs`][coevo.results.tree.find_runs] did not find
    complete is skipped."""
    failed = R.read_json(path / R.FAILED)
    if failed is not None:
        error = " ".join(str(failed.get("error", "")).split())
        error = error if len(error) <= 100 else error[:97] + "..."
        return f"failed ({error})" if error else "failed"
    manifest = R.read_json(path / R.MANIFEST)
    if manifest is not None and manifest.get("status") == "complete":
        return "config.yaml is unreadable"
    if (path / R.MANIFEST).exists():
        return "manifest.json is unreadable or not complete"
    return "incomplete (no manifest.json)"
