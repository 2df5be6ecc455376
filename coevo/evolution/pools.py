"""Behaviour pools (Section III.A): one pool of Q-tables per behaviour kind, ESP-style trial draws,
and the breeding of the next generation (elitism, roulette, crossover, hard/soft mutation)."""

from __future__ import annotations

import numpy as np
from numba import njit

from coevo.evolution.operators import crossover, hard_mutation, roulette, soft_mutation


def init_pools(
    rng: np.random.Generator, population: int, n_states: tuple[int, ...], sigma: float
) -> list[np.ndarray]:
    """One pool per kind, ``(population, states_b, 2)`` tables ~ N(0, sigma^2) (Table 5)."""
    return [rng.normal(0.0, sigma, size=(population, s, 2)) for s in n_states]


def draw_trials(
    rng: np.random.Generator, trials: int, population: int, kinds: int, sampling: str
) -> np.ndarray:
    """The individual each trial takes from each pool, ``(trials, kinds)``.

    ``random``: uniform with replacement (the paper). ``balanced``: every individual joins
    ``trials // population`` trials, and the remaining ``trials % population`` places go to
    distinct individuals chosen at random; each pool is shuffled independently.
    """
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
    pool: np.ndarray,
    fitness: np.ndarray,
    rng: np.random.Generator,
    *,
    elites: int,
    p_crossover: float,
    p_hard: float,
    p_soft: float,
    soft_scale: float,
    init_sigma: float,
) -> np.ndarray:
    """The next generation of one pool (SPEC 5): :func:`breed_reference`, in numba. It takes the
    same draws from ``rng`` in the same order and does the same arithmetic in the same order
    (soft mutation's norm adds up as NumPy's pairwise sum does), so the numbers are identical
    (tested); it spares a run the cost of a dozen small NumPy calls per pool and generation."""
    return _breed(
        np.ascontiguousarray(pool, dtype=np.float64),
        np.ascontiguousarray(fitness, dtype=np.float64),
        rng,
        int(elites),
        float(p_crossover),
        float(p_hard),
        float(p_soft),
        float(soft_scale),
        float(init_sigma),
    )


def breed_reference(
    pool: np.ndarray,
    fitness: np.ndarray,
    rng: np.random.Generator,
    *,
    elites: int,
    p_crossover: float,
    p_hard: float,
    p_soft: float,
    soft_scale: float,
    init_sigma: float,
) -> np.ndarray:
    """The next generation of one pool (SPEC 5).

    The ``elites`` best are copied unchanged. Every other child: parent 1 by roulette; with
    ``p_crossover`` a second parent by roulette and eq (19), else a copy of parent 1; then with
    ``p_hard`` a fresh table (eq 17), or else with ``p_soft`` soft mutation (eq 18). All draws are
    taken whatever the rates, so the random streams do not shift when a rate changes or is zero.
    """
    population = pool.shape[0]
    n = population - elites
    order = np.argsort(-np.asarray(fitness), kind="stable")
    parent1 = pool[roulette(fitness, n, rng)]
    parent2 = pool[roulette(fitness, n, rng)]
    cross = rng.random(n) < p_crossover
    alpha = rng.random(n)
    children = np.where(cross[:, None, None], crossover(parent1, parent2, alpha), parent1)
    hard = rng.random(n) < p_hard
    fresh = hard_mutation(rng, children.shape, init_sigma)
    soft = ~hard & (rng.random(n) < p_soft)
    noise = rng.standard_normal(children.shape)
    children = np.where(hard[:, None, None], fresh, children)
    children = np.where(soft[:, None, None], soft_mutation(children, noise, soft_scale), children)
    return np.concatenate([pool[order[:elites]], children])


@njit(cache=True)
def _numpy_sum(a: np.ndarray) -> float:
    """The sum of a contiguous run, added up in NumPy's order (pairwise summation: eight running
    sums for up to 128 values, halves above), so that it equals ``np.sum`` to the bit."""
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
def _roulette(fitness: np.ndarray, u: np.ndarray) -> np.ndarray:
    """:func:`coevo.evolution.operators.roulette` for given uniforms ``u``."""
    weights = fitness - fitness.min() + 1e-6
    cumulative = np.cumsum(weights)
    picks = np.searchsorted(cumulative, u * cumulative[-1], side="right")
    return np.minimum(picks, weights.shape[0] - 1)


@njit(cache=True)
def _breed(pool, fitness, rng, elites, p_crossover, p_hard, p_soft, soft_scale, init_sigma):
    population, states, width = pool.shape
    n = population - elites
    order = np.argsort(-fitness, kind="mergesort")  # stable, as NumPy's "stable"
    parent1 = _roulette(fitness, rng.random(n))
    parent2 = _roulette(fitness, rng.random(n))
    cross = rng.random(n) < p_crossover
    alpha = rng.random(n)
    hard = rng.random(n) < p_hard
    fresh = rng.normal(0.0, init_sigma, (n, states, width))  # eq (17)
    soft = rng.random(n) < p_soft
    noise = rng.standard_normal((n, states, width))
    out = np.empty_like(pool)
    for j in range(elites):
        out[j] = pool[order[j]]
    for j in range(n):
        child = out[elites + j]
        q1, q2, a = pool[parent1[j]], pool[parent2[j]], alpha[j]
        if hard[j]:
            child[:] = fresh[j]
        elif cross[j]:
            child[:] = a * q1 + (1.0 - a) * q2  # eq (19)
        else:
            child[:] = q1
        if soft[j] and not hard[j]:  # eq (18): sigma = scale * ||child||_F
            flat = child.reshape(states * width)
            sigma = soft_scale * np.sqrt(_numpy_sum(flat * flat))
            child[:] = child + noise[j] * sigma
    return out
