"""The summary ``coevo plot`` prints: per task, a table of the final fitness (variants x cases)
and one line per family ordering its groups, with the differences that hold."""

from __future__ import annotations

import itertools
import math
from typing import TYPE_CHECKING

import pandas as pd

from coevo.analysis.cases import case_short
from coevo.analysis.groups import common_changes, group_key, label_order
from coevo.analysis.stats import ALPHA, smallest_p

if TYPE_CHECKING:  # pragma: no cover
    from rich.console import Console

    from coevo.analysis.plot import PlotReport

MAX_WARNINGS = 10
DIFFERENCES = (
    "Differences (final-generation mean fitness; neighbours: '>' Holm-adjusted p < "
    f"{ALPHA:g} within the family, '~' not; paired Wilcoxon on common seeds, else Mann-Whitney)"
)


def _p(x: float) -> str:
    if x is None or math.isnan(x):
        return "-"
    return f"{x:.1e}" if x < 1e-3 else f"{x:.3f}"


def variants_of(summary: pd.DataFrame, task: str) -> list[str]:
    """The variants (labels) of a task, in the order of [`label_order`][]."""
    s = summary[summary["task"] == task]
    return sorted(dict.fromkeys(s["variant_label"]), key=label_order)


def letters(summary: pd.DataFrame, task: str) -> dict[str, str]:
    """Variant label -> its row letter ``(a)``, ``(b)`` ...; empty with one variant."""
    variants = variants_of(summary, task)
    if len(variants) < 2:
        return {}
    return {v: f"({chr(ord('a') + i)})" if i < 26 else f"({i})" for i, v in enumerate(variants)}


def _label_of(summary: pd.DataFrame, task: str, variant: str) -> str:
    s = summary[(summary["task"] == task) & (summary["variant"] == variant)]
    return str(s["variant_label"].iloc[0]) if len(s) else variant


def _members(comparisons: pd.DataFrame | None, task: str, summary: pd.DataFrame) -> dict:
    """Variant label -> the group keys of its family of cases (from ``comparisons``)."""
    out: dict[str, set[str]] = {}
    if comparisons is None or comparisons.empty:
        return out
    c = comparisons[(comparisons["task"] == task) & (comparisons["family"] == "cases")]
    for within, rows in c.groupby("within", sort=False):
        out[_label_of(summary, task, within)] = {*rows["a"], *rows["b"]}
    return out


def matrix(summary: pd.DataFrame, task: str, comparisons: pd.DataFrame | None = None) -> dict:
    """The final-fitness table of a task (docs/figures.md, "A variant study"): a row per variant
    (lettered when there are several) and an ``of the optimum`` row below each when the tree
    holds an optimum, a column per case; ``title``, ``caption``, ``columns`` and ``rows``."""
    s = summary[summary["task"] == task]
    keyed = {group_key(r.case, r.variant): r for r in s.itertuples(index=False)}
    by_label: dict[str, object] = {}
    for r in s.itertuples(index=False):  # first group of a case under a label
        by_label.setdefault(group_key(r.case, r.variant_label), r)
    cases = list(dict.fromkeys(s["case"]))
    letter = letters(summary, task)
    family = _members(comparisons, task, summary)
    usual = int(s["seeds"].mode().max())  # the most common number of seeds
    caption = f"n = {usual} seeds per cell" + (
        "" if (s["seeds"] == usual).all() else " unless shown"
    )
    if letter:
        caption += "; '= (x)': the same numbers seed by seed as in row (x)"
    ceiling = "final_of_optimum" in s and s["final_of_optimum"].notna().any()
    if ceiling:
        caption += "; 'of the optimum': the final mean as a share of the optimum of the config"
        caption += " (coevo optimum, found in the tree)"
    rows = []
    for variant in variants_of(summary, task):
        cells, shares = [], []
        for case in cases:
            r = by_label.get(group_key(case, variant))
            shared = [keyed[k] for k in family.get(variant, ()) if k in keyed]
            control = next((x for x in shared if x.case == case), None)
            if r is None and control is not None and control.variant_label in letter:
                cells.append(f"= {letter[control.variant_label]}")
            elif r is None:
                cells.append("")
            elif r.same_as and r.same_as in keyed:
                cells.append(f"= {letter[keyed[r.same_as].variant_label]}")
            elif r.seeds < 2:
                cells.append(f"{r.final_mean:.3f} (1 run)")
            else:
                extra = "" if r.seeds == usual else f" n={r.seeds}"
                cells.append(
                    f"{r.final_mean:.3f} [{r.final_ci_low:.3f}, {r.final_ci_high:.3f}]{extra}"
                )
            shares.append(_share(r) if r is not None and not cells[-1].startswith("=") else "")
        name = variant or "all runs"
        rows.append([f"{letter[variant]} {name}" if letter else name, *cells])
        if ceiling:
            rows.append(["  of the optimum", *shares])
    return {
        "title": f"{task}: final-generation mean fitness, mean over seeds [95 % bootstrap CI]",
        "caption": caption,
        "columns": ["variant", *(case_short(c) for c in cases)],
        "rows": rows,
    }


def _share(row) -> str:
    """``96.0 %``: the final mean as a fraction of the group's optimum; empty without one."""
    share = getattr(row, "final_of_optimum", math.nan)
    if share is None or math.isnan(share):
        return ""
    return f"{100 * share:.1f} %"


def fitness_table(summary: pd.DataFrame, task: str, comparisons: pd.DataFrame | None = None):
    """[`matrix`][] as a rich Table."""
    from rich.markup import escape
    from rich.table import Table

    m = matrix(summary, task, comparisons)
    t = Table(title=m["title"], caption=m["caption"], title_justify="left", caption_justify="left")
    width = max(len(row[0]) for row in m["rows"])
    t.add_column(m["columns"][0], min_width=min(width, 34), overflow="fold")
    for name in m["columns"][1:]:
        t.add_column(name, justify="right")
    for row in m["rows"]:
        t.add_row(*[escape(c) for c in row])
    return t


def family_lines(summary: pd.DataFrame, comparisons: pd.DataFrame, task: str) -> list[str]:
    """One line per family of the task: its groups (variants by their row letter in
    [`matrix`][]) from the highest final mean to the lowest, with ``>``, ``~``, ``=`` or ``?``
    between neighbours and the floor of a p that cannot reach ``ALPHA`` ([`legend`][])."""
    s = summary[summary["task"] == task]
    rows = {group_key(r.case, r.variant): r for r in s.itertuples(index=False)}
    c = comparisons[comparisons["task"] == task]
    pairs = {}
    for r in c.itertuples(index=False):
        pairs[(r.a, r.b)] = pairs[(r.b, r.a)] = r
    letter = letters(summary, task)
    lines = []
    for (family, within), members in c.groupby(["family", "within"], sort=False):
        keys = list(dict.fromkeys([*members["a"], *members["b"]]))
        keys.sort(key=lambda k: -rows[k].final_mean)

        def name(k: str, family: str = family) -> str:
            r = rows[k]
            if family == "cases":
                return case_short(r.case)
            return letter.get(r.variant_label) or r.variant_label

        def root(k: str) -> str:
            return rows[k].same_as or k

        text = f"{name(keys[0])} {rows[keys[0]].final_mean:.3f}"
        for prev, k in itertools.pairwise(keys):
            if root(prev) == root(k):
                text += f" = {name(k)}"
                continue
            r = pairs[(prev, k)]
            if r.note and not r.test:
                relation, p = "?", " (1 run: no test)" if "one run" in r.note else ""
                p = " (equal at every seed: no test)" if r.note.startswith("equal") else p
            else:
                relation = ">" if r.p_holm < ALPHA else "~"
                floor = getattr(r, "p_floor", math.nan)
                low = f", floor {_p(floor)}" if floor >= ALPHA else ""
                p = f" (p {_p(r.p_holm)}{low}{_pairs_used(r)})"
            text += f" {relation} {name(k)} {rows[k].final_mean:.3f}{p}"
        lines.append(f"{_head(summary, task, family, within)}: {text}")
    return lines


def _pairs_used(r) -> str:
    """``, 7 of 10 pairs``: a paired test that dropped tied seeds says how many pairs it used."""
    if r.test != "wilcoxon" or int(r.n_pairs) >= int(r.n_a):
        return ""
    return f", {int(r.n_pairs)} of {int(r.n_a)} pairs"


def _head(summary: pd.DataFrame, task: str, family: str, within: str) -> str:
    """How a family line starts: ``cases``, ``cases of (b)`` or ``variants of 3) hand_learn``."""
    if family == "cases":
        label, letter = _label_of(summary, task, within), letters(summary, task)
        return f"cases of {letter[label]}" if label in letter else "cases"
    return f"variants of {case_short(within)}"


def legend(summary: pd.DataFrame, comparisons: pd.DataFrame, task: str) -> list[str]:
    """The lines under [`family_lines`][]: what ``?``, ``=`` and ``floor`` mean when shown, and
    why pairs cannot reach ``ALPHA`` with their seeds ([`coevo.analysis.stats.smallest_p`][])."""
    c = comparisons[comparisons["task"] == task]
    if c.empty:
        return []
    lines = []
    if c["note"].str.startswith("one run").any():
        lines.append("'?': a group of a single run: no spread, so no test (run two seeds or more)")
    if c["note"].str.startswith("equal").any():
        lines.append(
            "'?': equal at every seed: the paired test drops equal seeds and has none left, so no "
            "test (and no difference)"
        )
    if c["note"].str.startswith("same numbers").any():
        lines.append("'=': the same numbers seed by seed (one experiment twice): no test")
    tied = (c["test"] == "wilcoxon") & (c["n_pairs"] < c["n_a"])
    if tied.any():
        lines.append(
            "'k of n pairs': the paired Wilcoxon test drops the seeds at which both groups end "
            "equal (ties) and ranks the other k"
        )
    stuck = c[c["p_floor"] >= ALPHA] if "p_floor" in c else c.iloc[:0]
    if stuck.empty:
        return lines
    lines.append(
        f"'floor': the smallest p_holm a pair can get with its seeds, whatever the data (at or "
        f"above {ALPHA:g}: no difference can show)"
    )
    for (family, within), rows in stuck.groupby(["family", "within"], sort=False):
        m = int(((c["family"] == family) & (c["within"] == within) & (c["test"] != "")).sum())
        what = f"{len(rows)} of {m} pairs cannot" if len(rows) < m else f"no pair (of {m}) can"
        why = []
        paired = rows[rows["test"] == "wilcoxon"]
        if len(paired):
            n = int(paired["n_pairs"].min())
            why.append(
                f"the paired Wilcoxon test's smallest two-sided p with {n} pairs is 2/2^{n} = "
                f"{2 / 2**n:.3g}"
            )
        unpaired = rows[rows["test"] == "mannwhitney"]
        if len(unpaired):
            na, nb = (int(v) for v in unpaired.iloc[0][["n_a", "n_b"]])
            least = smallest_p("mannwhitney", 0, na, nb)
            why.append(f"the Mann-Whitney test's smallest with {na} and {nb} seeds is {least:.3g}")
        text = f"{_head(summary, task, family, within)}: {what} reach p < {ALPHA:g}: "
        text += "; ".join(why)
        if m > 1:
            text += f", and Holm over {m} tests multiplies the smallest by {m}"
        if len(paired):
            need = next(k for k in range(1, 64) if m * 2 / 2**k < ALPHA)
            text += f" ({need} paired seeds or more give every test a chance)"
        lines.append(text)
    return lines


def print_report(report: PlotReport, console: Console, warn: Console | None = None) -> None:
    """Per task the final-fitness table and the family lines on ``console``, then the warnings
    (at most 10 shown) on ``warn`` (default: ``console``), then what was written."""
    from rich.markup import escape

    warn, analysis = warn or console, report.analysis
    summary, comparisons = analysis.summary, analysis.comparisons
    for task in dict.fromkeys(summary["task"]):
        s = summary[summary["task"] == task]
        cases, variants = s["case"].nunique(), s["variant_label"].nunique()
        console.print(
            f"[bold]{escape(task)}[/]: {int(s['seeds'].sum())} runs in {len(s)} groups "
            f"({cases} case{'s' * (cases != 1)} x {variants} variant{'s' * (variants != 1)})"
        )
        common = common_changes(analysis.of(task))
        if common:  # what no label names: the same in every run, not the defaults
            console.print(escape("all runs: " + ", ".join(common)), soft_wrap=True)
        console.print(fitness_table(summary, task, comparisons))
        lines = family_lines(summary, comparisons, task)
        if lines:
            console.print(DIFFERENCES + ":", soft_wrap=True)
            for line in lines:
                console.print("  " + escape(line), soft_wrap=True)
            for line in legend(summary, comparisons, task):
                console.print("  " + escape(line), soft_wrap=True, style="dim")
    for line in analysis.warnings[:MAX_WARNINGS]:
        warn.print(f"[yellow]warning:[/] {escape(line)}", highlight=False, soft_wrap=True)
    if len(analysis.warnings) > MAX_WARNINGS:
        warn.print(f"[yellow]warning:[/] ... and {len(analysis.warnings) - MAX_WARNINGS} more")
    text = (
        f"{analysis.runs} runs used, {analysis.skipped} skipped; {len(report.files)} files in "
        f"{report.out} (full tables: summary.csv, comparisons.csv)"
    )
    if removed := len(report.removed):
        text += f"; removed {removed} figure file{'s' * (removed != 1)} of an earlier plot that "
        text += "this one did not draw"
    console.print(escape(text), soft_wrap=True)
