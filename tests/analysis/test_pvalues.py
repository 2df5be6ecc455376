"""coevo.analysis.pvalues gives scipy.stats's numbers to the last bit, without importing it:
Mann-Whitney U, Welch's t and the Wilcoxon signed-rank test, on samples of every size coevo
meets, with and without ties, on the paths it computes itself and on those it hands to scipy."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
from scipy import stats as sp

from coevo.analysis import pvalues


def same(a: float, b: float) -> bool:
    """Equal bits (NaN equals NaN)."""
    return (math.isnan(a) and math.isnan(b)) or np.float64(a).tobytes() == np.float64(b).tobytes()


def samples(seed: int):
    """Pairs of samples: continuous, rounded (ties), with a shift, constant, of 2 .. 60 values."""
    rng = np.random.default_rng(seed)
    for n1 in (2, 3, 5, 8, 9, 12, 13, 14, 20, 30, 50, 51, 60):
        for n2 in (n1, max(2, n1 - 1), 9, 30):
            x, y = rng.normal(size=n1), rng.normal(size=n2) + rng.uniform(-1, 1)
            yield x, y
            yield np.round(x, 1), np.round(y, 1)  # ties within and across the samples
            yield np.round(x * 3), np.round(y * 3)  # many ties
            yield np.full(n1, 0.5), np.full(n2, 0.5) + (n2 % 2)  # constant samples


@pytest.mark.filterwarnings("ignore:Precision loss")  # scipy's, on the constant samples
@pytest.mark.parametrize("seed", range(4))
def test_mann_whitney_and_welch_are_scipys(seed: int) -> None:
    for x, y in samples(seed):
        u, p = pvalues.mannwhitneyu(x, y)
        ref = sp.mannwhitneyu(x, y, alternative="two-sided")
        assert same(u, ref.statistic) and same(p, ref.pvalue), (x, y)
        t, p = pvalues.ttest_welch(x, y)
        ref = sp.ttest_ind(x, y, equal_var=False)
        assert same(t, ref.statistic) and same(p, ref.pvalue), (x, y)


@pytest.mark.parametrize("seed", range(4))
def test_wilcoxon_is_scipys(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    for n in (1, 2, 3, 6, 12, 13, 14, 20, 30, 49, 50, 51, 70):
        tied = [
            np.round(rng.normal(size=n), 1) + 0.05,  # ties of |d|
            np.round(rng.normal(size=n) * 2) + 0.5,  # many ties
        ]
        if n <= 13 and (seed, n) != (0, 6):  # scipy's (slow) sign flips: one case is enough
            tied = []
        for d in (
            rng.normal(size=n) + 0.3,
            *tied,
            np.abs(rng.normal(size=n)) + 0.1,  # all positive: the most extreme W+
        ):
            d = d[d != 0]
            ref = sp.wilcoxon(d, zero_method="wilcox", alternative="two-sided").pvalue
            assert same(pvalues.wilcoxon(d), ref), d
            ranks = sp.rankdata(np.abs(d))
            plus, minus = pvalues.rank_sums(d)
            assert same(plus, ranks[d > 0].sum()) and same(minus, ranks[d < 0].sum())


def test_nan_goes_to_scipy() -> None:
    x = np.array([0.1, np.nan, 0.3, 0.4])
    y = np.array([0.2, 0.5, 0.6, 0.7])
    ref = sp.mannwhitneyu(x, y, alternative="two-sided")
    assert all(map(same, pvalues.mannwhitneyu(x, y), (ref.statistic, ref.pvalue)))
    ref = sp.ttest_ind(x, y, equal_var=False)
    assert all(map(same, pvalues.ttest_welch(x, y), (ref.statistic, ref.pvalue)))
    assert math.isnan(pvalues.wilcoxon(x - y))


def test_compare_does_not_import_scipy_stats_for_large_groups() -> None:
    """30 seeds a group, as the paper: scipy.stats stays unimported (only scipy.special)."""
    code = (
        "import sys, numpy as np\n"
        "from coevo.analysis import pvalues\n"
        "rng = np.random.default_rng(0)\n"
        "x, y = rng.normal(size=30), rng.normal(size=30)\n"
        "pvalues.mannwhitneyu(x, y); pvalues.ttest_welch(x, y); pvalues.wilcoxon(x - y)\n"
        "print('scipy.stats' in sys.modules)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.stdout.strip() == "False", done.stderr
