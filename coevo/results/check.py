"""Checks of a tree's runs beyond their manifests' sizes and hashes."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from coevo.results.layout import DEFAULT_TASK, table_file, variant
from coevo.results.tree import Run


def mislabelled(runs: Sequence[Run]) -> list[Path]:
    """The runs written before the identity columns were checked (manifests without a
    ``group_hash``) whose tables name another variant than their config has: coevo before 0.2
    wrote an empty one from sweep workers."""
    import pyarrow.parquet as pq

    from coevo.config.case_defaults import defaults_or_none

    out = []
    for run in runs:
        if "group_hash" in run.manifest:
            continue
        sim = run.config.get("simulator")
        task = str(sim.get("name", DEFAULT_TASK)) if isinstance(sim, dict) else DEFAULT_TASK
        reference = defaults_or_none(run.config.get("case", ""), task)
        if reference is None:
            continue
        want = variant(run.config, reference) or ""
        try:
            table = pq.read_table(run.path / table_file("generations"), columns=["variant"])
        except Exception:  # no such column, or unreadable: nothing to compare
            continue
        if set(table["variant"].to_pylist()) != {want}:
            out.append(run.path)
    return out
