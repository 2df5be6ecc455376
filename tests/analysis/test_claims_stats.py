"""coevo.analysis.claims_stats against hand computation (a 3-seed sign-flip test over its 8
sign patterns, Holm, an interquartile mean, a Mann-Whitney probability with a tie, an ECDF),
invariants (a and b swapped, "level" only inside the margin, the mde falling with n) and
determinism."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from coevo.analysis import claims_stats as cs
from coevo.analysis import stats


def t2(q: float) -> float:
    """The q quantile of Student's t with 2 degrees of freedom, in closed form: the cdf is
    1/2 + t / (2 sqrt(2 + t^2))."""
    return (2 * q - 1) / math.sqrt(2 * q * (1 - q))


def test_three_seeds_by_hand():
    # d = a - b = [1, -2, 4]; the 8 sign patterns of (1, 2, 4) sum to 7, -1, 3, -5, 5, -3, 1, -7
    # and the observed +1 - 2 + 4 = 3: |sum| >= 3 in 6 of 8, so p = 0.75
    r = cs.paired_claim([3, 1, 9], [2, 3, 5], margin=1.0, resamples=8)
    assert r["n"] == 3 and r["n_ties"] == 0
    assert r["mean_a"] == pytest.approx(13 / 3) and r["mean_b"] == pytest.approx(10 / 3)
    assert r["estimate"] == 1.0
    assert r["p"] == pytest.approx(0.75)
    # sd(d) = sqrt((0 + 9 + 9) / 2) = 3, n = 3, t with 2 degrees of freedom
    assert r["mde"] == pytest.approx((t2(0.975) + t2(0.8)) * 3 / math.sqrt(3), rel=1e-12)
    assert r["ci_low"] <= r["equivalence_low"] <= 1.0 <= r["equivalence_high"] <= r["ci_high"]
    assert r["ci_low"] >= -2 and r["ci_high"] <= 4  # within the differences' range
    assert not r["equivalent"]


def _brute_force_p(d: np.ndarray) -> float:
    """The two-sided sign-flip p of mean(d), over all 2^n patterns: P(|sum| >= |observed|)
    (the null is symmetric, so twice the smaller tail is this)."""
    observed = abs(d.sum())
    sums = [abs((np.array(s) * d).sum()) for s in itertools.product((1, -1), repeat=len(d))]
    return float(np.mean([s >= observed for s in sums]))


def test_the_permutation_test_is_exact_when_the_patterns_fit_the_resamples():
    d = np.array([3, -1, 4, 1, 5, 9, -2, 6, 5, 3], dtype=float)  # integers: exact sums
    b = np.zeros_like(d)
    exact = [cs.paired_claim(d, b, margin=1.0, resamples=2**10, seed=s)["p"] for s in (0, 1)]
    assert exact == [pytest.approx(_brute_force_p(d))] * 2  # the seed does not matter
    random = [cs.paired_claim(d, b, margin=1.0, resamples=2**10 - 1, seed=s)["p"] for s in (0, 1)]
    assert random[0] != random[1]  # random sign patterns
    for p in random:  # the observed counts among them: (k + 1) / (resamples + 1)
        assert (p * 2**10) == pytest.approx(round(p * 2**10))


def test_zero_differences_are_kept_and_counted():
    # d = [0, 0, 1, 3]: the mean over the 4 seeds is 1 (2 if the zeros were dropped); the zeros'
    # signs change nothing, so |sum| >= 4 in 2 of the 4 patterns of (1, 3): p = 0.5
    r = cs.paired_claim([5, 2, 1, 3], [5, 2, 0, 0], margin=0.5)
    assert r["n"] == 4 and r["n_ties"] == 2
    assert r["estimate"] == 1.0
    assert r["p"] == pytest.approx(0.5)


def test_holm_by_hand():
    # sorted 0.01, 0.03, 0.04 times 3, 2, 1: 0.03, 0.06, 0.04 -> monotone 0.03, 0.06, 0.06
    assert cs.holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    assert cs.holm([0.6, 0.5]) == pytest.approx([1.0, 1.0])  # 2 * 0.5, capped, then monotone
    p = [0.2, 0.01, np.nan, 0.03]
    np.testing.assert_array_equal(cs.holm(p), stats.holm(p))  # the one of comparisons.csv


def test_verdicts():
    assert cs.verdict(0.3, 0.01, False) == "a > b"
    assert cs.verdict(-0.3, 0.01, True) == "a < b"  # a difference shown wins over the margin
    assert cs.verdict(0.3, 0.2, True) == "level"
    assert cs.verdict(0.3, 0.2, False) == "no difference shown"
    assert cs.verdict(0.3, 0.05, False) == "no difference shown"  # p < alpha, strictly
    assert cs.verdict(0.3, 0.04, False, alpha=0.01) == "no difference shown"
    assert cs.verdict(0.3, np.nan, False) == "no difference shown"


FLIP = {"a > b": "a < b", "a < b": "a > b", "level": "level"}
FLIP["no difference shown"] = "no difference shown"


@pytest.mark.parametrize(
    ("shift", "noise", "says"),
    [(0.0, 0.1, "level"), (0.15, 0.5, "no difference shown"), (1.0, 0.1, "a > b")],
)
def test_swapping_a_and_b_flips_the_estimate_and_the_verdict_and_keeps_p(shift, noise, says):
    rng = np.random.default_rng(7)
    b = rng.normal(0, 0.3, 14)
    d = rng.normal(0, noise, 14)
    a = b + shift + (d - d.mean())  # mean(a - b) = shift
    ab = cs.paired_claim(a, b, margin=0.2)
    ba = cs.paired_claim(b, a, margin=0.2)
    assert ab["estimate"] == pytest.approx(shift, abs=1e-12)
    assert ba["estimate"] == -ab["estimate"]
    assert ba["p"] == ab["p"]
    assert (ba["mde"], ba["equivalent"], ba["n"]) == (ab["mde"], ab["equivalent"], ab["n"])
    assert ba["ci_low"] == pytest.approx(-ab["ci_high"], abs=0.02)
    assert ba["ci_high"] == pytest.approx(-ab["ci_low"], abs=0.02)
    v_ab = cs.verdict(ab["estimate"], ab["p"], ab["equivalent"])
    v_ba = cs.verdict(ba["estimate"], ba["p"], ba["equivalent"])
    assert (v_ab, v_ba) == (says, FLIP[says])


def test_level_is_never_said_when_the_equivalence_interval_crosses_the_margin():
    rng = np.random.default_rng(3)
    said = set()
    for _ in range(60):
        n = int(rng.integers(2, 16))
        a, b = rng.normal(0, 1, n), rng.normal(rng.normal(0, 0.3), 1, n)
        margin = float(rng.uniform(0, 1.5))
        r = cs.paired_claim(a, b, margin=margin, resamples=500, seed=int(rng.integers(100)))
        v = cs.verdict(r["estimate"], r["p"], r["equivalent"])
        said.add(v)
        inside = -margin < r["equivalence_low"] and r["equivalence_high"] < margin
        assert r["equivalent"] == inside
        if not inside:
            assert v != "level"
    assert {"level", "no difference shown"} <= said  # both sides of the rule were met


def test_the_mde_shrinks_as_the_seeds_grow():
    # d = [-1, 1] repeated k times: sd = sqrt(n / (n - 1)), mde = (t + t) sd / sqrt(n)
    mdes = [cs.paired_claim([-1, 1] * k, [0, 0] * k, margin=1.0)["mde"] for k in (1, 2, 4, 8, 16)]
    assert all(x > y for x, y in itertools.pairwise(mdes))
    # n = 2: sd / sqrt(n) = 1, and t with 1 degree of freedom is Cauchy: tan(pi (q - 1/2))
    assert mdes[0] == pytest.approx(math.tan(math.pi * 0.475) + math.tan(math.pi * 0.3))


def test_the_bca_interval_is_near_the_normal_one_for_many_seeds():
    rng = np.random.default_rng(11)
    d = rng.normal(0.4, 1.0, 400)
    r = cs.paired_claim(d, np.zeros_like(d), margin=1.0)
    half = 1.959964 * d.std(ddof=1) / math.sqrt(len(d))
    assert r["ci_low"] == pytest.approx(d.mean() - half, abs=0.1 * half)
    assert r["ci_high"] == pytest.approx(d.mean() + half, abs=0.1 * half)
    narrow = 1.644854 * d.std(ddof=1) / math.sqrt(len(d))  # 90 %: TOST at alpha = 0.05
    assert r["equivalence_low"] == pytest.approx(d.mean() - narrow, abs=0.1 * narrow)
    assert r["equivalent"]  # [0.3, 0.5] or so, inside (-1, 1)


def test_the_same_seed_gives_the_same_numbers():
    rng = np.random.default_rng(5)
    a, b = rng.normal(0, 1, 20), rng.normal(0, 1, 20)  # 2^20 patterns: random sign flips
    first = cs.paired_claim(a, b, margin=0.3, seed=4)
    assert cs.paired_claim(a, b, margin=0.3, seed=4) == first
    other = cs.paired_claim(a, b, margin=0.3, seed=5)
    assert (other["ci_low"], other["p"]) != (first["ci_low"], first["p"])
    assert other["estimate"] == first["estimate"]


def test_degenerate_inputs_do_not_crash():
    one = cs.paired_claim([3.0], [1.0], margin=5.0)
    assert (one["ci_low"], one["ci_high"], one["p"], one["mde"]) == (2.0, 2.0, 1.0, math.inf)
    assert not one["equivalent"]  # one seed shows nothing, not even the absence of a difference
    same = cs.paired_claim([1.0, 2.0, 3.0], [1.0, 2.0, 3.0], margin=0.1)
    assert (same["ci_low"], same["ci_high"], same["p"], same["mde"]) == (0, 0, 1, 0)
    assert same["n_ties"] == 3 and same["equivalent"]
    shifted = cs.paired_claim([2.0, 3.0, 4.0], [1.0, 2.0, 3.0], margin=0.1)  # d = 1, 1, 1
    assert (shifted["ci_low"], shifted["ci_high"], shifted["mde"]) == (1, 1, 0)
    assert shifted["p"] == pytest.approx(0.25)  # 2 of 8 patterns reach |sum| = 3
    assert not cs.paired_claim([0.0, 0.0], [0.0, 0.0], margin=0.0)["equivalent"]


@pytest.mark.parametrize(
    ("a", "b", "says"),
    [
        ([1.0, 2.0], [1.0], "2 values in a, 1 in b"),
        ([1.0, np.nan], [1.0, 2.0], "a holds NaN or inf at index 1"),
        ([1.0, 2.0], [np.inf, 2.0], "b holds NaN or inf at index 0"),
        ([], [], "no seed"),
        ([[1.0, 2.0]], [[1.0, 2.0]], "1-D"),
    ],
)
def test_bad_input_is_one_value_error_line(a, b, says):
    with pytest.raises(ValueError, match=says) as info:
        cs.paired_claim(a, b, margin=0.1)
    assert "\n" not in str(info.value)


def test_bad_margin_and_alpha():
    with pytest.raises(ValueError, match="margin"):
        cs.paired_claim([1.0, 2.0], [1.0, 1.0], margin=-0.1)
    with pytest.raises(ValueError, match="alpha"):
        cs.paired_claim([1.0, 2.0], [1.0, 1.0], margin=0.1, alpha=0.5)


def test_iqm_by_hand():
    # 8 values: a quarter (2) cut at each end, the mean of 3, 4, 5, 7
    assert cs.iqm([100, 3, 1, 7, 5, 2, 20, 4]) == 4.75


def test_the_stratified_bootstrap_resamples_within_tasks():
    # every task constant: each resample pools the same values, so no spread at all (a bootstrap
    # of the pooled runs would mix 0s and 10s)
    assert cs.stratified_bootstrap_ci({"x": [0, 0, 0], "y": [10, 10, 10]}, np.mean) == (5, 5, 5)
    # x resamples to means 0, 1/2, 1 (a quarter of the time each extreme), y = 10 held fixed:
    # the pooled mean is (10, 11 or 12) / 3, the 2.5 % and 97.5 % quantiles the extremes
    est, low, high = cs.stratified_bootstrap_ci({"x": [0, 1], "y": [10]}, np.mean)
    assert (est, low, high) == pytest.approx((11 / 3, 10 / 3, 12 / 3))
    assert cs.stratified_bootstrap_ci({"x": [1.0], "y": [4.0]}, np.mean) == (2.5, 2.5, 2.5)
    rng = np.random.default_rng(2)
    scores = {t: rng.normal(i, 1, 12) for i, t in enumerate("abc")}
    first = cs.stratified_bootstrap_ci(scores, cs.iqm, resamples=300, seed=1)
    assert first == cs.stratified_bootstrap_ci(scores, cs.iqm, resamples=300, seed=1)
    assert first[0] == cs.iqm(np.concatenate(list(scores.values())))
    assert first[1] < first[0] < first[2]


def test_probability_of_improvement_by_hand():
    # x: (1, 2, 3) against (2, 0): 4 above, one tie (2 = 2), one below: 4.5 / 6 = 0.75
    # y: (0, 1) against (1): one tie, one below: 0.5 / 2 = 0.25; the mean over tasks is 0.5
    a, b = {"x": [1, 2, 3], "y": [0, 1]}, {"x": [2, 0], "y": [1]}
    p, low, high = cs.probability_of_improvement(a, b, resamples=500)
    assert p == 0.5
    assert low <= p <= high
    assert cs.probability_of_improvement(b, a, resamples=500)[0] == 0.5  # 1 - 0.5
    rng = np.random.default_rng(9)
    a = {t: rng.normal(1, 1, 10) for t in "uv"}
    b = {t: rng.normal(0, 1, 8) for t in "uv"}
    ab, ba = cs.probability_of_improvement(a, b), cs.probability_of_improvement(b, a)
    assert ab[0] + ba[0] == pytest.approx(1.0)  # ties count half
    assert 0.5 < ab[1] < ab[0] < ab[2]
    with pytest.raises(ValueError, match="same tasks"):
        cs.probability_of_improvement({"u": [1.0]}, {"v": [1.0]})


def test_performance_profile_counts_scores_strictly_above():
    prof = cs.performance_profile([0.2, 0.5, 0.5, 0.9], [0.0, 0.5, 0.9, 1.0])
    np.testing.assert_array_equal(prof, [1.0, 0.25, 0.0, 0.0])


def test_steps_to_target():
    curve, steps = [0.1, np.nan, 0.5, 0.4, 0.8], [100, 150, 200, 300, 400]
    assert cs.steps_to_target(curve, steps, 0.5) == 200  # at least the target
    assert cs.steps_to_target(curve, steps, 0.45) == 200
    assert cs.steps_to_target(curve, steps, 0.8) == 400
    assert cs.steps_to_target(curve, steps, 0.9) == math.inf
    with pytest.raises(ValueError, match="one length"):
        cs.steps_to_target([0.1, 0.2], [100], 0.5)


def test_fixed_target_ecdf_by_hand():
    ecdf = cs.fixed_target_ecdf([np.inf, 10, 20], [5, 10, 30])
    np.testing.assert_allclose(ecdf, [0, 1 / 3, 2 / 3])
