"""A run's tables as Parquet, each starting with the run's identity ([`IDENTITY`][]; one type a
column in every file, docs/results.md), and its manifest."""

from __future__ import annotations

import datetime as _dt
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pyarrow as pa

from coevo.config.convert import config_hash, group_hash
from coevo.results import durable
from coevo.results.durable import file_record, fsync, write_json
from coevo.results.layout import CHAMPION, MANIFEST, PART, TABLES, table_file
from coevo.results.versions import environment
from coevo.version import __version__


class Identity(NamedTuple):
    """Who a run is: the columns every one of its tables starts with."""

    task: str
    case: str
    variant: str
    seed: int
    group_hash: str
    config_hash: str


IDENTITY = Identity._fields


def identity(config: dict, variant: str | None) -> Identity:
    """The identity of a run of ``config`` whose folder's variant segment is ``variant``."""
    return Identity(
        task=str(config["simulator"]["name"]),
        case=str(config["case"]),
        variant=variant or "",
        seed=int(config["seed"]),
        group_hash=group_hash(config),
        config_hash=config_hash(config),
    )


def identify(table: dict[str, np.ndarray], who: Identity) -> dict[str, np.ndarray]:
    """A table (ordered columns of equal length) with the identity columns first."""
    n = len(next(iter(table.values())))
    ids = {k: np.full(n, v, np.int64 if k == "seed" else object) for k, v in who._asdict().items()}
    return ids | {k: v for k, v in table.items() if k not in IDENTITY}


def arrow_table(columns: dict):
    """A table (ordered NumPy columns; a 2-D one is a list column) as a pyarrow Table, built
    from the arrays' buffers (``pa.array`` would import pandas, 0.3 s). NaN is written as null."""
    return pa.Table.from_arrays([_arrow_array(v) for v in columns.values()], names=list(columns))


def _arrow_array(values):
    values = np.asarray(values)
    if values.ndim == 2:  # a list column: one list of ``width`` values per row
        rows, width = values.shape
        offsets = np.arange(0, rows * width + 1, width, dtype=np.int32)
        return pa.ListArray.from_arrays(_arrow_array(offsets), _arrow_array(values.ravel()))
    n = len(values)
    if values.dtype == object or values.dtype.kind == "U":
        return _strings(values.tolist(), n)
    if values.dtype == np.bool_:
        bits = np.packbits(values, bitorder="little")
        return pa.Array.from_buffers(pa.bool_(), n, [None, pa.py_buffer(bits)])
    if values.dtype.kind in "iuf":
        data = pa.py_buffer(np.ascontiguousarray(values))
        valid = None
        if values.dtype.kind == "f" and np.isnan(values).any():  # not applicable: null
            valid = pa.py_buffer(np.packbits(~np.isnan(values), bitorder="little"))
        return pa.Array.from_buffers(pa.from_numpy_dtype(values.dtype), n, [valid, data])
    return pa.array(values)


def _strings(values: list, n: int):
    """A string column, each distinct value encoded once (tables repeat few strings)."""
    if n and values.count(values[0]) == n:  # a constant column (the identity): at once
        one = str(values[0]).encode()
        offsets, data = np.arange(n + 1, dtype=np.int64) * len(one), one * n
    else:
        index: dict = {}
        inverse = np.fromiter((index.setdefault(v, len(index)) for v in values), np.int64, n)
        encoded = [str(v).encode() for v in index]
        offsets = np.zeros(n + 1, np.int64)
        np.cumsum(np.array([len(e) for e in encoded], np.int64)[inverse], out=offsets[1:])
        data = b"".join([encoded[i] for i in inverse.tolist()])
    return pa.Array.from_buffers(
        pa.large_string(), n, [None, pa.py_buffer(offsets), pa.py_buffer(data)]
    )


def write_parquet(table, path: Path) -> None:
    """Write a table to Parquet, dictionary-encoding its string columns only: the float columns
    (fitness, the episode rewards) hardly repeat, and trying costs half the write."""
    import pyarrow.parquet as pq

    strings = [f.name for f in table.schema if pa.types.is_large_string(f.type)]
    pq.write_table(table, path, use_dictionary=strings)


def write_run(
    staging: Path, result, config: dict, who: Identity, overrides: Sequence[str], code: str
) -> dict:
    """Write a finished run into its staging folder ([`coevo.results.state.prepare`][]): tables
    (``X.parquet.part``), champion, and last the manifest, recording every file's final name, size
    and SHA-256; each flushed to disk. Returns the manifest."""
    for name in TABLES:
        table = arrow_table(identify(result.tables[name], who))
        part = staging / (table_file(name) + PART)
        durable.write_atomic(part, lambda tmp, t=table: write_parquet(t, tmp))
    write_json(staging / CHAMPION, result.champion)
    fsync(staging)
    files = {}
    for p in sorted(staging.iterdir()):
        if p.is_file() and not p.name.startswith(".") and p.name != MANIFEST:
            files[p.name.removesuffix(PART)] = file_record(p)
    last = {k: v[-1] for k, v in result.tables["generations"].items()}
    timings = dict(result.timings)
    if timings.get("seconds"):
        timings["robot_steps_per_s"] = timings["robot_steps"] / timings["seconds"]
    manifest = {
        "status": "complete",
        "coevo_version": __version__,
        "versions": environment(),
        "code_digest": code,
        **who._asdict(),
        "overrides": list(overrides),
        "finished": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "final_fitness_mean": float(last["fitness_mean"]),
        "final_fitness_best": float(last["fitness_best"]),
        "timings": timings,
        "files": files,
    }
    write_json(staging / MANIFEST, manifest)
    fsync(staging)
    return manifest
