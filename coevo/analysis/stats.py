"""Statistics over seeds: bootstrap intervals, the summary of every group, and the pairwise tests
within families (docs/figures.md, "Statistical choices", says what is done and why)."""

from __future__ import annotations

import itertools
import math
import warnings
from collections.abc import Sequence

import numpy as np
import pandas as pd

from coevo.analysis import pvalues
from coevo.analysis.groups import Group, case_families, label_order, tasks_of
from coevo.config.convert import seed_list

LEVEL = 0.95  # confidence level of every interval
RESAMPLES = 2000  # bootstrap resamples
BOOTSTRAP_SEED = 0  # fixed, so the same results give the same intervals
LAST_K = 6  # "mean over the last 6 generations": the generations bred without mutation
REACH = 0.9  # "first reaches 90 % of its final level"
ALPHA = 0.05  # what the terminal and the report call a difference
ONE_RUN = "one run: no CI, no band, no test"


def bootstrap_ci(
    values: np.ndarray, level: float = LEVEL, resamples: int = RESAMPLES, seed: int = BOOTSTRAP_SEED
) -> tuple[np.ndarray, np.ndarray]:
    """Percentile bootstrap interval of the mean over axis 0 (the seeds) of ``values``, (seeds,)
    or (seeds, generations): rows resampled jointly with indices
    ``default_rng(seed).integers(0, n, size=(resamples, n))``; NaN for one seed."""
    values = np.asarray(values, dtype=float)
    n = values.shape[0]
    if n < 2:
        nan = np.full(values.shape[1:], np.nan)
        return nan, nan.copy()
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, n, size=(resamples, n))
    # values[idx].mean(axis=1), a block of resamples at a time: the same numbers (each mean sums
    # its own row), without an array of resamples x seeds x generations (500 MB for 750 seeds)
    block = max(1, _BOOTSTRAP_BLOCK // max(1, values[0].size * n))
    means = np.concatenate(
        [values[idx[i : i + block]].mean(axis=1) for i in range(0, resamples, block)]
    )
    low, high = np.quantile(means, [(1 - level) / 2, (1 + level) / 2], axis=0)
    return low, high


_BOOTSTRAP_BLOCK = 2**20  # values a block of resamples of bootstrap_ci holds (8 MB)


def generation_to_reach(
    curve: np.ndarray, generations: np.ndarray, share: float = REACH, noise: float = 0.0
) -> int | None:
    """The first g with curve(g) - curve(1) >= share * (curve(G) - curve(1)) (docs/figures.md,
    "90 % of the final level"); None for a curve that rises by no more than ``noise``."""
    curve = np.asarray(curve, dtype=float)
    rise = curve[-1] - curve[0]
    if not rise > max(noise, 0.0):
        return None
    reached = np.flatnonzero(curve - curve[0] >= share * rise)
    return int(generations[reached[0]])


SUMMARY_COLUMNS = [  # docs/figures.md, summary.csv
    *("case", "variant", "label", "seeds", "generations"),
    *("final_mean", "final_std", "final_ci_low", "final_ci_high", "final_best_mean", "last6_mean"),
    *("best_trial", "best_seed", "best_generation", "gen_to_90"),
    *("optimum", "optimum_se", "final_of_optimum"),
    *("task", "variant_label", "seed_list", "same_as", "note", "code_digest", "coevo_version"),
]


def summarise(groups: Sequence[Group]) -> pd.DataFrame:
    """One row per group, over its seeds (docs/figures.md, ``summary.csv``): [`bootstrap_ci`][],
    [`generation_to_reach`][] beyond ``final_std``, the optimum in the tree
    ([`coevo.optimum.find_optimum`][coevo.optimum.store.find_optimum])."""
    rows = []
    for g in groups:
        gens, mean, best = g.generations, g.values["fitness_mean"], g.values["fitness_best"]
        final = mean[:, -1]
        low, high = bootstrap_ci(final)
        spread = float(final.std(ddof=1)) if len(final) > 1 else math.nan
        i, j = np.unravel_index(np.nanargmax(best), best.shape)
        rows.append(
            {
                "case": g.case,
                "variant": g.variant,
                "label": g.name,
                "seeds": g.n,
                "generations": int(gens[-1]),
                "final_mean": float(final.mean()),
                "final_std": spread,
                "final_ci_low": float(low),
                "final_ci_high": float(high),
                "final_best_mean": float(best[:, -1].mean()),
                "last6_mean": float(mean[:, -min(LAST_K, mean.shape[1]) :].mean(axis=1).mean()),
                "best_trial": float(best[i, j]),
                "best_seed": int(g.seeds[i]),
                "best_generation": int(gens[j]),
                "gen_to_90": generation_to_reach(
                    mean.mean(axis=0), gens, noise=0.0 if math.isnan(spread) else spread
                ),
                **_of_optimum(g, float(final.mean())),
                "task": g.task,
                "variant_label": g.label,
                "seed_list": seed_list(g.seeds),
                "same_as": g.same_as or "",
                "note": ONE_RUN if g.n < 2 else "",
                "code_digest": " ".join(sorted({str(d) for d in g.runs["code_digest"]})),
                "coevo_version": " ".join(sorted({str(v) for v in g.runs["coevo_version"]})),
            }
        )
    frame = pd.DataFrame(rows, columns=SUMMARY_COLUMNS)
    frame["gen_to_90"] = frame["gen_to_90"].astype("Int64")  # empty for flat curves
    return frame


def _of_optimum(g: Group, final_mean: float) -> dict:
    if g.optimum is None:
        return {"optimum": math.nan, "optimum_se": math.nan, "final_of_optimum": math.nan}
    best = float(g.optimum["best_fitness"])
    return {
        "optimum": best,
        "optimum_se": float(g.optimum.get("best_se", math.nan)),
        "final_of_optimum": final_mean / best if best != 0 else math.nan,
    }


def holm(pvalues: Sequence[float]) -> np.ndarray:
    """Holm-Bonferroni adjusted p-values (NaN stays NaN and is not counted)."""
    p = np.asarray(pvalues, dtype=float)
    out = np.full_like(p, np.nan)
    ok = np.flatnonzero(~np.isnan(p))
    m = len(ok)
    order = ok[np.argsort(p[ok], kind="stable")]
    out[order] = np.maximum.accumulate(np.minimum(1.0, (m - np.arange(m)) * p[order]))
    return out


def wilcoxon(d: np.ndarray) -> dict[str, float]:
    """The two-sided Wilcoxon signed-rank test of paired differences ``d``, zeros dropped, by
    [`coevo.analysis.pvalues`][]: ``n_pairs``, ``W`` (W+), ``p_wilcoxon`` and
    ``rank_biserial_paired`` as in docs/figures.md, ``comparisons.csv``."""
    d = np.asarray(d, dtype=float)
    d = d[d != 0]
    if len(d) == 0:
        return {"n_pairs": 0} | dict.fromkeys(("W", "p_wilcoxon", "rank_biserial_paired"), math.nan)
    plus, minus = pvalues.rank_sums(d)
    p = pvalues.wilcoxon(d)
    return {
        "n_pairs": len(d),
        "W": plus,
        "p_wilcoxon": min(p, 1.0),
        "rank_biserial_paired": (plus - minus) / (plus + minus),
    }


COMPARISON_COLUMNS = [  # docs/figures.md, comparisons.csv
    *("a", "b", "n_a", "n_b", "mean_a", "mean_b", "diff"),
    *("U", "p_mwu", "p_holm", "a12", "rank_biserial", "t_welch", "p_welch", "hedges_g"),
    *("task", "family", "within", "case_a", "variant_a", "case_b", "variant_b"),
    *("test", "paired", "n_pairs", "W", "p_wilcoxon", "rank_biserial_paired", "p", "note"),
    *("p_floor", "label_a", "label_b"),
]


def families(groups: Sequence[Group]) -> list[tuple[str, str, str, list[Group]]]:
    """(task, family, within, members) for every family of two or more groups: ``"cases"`` of
    one variant ([`coevo.analysis.groups.case_families`][]; ``within`` = the anchor's variant,
    ``""`` for the defaults), then ``"variants"`` of one case (``within`` = the case)."""
    out = []
    for task in tasks_of(groups):
        mine = [g for g in groups if g.task == task]
        for anchor, members in sorted(case_families(mine), key=lambda f: label_order(f[0].label)):
            out.append((task, "cases", anchor.variant, members))
        for case in dict.fromkeys(g.case for g in mine):
            members = [g for g in mine if g.case == case]
            if len(members) > 1:
                out.append((task, "variants", case, members))
    return out


def compare(groups: Sequence[Group]) -> pd.DataFrame:
    """Every pair (a, b) of every family ([`families`][]), compared on the per-seed final
    generation mean fitness; docs/figures.md, ``comparisons.csv``, says what each column is."""
    rows = []
    for task, family, within, members in families(groups):
        pairs = [
            {**_pair(a, b), "task": task, "family": family, "within": within}
            for a, b in itertools.combinations(members, 2)
        ]
        for r, adjusted in zip(pairs, holm([r["p"] for r in pairs]), strict=True):
            r["p_holm"] = float(adjusted)
        _floors(pairs)
        rows += pairs
    return pd.DataFrame(rows, columns=COMPARISON_COLUMNS)


def smallest_p(test: str, n_pairs: int, n_a: int, n_b: int) -> float:
    """The smallest two-sided p ``test`` can give with these sample sizes, whatever the data
    (docs/figures.md, ``p_floor``; Mann-Whitney's normal approximation at its largest tie
    correction); NaN for no test."""
    if test == "wilcoxon":
        return min(1.0, 2.0 ** (1 - n_pairs))  # 2 / 2^n, without overflow at 1024 pairs
    if test != "mannwhitney":
        return math.nan
    ways = math.comb(n_a + n_b, n_a)
    exact = 2.0 / ways if ways < 2**1023 else 2 / ways  # int / int: no overflow, ~0
    n = n_a + n_b
    ties = (n_a**3 - n_a + n_b**3 - n_b) / (n * (n - 1))
    spread = math.sqrt(n_a * n_b / 12 * ((n + 1) - ties))
    z = (n_a * n_b / 2 - 0.5) / spread if spread > 0 else math.inf
    return min(1.0, exact, math.erfc(z / math.sqrt(2)))


def _floors(rows: list[dict]) -> None:
    """``p_floor`` of a family's rows: the larger of a pair's [`smallest_p`][] and m times the
    family's smallest (Holm over m tests), with a ``note`` at or above ``ALPHA``."""
    least = {id(r): smallest_p(r["test"], r["n_pairs"], r["n_a"], r["n_b"]) for r in rows}
    tested = [v for v in least.values() if not math.isnan(v)]
    family = len(tested) * min(tested) if tested else math.nan
    for r in rows:
        own = least[id(r)]
        r["p_floor"] = math.nan if math.isnan(own) else min(1.0, max(own, family))
        if r["p_floor"] >= ALPHA:
            r["note"] = (
                f"too few seeds: p_holm >= {r['p_floor']:.3g} whatever the data, no test can "
                f"reach {ALPHA:g}"
            )


def _pair(a: Group, b: Group) -> dict:
    """The comparison of two groups (see [`compare`][])."""
    x, y = a.final(), b.final()
    na, nb = len(x), len(y)
    row = dict.fromkeys(COMPARISON_COLUMNS, math.nan) | {
        "a": a.key,
        "b": b.key,
        "n_a": na,
        "n_b": nb,
        "mean_a": float(x.mean()),
        "mean_b": float(y.mean()),
        "diff": float(x.mean() - y.mean()),
        "case_a": a.case,
        "variant_a": a.variant,
        "case_b": b.case,
        "variant_b": b.variant,
        "label_a": a.label,
        "label_b": b.label,
        "paired": a.seeds == b.seeds,
        "test": "",
        "note": "",
        "n_pairs": 0,
    }
    if na < 2 or nb < 2:
        which = "a and b" if na < 2 and nb < 2 else ("a" if na < 2 else "b")
        row["note"] = f"one run in {which}: no test"
        return row
    if (a.same_as or a.key) == (b.same_as or b.key):
        row["note"] = "same numbers seed by seed: no test"
        return row
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        u, p_mwu = pvalues.mannwhitneyu(x, y)  # scipy.stats's numbers, without its import
        t, p_welch = pvalues.ttest_welch(x, y)
        pooled = math.sqrt(((na - 1) * x.var(ddof=1) + (nb - 1) * y.var(ddof=1)) / (na + nb - 2))
        d = (x.mean() - y.mean()) / pooled if pooled > 0 else math.nan
        row.update(
            U=float(u),
            p_mwu=float(p_mwu),
            a12=float(u) / (na * nb),
            rank_biserial=2 * float(u) / (na * nb) - 1,
            t_welch=float(t),
            p_welch=float(p_welch),
            hedges_g=float(d * (1 - 3 / (4 * (na + nb) - 9))),
        )
        if row["paired"]:
            row.update(wilcoxon(x - y))
            if row["n_pairs"] == 0:
                row["note"] = "equal at every seed: no test"
            else:
                row.update(test="wilcoxon", p=row["p_wilcoxon"])
        else:
            row.update(test="mannwhitney", p=row["p_mwu"])
    return row
