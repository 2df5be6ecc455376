"""The three tests of [`coevo.analysis.stats.compare`][] computed step by step as ``scipy.stats``
computes them (its defaults), to the last bit, without importing it (docs/figures.md, "Statistical
choices"); the cases not covered here are left to ``scipy.stats``, imported then."""

from __future__ import annotations

import math

import numpy as np


def _ranks(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Average ranks (1-based, as ``scipy.stats.rankdata``) and the size of every group of ties."""
    order = np.argsort(x, kind="stable")
    y = x[order]
    first = np.concatenate([[True], y[:-1] != y[1:]])
    starts = np.flatnonzero(first)
    counts = np.diff(np.append(starts, len(y)))
    ranks = np.empty(len(x), dtype=float)
    ranks[order] = np.repeat(starts + 1 + (counts - 1) / 2, counts)
    return ranks, counts.astype(float)


def mannwhitneyu(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """(U of x, two-sided p) as ``scipy.stats.mannwhitneyu(x, y)``."""
    from scipy.special import ndtr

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
    u = np.maximum(u1, n1 * n2 - u1)
    mu = n1 * n2 / 2
    n = n1 + n2
    s = np.sqrt(n1 * n2 / 12 * ((n + 1) - np.sum(counts**3 - counts) / (n * (n - 1))))
    with np.errstate(divide="ignore", invalid="ignore"):
        z = (u - mu - 0.5) / s
    p = 2 * ndtr(-z)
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
        vn1, vn2 = v1 / n1, v2 / n2
        df = (vn1 + vn2) ** 2 / (vn1**2 / (n1 - 1) + vn2**2 / (n2 - 1))
        df = np.where(np.isnan(df), 1.0, df)
        denom = np.sqrt(vn1 + vn2)
        t = np.divide(np.mean(a, axis=0) - np.mean(b, axis=0), denom)
    p = 2 * special.stdtr(df, -np.abs(t))
    return float(t), float(p)


def _var_ddof1(a: np.ndarray) -> np.ndarray:
    """The sample variance as scipy.stats computes it: the mean squared deviation times n/(n-1)."""
    n = np.asarray(len(a), dtype=float)
    return np.mean((a - np.mean(a, axis=0, keepdims=True)) ** 2, axis=0) * (n / (n - 1))


def wilcoxon(d: np.ndarray) -> float:
    """The two-sided p of ``scipy.stats.wilcoxon(d)`` for differences ``d`` without zeros."""
    from scipy.special import ndtr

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
    se = np.sqrt((se - np.sum(counts**3 - counts) / 2) / 24)
    z = (r_plus - mn) / se
    return float(2 * ndtr(-np.abs(z)))


def _signed_rank_pmf(n: int) -> np.ndarray:
    """P(W+ = r), r = 0 .. n(n+1)/2, for n differences without ties (scipy's recursion)."""
    c = np.ones(1, dtype=np.float64)
    for k in range(1, n + 1):
        prev, c = c, np.zeros(k * (k + 1) // 2 + 1, dtype=np.float64)
        c[: len(prev)] = prev * 0.5
        c[-len(prev) :] += prev * 0.5
    return c


def _scipy_wilcoxon(d: np.ndarray) -> float:
    from scipy import stats

    return float(stats.wilcoxon(d, zero_method="wilcox", alternative="two-sided").pvalue)


def rank_sums(d: np.ndarray) -> tuple[float, float]:
    """(W+, W-): the sums of the average ranks of ``|d|`` of the positive and the negative ``d``."""
    d = np.asarray(d, dtype=float)
    if np.isnan(d).any():  # scipy.stats's ranks of NaN
        from scipy import stats

        ranks = stats.rankdata(np.abs(d))
    else:
        ranks, _ = _ranks(np.abs(d))
    return float(ranks[d > 0].sum()), float(ranks[d < 0].sum())
