"""The report's tables ([`coevo.analysis.report`][]): which columns of the summary and the
comparisons it shows, under which names, and how a cell is written."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

SUMMARY_SHOWN = [
    ("label", "group"),
    ("seeds", "runs"),
    ("final_mean", "final mean"),
    ("final_std", "s.d."),
    ("final_ci_low", "CI low"),
    ("final_ci_high", "CI high"),
    ("final_best_mean", "best trial (mean)"),
    ("last6_mean", "last 6 gens"),
    ("best_trial", "best trial"),
    ("best_seed", "seed"),
    ("best_generation", "gen."),
    ("gen_to_90", "gen. to 90 %"),
    ("optimum", "optimum"),
    ("final_of_optimum", "of the optimum"),
    ("same_as", "same numbers as"),
    ("note", "note"),
]
COMPARISONS_SHOWN = [
    ("a", "a"),
    ("b", "b"),
    ("test", "test"),
    ("n_a", "n a"),
    ("n_b", "n b"),
    ("diff", "mean a - b"),
    ("p", "p"),
    ("p_holm", "p Holm"),
    ("p_floor", "floor"),
    ("rank_biserial_paired", "r (paired)"),
    ("a12", "A12"),
    ("hedges_g", "Hedges g"),
    ("note", "note"),
]
_P_COLUMNS = {"p", "p_holm", "p_mwu", "p_welch", "p_wilcoxon", "p_floor"}
_SHARES = {"final_of_optimum"}  # shown as percentages
_WHEN_KNOWN = {"optimum", "final_of_optimum"}  # shown only when some group has one (coevo optimum)


def number(value: Any, column: str = "") -> str:
    """A table cell: p-values in scientific notation below 0.001, other floats to 4 decimals,
    integers as they are, missing values as an en dash."""
    import pandas as pd

    if value is None or value is pd.NA or (isinstance(value, float) and math.isnan(value)):
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if hasattr(value, "item"):  # numpy and pandas scalars
        value = value.item()
    if isinstance(value, float):
        if column in _SHARES:
            return f"{100 * value:.1f} %"
        if column in _P_COLUMNS and 0 < value < 1e-3:
            return f"{value:.2e}"
        return f"{value:.4f}"
    return str(value)


def table(frame, shown: Sequence[tuple[str, str]]) -> dict:
    """``{"columns": [...], "rows": [[cell, ...], ...]}`` of some columns of a frame (the optimum's
    columns only when some row has a value)."""

    def kept(c: str) -> bool:
        return c in frame.columns and (c not in _WHEN_KNOWN or frame[c].notna().any())

    columns = [c for c, _ in shown if kept(c)]
    return {
        "columns": [name for c, name in shown if kept(c)],
        "keys": columns,
        "rows": [[number(row[c], c) for c in columns] for _, row in frame.iterrows()],
    }
