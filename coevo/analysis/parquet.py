"""Reading one run's Parquet tables with pyarrow (row counts, columns as arrays, final structures);
every failure is a ValueError or AnalysisError of one line naming the file."""

from __future__ import annotations

import re
from collections.abc import Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from coevo.errors import AnalysisError


def _reason(exc: BaseException) -> str:
    """One short line from an exception."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    text = re.sub(r"^Could not open Parquet input source '[^']*': ", "", text)
    return text if len(text) <= 140 else text[:137] + "..."


@contextmanager
def _reading(path: Path):
    """Any failure inside as a ValueError of one line naming the file, missing or unreadable."""
    try:
        yield
    except FileNotFoundError:
        raise ValueError(f"{path.name} is missing") from None
    except Exception as exc:  # pyarrow raises several types for a corrupt file
        raise ValueError(f"{path.name} is unreadable ({_reason(exc)})") from None


def parquet_rows(path: Path) -> int:
    """The number of rows of a Parquet file, from its footer; ValueError (one line) if the file is
    missing or unreadable."""
    import pyarrow.parquet as pq

    with _reading(path):
        return pq.read_metadata(path).num_rows


def open_parquet(path: Path):
    """A ``pyarrow.parquet.ParquetFile`` (its footer read once; close it, or use it in a
    ``with``); ValueError (one line) if the file is missing or unreadable."""
    import pyarrow.parquet as pq

    with _reading(path):
        return pq.ParquetFile(path)


def read_columns(file, path: Path, columns: Sequence[str] | None):
    """``columns`` (all for None) of an open ParquetFile; ValueError (one line) if unreadable."""
    with _reading(path):
        return file.read(columns=list(columns) if columns is not None else None)


def read_parquet(path: Path):
    """A pyarrow Table; ValueError (one line) if the file is missing or unreadable."""
    with open_parquet(path) as file:
        return read_columns(file, path, None)


def read_present(path: Path, columns: Sequence[str] | None):
    """(those ``columns`` the file has, all for None, as a pyarrow Table; its number of rows) of
    one run's table; AnalysisError (one line) if unreadable."""
    try:
        with open_parquet(path) as file:
            names = set(file.schema_arrow.names)
            wanted = None if columns is None else [c for c in columns if c in names]
            return read_columns(file, path, wanted), file.metadata.num_rows
    except (OSError, ValueError) as exc:
        raise AnalysisError(f"{path}: {exc}") from None


def run_columns(path: Path, columns: Sequence[str]) -> dict[str, np.ndarray]:
    """Numeric ``columns`` of one run's table as float arrays (NaN where null; all NaN for a
    column the file lacks), read in one pass. AnalysisError (one line) if unreadable."""
    table, n = read_present(path, columns)
    return {  # nulls become NaN (integers become floats then)
        c: np.asarray(table[c].to_numpy(), dtype=float)
        if c in table.column_names
        else np.full(n, np.nan)
        for c in columns
    }


def final_structure_values(path: Path, generation: int) -> list[Any]:
    """The final structures (``"A>B>..."``) of ``generation`` of one run, a pyarrow array per
    robot; ValueError (one line) if the file is unreadable or has no such rows."""
    import pyarrow.compute as pc

    with open_parquet(path) as file:
        names = [n for n in file.schema_arrow.names if n.startswith("structure_r")]
        if not names:
            raise ValueError(f"{path.name} has no structure_r* columns")
        table = read_columns(file, path, ["generation", *names])
    table = table.filter(pc.equal(table["generation"], generation))
    if table.num_rows == 0:
        raise ValueError(f"{path.name} has no rows for generation {generation}")
    return [table[n] for n in names]


def structure_counts(columns: Sequence[Any]) -> pd.Series:
    """Structure -> robots, sorted, of arrays of [`final_structure_values`][] (runs pooled)."""
    import pyarrow as pa

    if len({c.type for c in columns}) == 1:  # one conversion for all
        chunks = [chunk for c in columns for chunk in c.chunks]
        values = pa.chunked_array(chunks, columns[0].type).to_pandas()
    else:
        values = pd.concat([c.to_pandas() for c in columns], ignore_index=True)
    return values.astype(str).value_counts().sort_index()


def final_structures(path: Path, generation: int) -> pd.Series:
    """[`structure_counts`][] of one run's ``generation``; ValueError (one line) if unreadable."""
    return structure_counts(final_structure_values(path, generation))
