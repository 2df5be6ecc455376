"""Behaviour pools (Section III.A), ESP-style trial draws and breeding (eqs 17-19), compiled, in
one file (numba caches a function with the code it calls from its own file only)."""

from __future__ import annotations

from dataclasses import astuple, dataclass

import numpy as np
from numba import njit


@dataclass(frozen=True)
class Operators:
    """What breeding takes (docs/method.md §5): the ``ga.*`` keys of these names, with the
    generation's mutation rates as ``p_hard`` and ``p_soft``."""

    elites: int
    p_crossover: float
    p_hard: float
    p_soft: float
    soft_scale: float
    init_sigma: float


def init_pools(
    rng: np.random.Generator, population: int, n_states: tuple[int, ...], sigma: float
) -> list[np.ndarray]:
    """One pool per kind, ``(population, states_b, 2)`` tables ~ N(0, sigma^2) (Table 5)."""
    return [rng.normal(0.0, sigma, size=(population, s, 2)) for s in n_states]


def draw_trials(
    rng: np.random.Generator, trials: int, population: int, kinds: int, sampling: str
) -> np.ndarray:
    """The individual each trial takes from each pool, ``(trials, kinds)``: ``random`` (the paper)
    or ``balanced`` (docs/method.md §5)."""
    if sampling == "random":
        return rng.integers(0, population, size=(trials, kinds))
    out = np.empty((trials, kinds), dtype=np.int64)
    full, rest = divmod(trials, population)
    for b in range(kinds):
        members = np.concatenate(
            [np.repeat(np.arange(population), full), rng.permutation(population)[:rest]]
        )
        out[:, b] = rng.permutation(members)
    return out


def breed(
    pool: np.ndarray, fitness: np.ndarray, rng: np.random.Generator, ops: Operators
) -> np.ndarray:
    """The next generation of one pool (docs/method.md §5): elites, roulette, eq (19), then eq (17)
    or else eq (18). All draws are taken whatever the rates, so the streams do not shift when a
    rate changes; the tests hold it to a plain NumPy version (tests/oracles.py), to the bit."""
    pool, fitness = (np.ascontiguousarray(a, dtype=np.float64) for a in (pool, fitness))
    rates = (float(v) for v in astuple(ops)[1:])  # p_crossover .. init_sigma, in _breed's order
    return _breed(pool, fitness, rng, int(ops.elites), *rates)


@njit(cache=True)
def _numpy_sum(a: np.ndarray) -> float:
    """``np.sum`` of a contiguous run, to the bit: NumPy's pairwise summation order."""
    n = a.shape[0]
    if n < 8:
        res = -0.0
        for i in range(n):
            res += a[i]
        return res
    if n <= 128:
        r0, r1, r2, r3, r4, r5, r6, r7 = a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7]
        i = 8
        while i < n - n % 8:
            r0, r1, r2, r3 = r0 + a[i], r1 + a[i + 1], r2 + a[i + 2], r3 + a[i + 3]
            r4, r5, r6, r7 = r4 + a[i + 4], r5 + a[i + 5], r6 + a[i + 6], r7 + a[i + 7]
            i += 8
        res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
        while i < n:
            res += a[i]
            i += 1
        return res
    half = n // 2
    half -= half % 8
    return _numpy_sum(a[:half]) + _numpy_sum(a[half:])


@njit(cache=True)
def roulette(fitness: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Roulette-wheel selection: for each ``u`` in [0, 1), an index with probability proportional
    to ``f - min(f) + 1e-6``."""
    weights = fitness - fitness.min() + 1e-6
    cumulative = np.cumsum(weights)
    picks = np.searchsorted(cumulative, u * cumulative[-1], side="right")
    return np.minimum(picks, weights.shape[0] - 1)


@njit(cache=True, inline="always")
def crossover(q1: np.ndarray, q2: np.ndarray, alpha: float) -> np.ndarray:
    """Eq (19): ``alpha * Q1 + (1 - alpha) * Q2``, ``alpha ~ U(0, 1)``."""
    return alpha * q1 + (1.0 - alpha) * q2


@njit(cache=True)
def hard_mutation(rng: np.random.Generator, shape: tuple, sigma: float) -> np.ndarray:
    """Eq (17): completely new tables ``N(0, sigma^2)`` (``ga.init_sigma``)."""
    return rng.normal(0.0, sigma, shape)


@njit(cache=True, inline="always")
def soft_mutation(q: np.ndarray, noise: np.ndarray, scale: float) -> np.ndarray:
    """Eq (18): ``Q + noise * sigma``, ``sigma = scale * ||Q||_F``, ``noise`` standard normal."""
    flat = q.reshape(q.size)
    sigma = scale * np.sqrt(_numpy_sum(flat * flat))
    return q + noise * sigma


@njit(cache=True)
def _breed(pool, fitness, rng, elites, p_crossover, p_hard, p_soft, soft_scale, init_sigma):
    population, states, width = pool.shape
    n = population - elites
    order = np.argsort(-fitness, kind="mergesort")  # stable, as NumPy's "stable"
    parent1 = roulette(fitness, rng.random(n))
    parent2 = roulette(fitness, rng.random(n))
    cross = rng.random(n) < p_crossover
    alpha = rng.random(n)
    hard = rng.random(n) < p_hard
    fresh = hard_mutation(rng, (n, states, width), init_sigma)
    soft = rng.random(n) < p_soft
    noise = rng.standard_normal((n, states, width))
    out = np.empty_like(pool)
    for j in range(elites):
        out[j] = pool[order[j]]
    for j in range(n):
        child = out[elites + j]
        q1, q2 = pool[parent1[j]], pool[parent2[j]]
        if hard[j]:
            child[:] = fresh[j]
        elif cross[j]:
            child[:] = crossover(q1, q2, alpha[j])
        else:
            child[:] = q1
        if soft[j] and not hard[j]:
            child[:] = soft_mutation(child, noise[j], soft_scale)
    return out
