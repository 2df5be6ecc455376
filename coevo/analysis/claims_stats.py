"""The statistics of a campaign's claims (docs/figures.md, "Claims statistics"): a paired claim
between two methods over seeds (BCa interval, sign-flip permutation test, equivalence, the
smallest detectable difference), Holm's adjustment, the verdict, and the aggregate views of
rliable (interquartile mean, stratified bootstrap, probability of improvement, performance
profiles) and of COCO (steps to a target and its fixed-target ECDF)."""

from __future__ import annotations

import math
from collections.abc import Callable, Hashable, Mapping, Sequence

import numpy as np

from coevo.analysis import stats
from coevo.errors import AnalysisError

LEVEL = 0.95  # every interval of the aggregate views
POWER = 0.8  # the power at which paired_claim's mde is detected
BATCH = 100  # resamples a call of a stratified statistic holds (memory, not numbers)
VERDICTS = ("a > b", "a < b", "level", "no difference shown")


def _vector(x: object, name: str, allow_inf: bool = False) -> np.ndarray:
    """``x`` as a 1-D float array, or an [`AnalysisError`][coevo.errors.AnalysisError] (a
    ValueError) naming ``name``."""
    v = np.asarray(x, dtype=float)
    if v.ndim != 1:
        raise AnalysisError(f"{name} must be a 1-D array, not of shape {v.shape}")
    bad = np.isnan(v) if allow_inf else ~np.isfinite(v)
    if bad.any():
        what = "NaN" if allow_inf else "NaN or inf"
        raise AnalysisError(f"{name} holds {what} at index {int(np.flatnonzero(bad)[0])}")
    return v


def paired_claim(
    a: Sequence[float] | np.ndarray,
    b: Sequence[float] | np.ndarray,
    *,
    margin: float,
    alpha: float = 0.05,
    resamples: int = 10_000,
    seed: int = 0,
) -> dict:
    """The claim "a differs from b" over seeds, ``a[i]`` and ``b[i]`` the statistic of seed i.

    On the differences d = a - b (the seed is the unit; its pairing removes what the seeds
    share): ``estimate`` = mean(d); ``ci_low``, ``ci_high`` its (1 - alpha) BCa bootstrap
    interval (``scipy.stats.bootstrap``, ``default_rng(seed)``); ``p`` the two-sided sign-flip
    permutation test of mean(d) (``scipy.stats.permutation_test``, ``permutation_type=
    "samples"``: exact over the 2^n sign patterns when 2^n <= ``resamples``, else ``resamples``
    seeded random patterns), so the statistic tested is the one estimated; zero differences are
    kept (``n_ties`` counts them). ``equivalence_low``, ``equivalence_high``: the (1 - 2 alpha)
    BCa interval of the same resamples, and ``equivalent`` whether it lies inside
    (-margin, +margin) (two one-sided tests at alpha). ``mde``: the smallest true mean
    difference these seeds detect with 80 % power at alpha two-sided, by the paired t
    approximation (t_{1-alpha/2, n-1} + t_{0.8, n-1}) sd(d) / sqrt(n).

    Without spread (one seed, or every d the same) there is no resampling: the intervals are
    [estimate, estimate] and ``mde`` is 0 (inf for one seed, which has no degrees of freedom);
    ``p`` is 1 for one seed or all d = 0, and one seed is never ``equivalent``.
    """
    from scipy import stats as sp

    x, y = _vector(a, "a"), _vector(b, "b")
    if len(x) != len(y):
        raise AnalysisError(f"a and b must pair seed by seed: {len(x)} values in a, {len(y)} in b")
    if len(x) == 0:
        raise AnalysisError("a and b hold no seed")
    if not (math.isfinite(margin) and margin >= 0):
        raise AnalysisError(f"margin must be a finite number >= 0, not {margin!r}")
    if not 0 < alpha < 0.5:
        raise AnalysisError(f"alpha must lie in (0, 0.5), not {alpha!r}")
    if int(resamples) < 1:
        raise AnalysisError(f"resamples must be at least 1, not {resamples!r}")
    d = x - y
    n = len(d)
    estimate = float(d.mean())
    sd = float(d.std(ddof=1)) if n > 1 else math.nan
    ci = eq = (estimate, estimate)
    # BCa needs spread: its jackknife is 0 / 0 for constant d, also for d constant but for rounding
    if n > 1 and np.ptp(d) > 1e-12 * max(1.0, float(np.abs(d).max())):
        boot = sp.bootstrap(
            (d,),
            np.mean,
            n_resamples=int(resamples),
            confidence_level=1 - alpha,
            method="BCa",
            rng=np.random.default_rng(seed),
        )
        narrow = sp.bootstrap(  # the same resamples, at the equivalence level
            (d,),
            np.mean,
            n_resamples=0,
            confidence_level=1 - 2 * alpha,
            method="BCa",
            bootstrap_result=boot,
        )
        ci = (float(boot.confidence_interval.low), float(boot.confidence_interval.high))
        eq = (float(narrow.confidence_interval.low), float(narrow.confidence_interval.high))
    p = 1.0
    if n > 1 and (d != 0).any():
        test = sp.permutation_test(
            (d,),
            np.mean,
            permutation_type="samples",
            n_resamples=int(resamples),
            alternative="two-sided",
            rng=np.random.default_rng(seed),
        )
        p = float(test.pvalue)
    if n < 2:
        mde = math.inf
    else:
        t = sp.t.ppf(1 - alpha / 2, n - 1) + sp.t.ppf(POWER, n - 1)
        mde = float(t * sd / math.sqrt(n))
    return {
        "n": n,
        "mean_a": float(x.mean()),
        "mean_b": float(y.mean()),
        "estimate": estimate,
        "ci_low": ci[0],
        "ci_high": ci[1],
        "p": p,
        "n_ties": int((d == 0).sum()),
        "equivalence_low": eq[0],
        "equivalence_high": eq[1],
        "equivalent": bool(n > 1 and -margin < eq[0] and eq[1] < margin),
        "mde": mde,
    }


def holm(pvalues: Sequence[float] | np.ndarray) -> np.ndarray:
    """Holm's (1979) step-down adjustment of the p-values of one family of claims: the k-th
    smallest times (m - k + 1), made monotone in that order and capped at 1, which controls the
    family-wise error at alpha; NaN stays NaN and is not counted. The adjustment of
    ``comparisons.csv`` ([`coevo.analysis.stats.holm`][]), the same function."""
    return stats.holm(pvalues)


def verdict(estimate: float, p_holm: float, equivalent: bool, alpha: float = 0.05) -> str:
    """What a claim may say: ``"a > b"`` or ``"a < b"`` (by the sign of ``estimate``) when the
    Holm-adjusted p is below ``alpha``; else ``"level"`` when the equivalence interval lies
    inside the margin (``equivalent``); else ``"no difference shown"`` (neither a difference nor
    its absence: more seeds, or a wider margin, are needed)."""
    if p_holm < alpha and estimate != 0:
        return "a > b" if estimate > 0 else "a < b"
    return "level" if equivalent else "no difference shown"


def iqm(x: Sequence[float] | np.ndarray) -> float:
    """The interquartile mean (rliable, Agarwal et al. 2021): the mean of the middle half,
    ``scipy.stats.trim_mean(x, 0.25)`` (a quarter cut at each end); robust to outlier runs,
    unlike the mean, and less wasteful than the median."""
    from scipy import stats as sp

    return float(sp.trim_mean(_vector(x, "x"), 0.25))


Batch = Callable[[list[np.ndarray]], np.ndarray]  # samples (..., n_i) -> the statistic (...)


def _stratified(samples: list[np.ndarray], of: Batch, resamples: int, seed: int) -> tuple:
    """(estimate, low, high): ``of(samples)`` and its 95 % percentile interval when every
    sample is resampled on its own (``scipy.stats.bootstrap``, ``paired=False``); a sample of
    one value resamples to itself, so it is held fixed (scipy needs two)."""
    from scipy import stats as sp

    estimate = float(of(samples))
    moving = [i for i, s in enumerate(samples) if len(s) > 1]
    if not moving:
        return estimate, estimate, estimate

    def statistic(*drawn: np.ndarray, axis: int = -1) -> np.ndarray:
        lead = drawn[0].shape[:-1]
        full = [np.broadcast_to(s, (*lead, 1)) if len(s) == 1 else s for s in samples]
        for i, values in zip(moving, drawn, strict=True):
            full[i] = values
        return of(full)

    boot = sp.bootstrap(
        tuple(samples[i] for i in moving),
        statistic,
        n_resamples=int(resamples),
        confidence_level=LEVEL,
        method="percentile",
        vectorized=True,
        batch=BATCH,
        rng=np.random.default_rng(seed),
    )
    return estimate, float(boot.confidence_interval.low), float(boot.confidence_interval.high)


def _tasks(scores: Mapping[Hashable, object], name: str) -> list[np.ndarray]:
    if not scores:
        raise AnalysisError(f"{name} holds no task")
    out = [_vector(v, f"{name}[{k!r}]") for k, v in scores.items()]
    empty = [k for k, v in zip(scores, out, strict=True) if len(v) == 0]
    if empty:
        raise AnalysisError(f"{name}[{empty[0]!r}] holds no run")
    return out


def stratified_bootstrap_ci(
    scores: Mapping[Hashable, object],
    statistic: Callable[[np.ndarray], float],
    resamples: int = 2000,
    seed: int = 0,
) -> tuple[float, float, float]:
    """(estimate, low, high): ``statistic`` of every task's runs pooled, with rliable's
    stratified bootstrap (Agarwal et al. 2021): the runs of each task resampled with
    replacement on their own (tasks are fixed, runs vary), the statistic of the pooled
    resample; 95 % percentile interval, ``default_rng(seed)``. ``statistic`` takes a 1-D array
    (e.g. [`iqm`][])."""
    samples = _tasks(scores, "scores")

    def pooled(samples: list[np.ndarray]) -> np.ndarray:
        lead = np.broadcast_shapes(*(s.shape[:-1] for s in samples))
        joined = np.concatenate([np.broadcast_to(s, (*lead, s.shape[-1])) for s in samples], -1)
        return np.apply_along_axis(statistic, -1, joined)

    return _stratified(samples, pooled, resamples, seed)


def _improvement(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The Mann-Whitney probability P(X > Y) + P(X = Y) / 2 over all pairs (last axis)."""
    gt = (x[..., :, None] > y[..., None, :]).mean(axis=(-2, -1))
    eq = (x[..., :, None] == y[..., None, :]).mean(axis=(-2, -1))
    return gt + 0.5 * eq


def probability_of_improvement(
    a: Mapping[Hashable, object],
    b: Mapping[Hashable, object],
    resamples: int = 2000,
    seed: int = 0,
) -> tuple[float, float, float]:
    """(p, low, high): rliable's probability of improvement P(X > Y) (Agarwal et al. 2021):
    per task the probability that a run of a scores above a run of b (the Mann-Whitney U over
    n_a n_b, ties counting 1/2), averaged over the tasks; its 95 % percentile interval resamples
    the runs of a and of b within each task independently (``default_rng(seed)``). 0.5 is no
    difference; it says how often, not by how much."""
    if set(a) != set(b):
        raise AnalysisError(
            f"a and b must have the same tasks: {sorted(map(str, set(a) ^ set(b)))}"
        )
    keys = list(a)
    xs, ys = _tasks(a, "a"), _tasks({k: b[k] for k in keys}, "b")
    samples = [s for pair in zip(xs, ys, strict=True) for s in pair]

    def mean_over_tasks(samples: list[np.ndarray]) -> np.ndarray:
        per_task = [_improvement(samples[i], samples[i + 1]) for i in range(0, len(samples), 2)]
        return np.mean(np.broadcast_arrays(*per_task), axis=0)

    return _stratified(samples, mean_over_tasks, resamples, seed)


def performance_profile(scores: Sequence[float] | np.ndarray, taus: Sequence[float]) -> np.ndarray:
    """rliable's score distribution (Agarwal et al. 2021): for each threshold tau the fraction
    of runs whose score is above tau (strictly), a curve falling from 1 to 0 that shows every
    run rather than one aggregate."""
    s = _vector(scores, "scores")
    t = _vector(taus, "taus", allow_inf=True)
    if len(s) == 0:
        raise AnalysisError("scores holds no run")
    return (s[None, :] > t[:, None]).mean(axis=1)


def steps_to_target(
    curve: Sequence[float] | np.ndarray, robot_steps: Sequence[float] | np.ndarray, target: float
) -> float:
    """The robot steps spent by the first generation whose value is at least ``target`` (COCO's
    fixed-target run time, Hansen et al.), inf if none reaches it; a NaN value reaches
    nothing."""
    c = np.asarray(curve, dtype=float)
    steps = _vector(robot_steps, "robot_steps")
    if c.ndim != 1 or len(c) != len(steps):
        raise AnalysisError(
            f"curve and robot_steps must be 1-D of one length, not {c.shape} and {steps.shape}"
        )
    reached = np.flatnonzero(c >= target)
    return float(steps[reached[0]]) if len(reached) else math.inf


def fixed_target_ecdf(
    steps: Sequence[float] | np.ndarray, budgets: Sequence[float] | np.ndarray
) -> np.ndarray:
    """The fixed-target ECDF (COCO, Hansen et al.; IOHanalyzer): for each budget the fraction
    of seeds whose [`steps_to_target`][] is at most that budget (inf never is)."""
    s = _vector(steps, "steps", allow_inf=True)
    b = _vector(budgets, "budgets", allow_inf=True)
    if len(s) == 0:
        raise AnalysisError("steps holds no seed")
    return (s[None, :] <= b[:, None]).mean(axis=1)
