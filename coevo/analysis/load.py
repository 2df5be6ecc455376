"""``coevo.load(DIR)``: every complete run below a folder, as tidy pandas frames.

>>> import coevo
>>> r = coevo.load("outputs/")
>>> r.runs            # one row per complete run: identity, every config key, manifest, timings
>>> r.generations     # every run's generations.parquet, with task, variant and config_hash
>>> r.where("structure.search=exact", "case=hand_learn").runs

The runs are found by :func:`coevo.results.find_runs` (a folder with a complete manifest). A
complete run whose config has no case or seed, whose Parquet tables are missing or unreadable, or
whose generations table holds another number of rows than ``ga.generations``, is skipped with one
line in :attr:`Results.warnings`; so is a second copy of a run (same config hash, e.g. in two
sweeps). Only the files' footers are read for that, so loading the runs of a large tree is fast;
the tables are read when first asked for (each once).

**Identity** of a run, in every frame: ``task`` (= ``simulator.name``), ``case``, ``variant``,
``seed``, ``config_hash``. ``variant`` names the keys whose values differ from the defaults of the
run's case and task, as the run folder does (``structure.candidates=60,structure.search=exact``;
empty for the defaults); it is the manifest's ``variant`` when the writer recorded one, else it is
derived from ``config.yaml`` the way the writer names the folder. ``config_hash`` is the manifest's
(or, without one, the hash of ``config.yaml``); it identifies a run, so it is the key to join the
tables to :attr:`Results.runs`. A table that carries these columns already keeps its own."""

from __future__ import annotations

import difflib
import functools
import math
import re
from collections.abc import Iterable, Sequence
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml

from coevo import results as R
from coevo.analysis import AnalysisError
from coevo.analysis.cases import case_rank

IDENTITY = ("task", "case", "variant", "seed", "config_hash")
_MANIFEST_COLUMNS = ("code_digest", "coevo_version", "finished")
_RESULT_COLUMNS = ("final_fitness_mean", "final_fitness_best")
_TIMINGS = ("seconds", "kernel_seconds", "robot_steps", "robot_steps_per_s")
_OWN = {"seed", "case"}  # config keys that are identity columns already


def load(root: Path | str) -> Results:
    """Every complete run below ``root`` (a run folder, a sweep, or a tree of sweeps); see the
    module docstring. AnalysisError (one line) if ``root`` is missing or holds no usable run."""
    root = Path(root)
    if not root.exists():
        raise AnalysisError(f"{root} does not exist")
    if not root.is_dir():
        raise AnalysisError(f"{root} is not a folder")
    found = R.find_runs(root)
    complete, other = found.complete, found.other
    skipped = [(p, skip_reason(p)) for p in other]
    skipped += [(p, f"damaged ({why}); the next sweep redoes it") for p, why in found.damaged]
    rows: list[dict] = []
    configs: dict[str, dict] = {}
    manifests: dict[str, dict] = {}
    first: dict[str, Path] = {}
    for run in complete:
        try:
            row = _identify(run)
        except ValueError as exc:
            skipped.append((run.path, str(exc)))
            continue
        twin = first.get(row["config_hash"])
        if twin is not None:
            skipped.append((run.path, f"duplicate of {twin} (same config)"))
            continue
        first[row["config_hash"]] = run.path
        rows.append(row)
        configs[row["config_hash"]] = run.config
        manifests[row["config_hash"]] = run.manifest
    if not rows:
        if not complete and not other and not found.damaged:
            raise AnalysisError(
                f"no run folders under {root} (looked for <case>/seed=<k>/ folders)"
            )
        detail = f": {skipped[0][0]}: {skipped[0][1]}" if skipped else ""
        more = f" (and {len(skipped) - 1} more)" if len(skipped) > 1 else ""
        raise AnalysisError(f"no complete runs under {root}{detail}{more}")
    defaults = case_defaults({(r["task"], r["case"]) for r in rows})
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
    return Results(root, _runs_frame(rows, configs), configs, manifests, skipped, defaults)


class Results:
    """The complete runs of a tree: :attr:`runs`, the lazily read tables :attr:`generations`,
    :attr:`trials` and :attr:`trajectory`, and what was skipped (:attr:`warnings`)."""

    def __init__(
        self,
        root: Path,
        runs: pd.DataFrame,
        configs: dict[str, dict],
        manifests: dict[str, dict],
        skipped: list[tuple[Path, str]],
        defaults: dict[tuple[str, str], dict | None],
    ) -> None:
        self.root = Path(root)
        self.runs = runs
        self._configs = configs
        self._manifests = manifests
        self.skipped = skipped
        self._defaults = defaults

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
            self._defaults.update(case_defaults({(task, case)}))
        return self._defaults[(task, case)]

    @cached_property
    def generations(self) -> pd.DataFrame:
        """Every run's ``generations.parquet`` (a row per run and generation)."""
        return self.table("generations")

    @cached_property
    def trials(self) -> pd.DataFrame:
        """Every run's ``trials.parquet`` (a row per run and trial: large for a big tree; read
        only the columns you need with ``table("trials", columns=[...])``)."""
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
        parts = []
        for row in self.runs[["path", *IDENTITY]].itertuples(index=False):
            parts.append(_read_run_table(Path(row.path) / f"{name}.parquet", row, columns))
        if not parts:
            return pd.DataFrame(columns=list(IDENTITY))
        table = pa.concat_tables(parts, promote_options="permissive")
        return table.to_pandas()

    def final_structures(self) -> pd.DataFrame:
        """For every run of a structure-learning case: how many robots (all robots of all trials
        of the final generation) ended with each structure. Columns: ``config_hash``,
        ``structure`` (``"A>B>..."``, highest layer first), ``robots``."""
        columns = ["config_hash", "structure", "robots"]
        if "structure.mode" not in self.runs.columns:
            return pd.DataFrame(columns=columns)
        frames = []
        learning = self.runs[self.runs["structure.mode"] == "learned"]
        for path, config_hash in zip(learning["path"], learning["config_hash"], strict=True):
            last = parquet_rows(Path(path) / "generations.parquet")
            counts = final_structures(Path(path) / "trials.parquet", last)
            frames.append(
                pd.DataFrame(
                    {"config_hash": config_hash, "structure": counts.index, "robots": counts}
                )
            )
        if not frames:
            return pd.DataFrame(columns=columns)
        return pd.concat(frames, ignore_index=True)[columns]

    def where(self, *conditions: str) -> Results:
        """The runs matching every ``KEY=VALUE`` (a flattened config key such as
        ``structure.search``, or ``task``, ``case``, ``variant``, ``seed``, ``code_digest``,
        ``coevo_version``). A value matches as a config value would be written in an override
        (``60``, ``exact``, ``[2.0,3.0]``, ``true``). AnalysisError (one line) for a malformed
        condition, an unknown key or a condition no run meets."""
        keep = np.ones(len(self.runs), dtype=bool)
        for condition in conditions:
            key, value = parse_condition(condition)
            if key not in self.runs.columns or key == "path":
                raise AnalysisError(unknown_key(key, self.runs.columns, "--where"))
            column = self.runs[key]
            hit = column.map(lambda v, value=value: value_matches(v, value)).to_numpy(bool)
            if not (keep & hit).any():
                present = sorted({R.format_value(_plain(v)) for v in column[keep]})
                shown = ", ".join(present[:8]) + (", ..." if len(present) > 8 else "")
                raise AnalysisError(
                    f"--where {condition} matches no run ({key} here: {shown or 'none'})"
                )
            keep &= hit
        runs = self.runs[keep].reset_index(drop=True)
        hashes = set(runs["config_hash"])
        return Results(
            self.root,
            runs,
            {h: c for h, c in self._configs.items() if h in hashes},
            {h: m for h, m in self._manifests.items() if h in hashes},
            list(self.skipped),
            self._defaults,
        )


# --------------------------------------------------------------------------- runs


def _identify(run: R.Run) -> dict:
    """The runs-frame row of one complete run (config keys added later); ValueError (one line)
    if it cannot be used."""
    from coevo.config import config_hash

    config, manifest = run.config, run.manifest
    if not isinstance(config, dict):
        raise ValueError("config.yaml is not a mapping")
    case = config.get("case", manifest.get("case"))
    seed = config.get("seed", manifest.get("seed"))
    if not case or seed is None:
        raise ValueError("config.yaml has no case or seed")
    simulator = config.get("simulator")
    task = str(simulator.get("name", "lifting")) if isinstance(simulator, dict) else "lifting"
    rows = {}
    for name in R.TABLES:
        rows[name] = parquet_rows(run.path / f"{name}.parquet")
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
        "config_hash": str(manifest.get("config_hash") or config_hash(config)),
    }
    for key in _MANIFEST_COLUMNS + _RESULT_COLUMNS:
        row[key] = manifest.get(key)
    timings = manifest.get("timings") if isinstance(manifest.get("timings"), dict) else {}
    for key in _TIMINGS:
        row[key] = timings.get(key)
    row["path"] = str(run.path)
    return row


def _runs_frame(rows: list[dict], configs: dict[str, dict]) -> pd.DataFrame:
    """Identity, then every config key flattened (in the config's own order), then the manifest's
    fields and the path; sorted by task, case (paper order), variant (defaults first, then by
    the number of keys changed), seed."""
    keys: dict[str, None] = {}
    flat = []
    for row in rows:
        f = {k: hashable(v) for k, v in R.flatten(configs[row["config_hash"]]).items()}
        flat.append(f)
        keys.update(dict.fromkeys(k for k in f if k not in _OWN))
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
    order = sorted(
        range(len(frame)),
        key=lambda i: (
            records[i]["task"],
            case_rank(records[i]["case"]),
            records[i]["case"],
            records[i]["variant"] != "",
            records[i]["variant"].count("="),  # fewer changed keys first
            records[i]["variant"],
            records[i]["seed"],
        ),
    )
    return frame.iloc[order].reset_index(drop=True)


def hashable(value: Any) -> Any:
    """Lists become tuples, so that config values can be grouped and compared."""
    if isinstance(value, list):
        return tuple(hashable(v) for v in value)
    return value


def _plain(value: Any) -> Any:
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    return value


def case_defaults(pairs: Iterable[tuple[str, str]]) -> dict[tuple[str, str], dict | None]:
    """The default config of each (task, case), as ``coevo run simulator=TASK case=CASE`` would
    compose it; None for a pair coevo cannot build here (a task that is not installed, a case it
    does not know). Built from the config schema (``coevo.config.Config``), whose defaults the
    files of ``conf/`` repeat (a test checks that the two agree), because composing with Hydra
    takes about 0.2 s a case. The dict is :func:`coevo.config.to_dict`'s, made from the dataclasses
    directly (:func:`_plain_config`): ``to_dict`` goes through OmegaConf, 0.3 s to import and
    0.05 s a case (a test checks that the two agree for every task and case)."""
    from coevo import tasks
    from coevo.config import CASES, BehavioursConf, Config, StructureConf

    out: dict[tuple[str, str], dict | None] = {}
    for task_name, case in sorted(set(pairs)):
        if case not in CASES:
            out[(task_name, case)] = None
            continue
        try:
            task = tasks.get(task_name)
        except tasks.TaskError:
            out[(task_name, case)] = None
            continue
        kind, mode = CASES[case]
        config = Config(
            case=case,
            simulator=task.params(),
            behaviours=BehavioursConf(kind=kind),
            structure=StructureConf(mode=mode, order=list(task.hand_order)),
        )
        out[(task_name, case)] = _plain_config(config)
    return out


def _plain_config(value: Any, hint: Any = None) -> Any:
    """A config dataclass as the plain dict :func:`coevo.config.to_dict` gives: fields in order,
    enums as their values, lists as lists, an int in a ``float`` field as a float."""
    import dataclasses
    import enum

    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        hints = _field_hints(type(value))
        return {
            f.name: _plain_config(getattr(value, f.name), hints.get(f.name))
            for f in dataclasses.fields(value)
        }
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, list | tuple):
        return [_plain_config(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain_config(v) for k, v in value.items()}
    if isinstance(value, int) and not isinstance(value, bool) and hint in (float, float | None):
        return float(value)
    return value


@functools.cache
def _field_hints(cls: type) -> dict[str, Any]:
    import typing

    try:
        return typing.get_type_hints(cls)
    except (NameError, TypeError):  # an annotation that cannot be resolved here: no coercion
        return {}


# --------------------------------------------------------------------------- tables


def _reason(exc: BaseException) -> str:
    """One short line from an exception."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    text = re.sub(r"^Could not open Parquet input source '[^']*': ", "", text)
    return text if len(text) <= 140 else text[:137] + "..."


def parquet_rows(path: Path) -> int:
    """The number of rows of a Parquet file, from its footer; ValueError (one line) if the file is
    missing or unreadable."""
    import pyarrow.parquet as pq

    try:
        return pq.read_metadata(path).num_rows
    except FileNotFoundError:
        raise ValueError(f"{path.name} is missing") from None
    except Exception as exc:  # pyarrow raises several types for a corrupt file
        raise ValueError(f"{path.name} is unreadable ({_reason(exc)})") from None


def open_parquet(path: Path):
    """A ``pyarrow.parquet.ParquetFile`` (its footer read once, for the schema, the row count and
    the data; close it, or use it in a ``with``); ValueError (one line) if the file is missing
    or unreadable."""
    import pyarrow.parquet as pq

    try:
        return pq.ParquetFile(path)
    except FileNotFoundError:
        raise ValueError(f"{path.name} is missing") from None
    except Exception as exc:  # pyarrow raises several types for a corrupt file
        raise ValueError(f"{path.name} is unreadable ({_reason(exc)})") from None


def _read(file, path: Path, columns: Sequence[str] | None):
    """``columns`` (all for None) of an open ParquetFile; ValueError (one line) if unreadable."""
    try:
        return file.read(columns=list(columns) if columns is not None else None)
    except Exception as exc:
        raise ValueError(f"{path.name} is unreadable ({_reason(exc)})") from None


def read_parquet(path: Path, columns: Sequence[str] | None = None, filters=None):
    """A pyarrow Table; ValueError (one line) if the file is missing or unreadable."""
    if filters is not None:
        import pyarrow.parquet as pq

        try:
            return pq.read_table(path, columns=list(columns) if columns else None, filters=filters)
        except FileNotFoundError:
            raise ValueError(f"{path.name} is missing") from None
        except Exception as exc:
            raise ValueError(f"{path.name} is unreadable ({_reason(exc)})") from None
    with open_parquet(path) as file:
        return _read(file, path, list(columns) if columns else None)


def _read_run_table(path: Path, run: Any, columns: Sequence[str] | None):
    """One run's table with the identity columns first (added where the file lacks them)."""
    import pyarrow as pa

    try:
        with open_parquet(path) as file:
            names = file.schema_arrow.names
            wanted = [c for c in columns if c in names] if columns is not None else None
            table = _read(file, path, wanted) if wanted != [] else pa.table({})
            n = file.metadata.num_rows
    except (OSError, ValueError) as exc:
        raise AnalysisError(f"{path}: {exc}") from None
    identity = []
    for key in IDENTITY:
        if key in table.column_names:
            identity.append(table[key])
        else:
            identity.append(pa.array([getattr(run, key)] * n))
    rest = [c for c in table.column_names if c not in IDENTITY]
    return pa.table(identity + [table[c] for c in rest], names=[*IDENTITY, *rest])


def run_columns(path: Path, columns: Sequence[str]) -> dict[str, np.ndarray]:
    """Numeric ``columns`` of one run's table as float arrays (NaN where null; all NaN for a
    column the file lacks), read in one pass. AnalysisError (one line) if unreadable."""
    try:
        with open_parquet(path) as file:
            names = set(file.schema_arrow.names)
            table = _read(file, path, [c for c in columns if c in names])
            n = file.metadata.num_rows
    except (OSError, ValueError) as exc:
        raise AnalysisError(f"{path}: {exc}") from None
    out = {}
    for c in columns:
        if c in names:
            column = table[c].to_numpy()  # nulls become NaN (integers become floats then)
            out[c] = np.asarray(column, dtype=float) if column.dtype != float else column
        else:
            out[c] = np.full(n, np.nan)
    return out


def final_structure_values(path: Path, generation: int) -> list[Any]:
    """The final structures (``"A>B>..."``) of the robots of every trial of ``generation`` of
    one run: a pyarrow array per robot column. ValueError (one line) if the file is unreadable or
    has no such rows."""
    import pyarrow.compute as pc

    with open_parquet(path) as file:
        names = [n for n in file.schema_arrow.names if n.startswith("structure_r")]
        if not names:
            raise ValueError(f"{path.name} has no structure_r* columns")
        table = _read(file, path, ["generation", *names])
    table = table.filter(pc.equal(table["generation"], generation))
    if table.num_rows == 0:
        raise ValueError(f"{path.name} has no rows for generation {generation}")
    return [table[n] for n in names]


def structure_counts(columns: Sequence[Any]) -> pd.Series:
    """Structure string -> number of robots, sorted by structure, of the arrays of
    :func:`final_structure_values` (of one run, or of several runs pooled)."""
    import pyarrow as pa

    if len({c.type for c in columns}) == 1:  # one conversion for all
        chunks = [chunk for c in columns for chunk in c.chunks]
        values = pa.chunked_array(chunks, columns[0].type).to_pandas()
    else:
        values = pd.concat([c.to_pandas() for c in columns], ignore_index=True)
    return values.astype(str).value_counts().sort_index()


def final_structures(path: Path, generation: int) -> pd.Series:
    """How many robots (all robots of all trials of ``generation``) of one run ended in each
    structure: structure string -> count, sorted. ValueError (one line) if unreadable."""
    return structure_counts(final_structure_values(path, generation))


def skip_reason(path: Path) -> str:
    """Why a run folder that :func:`coevo.results.find_runs` did not find complete is skipped."""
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


# --------------------------------------------------------------------------- --where


def parse_condition(condition: str) -> tuple[str, str]:
    """``"KEY=VALUE"`` as (key, value); AnalysisError (one line) if malformed."""
    key, sep, value = condition.partition("=")
    key = key.strip()
    if not sep or not key:
        raise AnalysisError(
            f"--where takes KEY=VALUE (e.g. structure.search=exact), got {condition!r}"
        )
    return key, value.strip()


def unknown_key(key: str, columns: Iterable[str], option: str) -> str:
    known = [c for c in columns if c != "path"]
    close = difflib.get_close_matches(key, known, n=3, cutoff=0.85)
    hint = (
        f"did you mean {' or '.join(close)}?"
        if close
        else (
            "keys: task, case, variant, seed, code_digest, coevo_version and the flattened config "
            "keys (e.g. structure.search, ga.p_hard)"
        )
    )
    return f"{option}: unknown key '{key}'; {hint}"


def value_matches(actual: Any, text: str) -> bool:
    """Whether a config value equals the value written ``text`` in an override."""
    actual = _plain(actual)
    if R.format_value(actual) == text or (actual is None and text in ("", "null", "None", "~")):
        return True
    try:
        parsed = yaml.safe_load(text)
    except yaml.YAMLError:
        return False
    return _same(actual, parsed) or (
        isinstance(actual, int | float)
        and not isinstance(actual, bool)
        and _same_number(actual, text)
    )


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, bool) or isinstance(b, bool):
        return isinstance(a, bool) and isinstance(b, bool) and a == b
    if isinstance(a, int | float) and isinstance(b, int | float):
        return float(a) == float(b) or (math.isnan(float(a)) and math.isnan(float(b)))
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return a == b


def _same_number(a: float, text: str) -> bool:
    try:
        return float(a) == float(text)
    except ValueError:
        return False
