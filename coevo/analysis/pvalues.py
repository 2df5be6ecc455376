"""The three tests of [`coevo.analysis.stats.compare`][] without importing ``scipy.stats``:
the Mann-Whitney U test, Welch's t test and the Wilcoxon signed-rank test, two-sided, computed
as ``scipy.stats.mannwhitneyu(x, y)``, ``scipy.stats.ttest_ind(x, y, equal_var=False)`` and
``scipy.stats.wilcoxon(d)`` compute them (their defaults), step by step, so that every number is
the same to the last bit (``tests/analysis/test_pvalues.py`` checks it against ``scipy.stats``).

Why: importing ``scipy.stats`` takes about 1 s (it builds the docstrings of its ~100
distributions), more than everything else ``coevo plot`` computes; these need only
``scipy.special``'s ``ndtr`` and ``stdtr`` (0.2 s). The paths used here: Mann-Whitney by the
normal approximation (with the tie and continuity corrections), Welch's t (always), Wilcoxon by
its exact null distribution (at most 50 differences, no ties) or by the normal approximation
(more than 50, or ties among more than 13). The rest, where ``scipy.stats`` computes an exact
Mann-Whitney distribution (8 or fewer values on a side, no ties), enumerates the sign flips of a
Wilcoxon test (ties among 13 or fewer) or meets a NaN, is left to ``scipy.stats`` itself,
imported then."""

from __future__ import annotations

import math

import numpy as np


def _ranks(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Average ranks (1-based; ties share the mean of their ranks) and the size of every group of
    equal values. Ranks and sizes are small integers or halves: exact in floating point."""
    order = np.argsort(x, kind="stable")
    y = x[order]
    first = np.concatenate([[True], y[:-1] != y[1:]])
    starts = np.flatnonzero(first)
    counts = np.diff(np.append(starts, len(y)))
    ranks = np.empty(len(x), dtype=float)
    ranks[order] = np.repeat(starts + 1 + (counts - 1) / 2, counts)
    return ranks, counts.astype(float)


def _ndtr(x):
    from scipy import special

    return special.ndtr(x)


def mannwhitneyu(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """(U of x, two-sided p) as ``scipy.stats.mannwhitneyu(x, y)``."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    n1, n2 = len(x), len(y)
    xy = np.concatenate([x, y])
    if np.isnan(xy).any() or n1 == 0 or n2 == 0:
        return _scipy_mwu(x, y)
    ranks, counts = _ranks(xy)
    ties = bool((counts > 1).any())
    if not (n1 > 8 and n2 > 8) and not ties:  # scipy's exact distribution
        return _scipy_mwu(x, y)
    r1 = np.sum(ranks[:n1])
    u1 = r1 - n1 * (n1 + 1) / 2
    u2 = n1 * n2 - u1
    u = np.maximum(u1, u2)
    mu = n1 * n2 / 2
    n = n1 + n2
    tie_term = np.sum(counts**3 - counts)
    s = np.sqrt(n1 * n2 / 12 * ((n + 1) - tie_term / (n * (n - 1))))
    numerator = u - mu
    numerator -= 0.5
    with np.errstate(divide="ignore", invalid="ignore"):
        z = numerator / s
    p = _ndtr(-z)
    p *= 2
    return float(u1), float(np.clip(p, 0.0, 1.0))


def _scipy_mwu(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    from scipy import stats

    u, p = stats.mannwhitneyu(x, y, alternative="two-sided")
    return float(u), float(p)


def ttest_welch(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """(t, two-sided p) as ``scipy.stats.ttest_ind(x, y, equal_var=False)``."""
    from scipy import special

    a, b = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if np.isnan(a).any() or np.isnan(b).any() or len(a) == 0 or len(b) == 0:
        from scipy import stats

        t, p = stats.ttest_ind(a, b, equal_var=False)
        return float(t), float(p)
    n1, n2 = len(a), len(b)
    with np.errstate(divide="ignore", invalid="ignore"):
        v1, v2 = _var_ddof1(a), _var_ddof1(b)
        vn1 = v1 / n1
        vn2 = v2 / n2
        df = (vn1 + vn2) ** 2 / (vn1**2 / (n1 - 1) + vn2**2 / (n2 - 1))
        df = np.where(np.isnan(df), 1.0, df)
        denom = np.sqrt(vn1 + vn2)
        t = np.divide(np.mean(a, axis=0) - np.mean(b, axis=0), denom)
    p = 2 * special.stdtr(df, -np.abs(t))
    return float(t), float(p)


def _var_ddof1(a: np.ndarray) -> np.ndarray:
    """The sample variance as scipy.stats computes it: the mean squared deviation, then times
    n / (n - 1)."""
    deviation = a - np.mean(a, axis=0, keepdims=True)
    var = np.mean(deviation**2, axis=0)
    n = np.asarray(len(a), dtype=float)
    var *= n / (n - 1)
    return var


def wilcoxon(d: np.ndarray) -> float:
    """The two-sided p of ``scipy.stats.wilcoxon(d)`` for differences ``d`` without zeros."""
    d = np.asarray(d, dtype=float)
    n = len(d)
    if n == 0 or np.isnan(d).any() or (d == 0).any():
        return _scipy_wilcoxon(d)
    ranks, counts = _ranks(np.abs(d))
    ties = bool((counts > 1).any())
    r_plus = np.sum((d > 0).astype(float) * ranks)
    if not ties and n <= 50:  # the exact null distribution
        pmf = _signed_rank_pmf(n)
        mean = n * (n + 1) / 4
        low, high = math.floor(r_plus), math.ceil(r_plus)
        sf = pmf[low:].sum() if low <= mean else 1 - pmf[:low].sum()
        cdf = pmf[: high + 1].sum() if high <= mean else 1 - pmf[high + 1 :].sum()
        return float(np.clip(2 * np.minimum(sf, cdf), 0, 1))
    if ties and n <= 13:  # scipy enumerates the 2^n sign flips
        return _scipy_wilcoxon(d)
    count = np.float64(n)
    mn = count * (count + 1.0) * 0.25
    se = count * (count + 1.0) * (2.0 * count + 1.0)
    tie_correct = np.sum(counts**3 - counts)
    se = np.sqrt((se - tie_correct / 2) / 24)
    z = (r_plus - mn) / se
    return float(2 * _ndtr(-np.abs(z)))


def _signed_rank_pmf(n: int) -> np.ndarray:
    """P(W+ = r), r = 0 .. n(n+1)/2, for n differences without ties (scipy's recursion)."""
    c = np.ones(1, dtype=np.float64)
    for k in range(1, n + 1):
        prev = c
        c = np.zeros(k * (k + 1) // 2 + 1, dtype=np.float64)
        m = len(prev)
        c[:m] = prev * 0.5
        c[-m:] += prev * 0.5
    return c


def _scipy_wilcoxon(d: np.ndarray) -> float:
    from scipy import stats

    return float(stats.wilcoxon(d, zero_method="wilcox", alternative="two-sided").pvalue)


def rank_sums(d: np.ndarray) -> tuple[float, float]:
    """(W+, W-): the sums of the average ranks of ``|d|`` of the positive and of the negative
    differences (as ``scipy.stats.rankdata`` ranks)."""
    d = np.asarray(d, dtype=float)
    ranks, _ = _ranks(np.abs(d))
    return float(ranks[d > 0].sum()), float(ranks[d < 0].sum())
