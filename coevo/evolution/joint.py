"""A standard one-population GA (``ga.method=joint``, docs/method.md §8): individual j, a whole
behaviour set, is row j of every kind's pool of [`coevo.evolution.pools`][]."""

from __future__ import annotations

import numpy as np

from coevo.evolution.fitness import share_fitness
from coevo.evolution.pools import Operators, draw_trials
from coevo.evolution.structures import selection


def draw_sets(
    rng: np.random.Generator, trials: int, population: int, kinds: int, sampling: str
) -> np.ndarray:
    """The set each trial takes, ``(trials, kinds)`` with equal columns: the draws of
    [`draw_trials`][coevo.evolution.pools.draw_trials] for one pool."""
    return np.repeat(draw_trials(rng, trials, population, 1, sampling), kinds, axis=1)


set_fitness = share_fitness  # eq (14) for whole sets (members (T,): the set of each trial)


def breed_sets(
    pools: list[np.ndarray],
    fitness: np.ndarray,
    rng: np.random.Generator,
    ops: Operators,
    chosen: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None,
) -> list[np.ndarray]:
    """The next generation of the one pool of sets (docs/method.md §8): eqs (17-19) on each table,
    one crossover draw a child; ``chosen``: a [`selection`][coevo.evolution.structures.selection]
    already drawn (an evolved structure of the set is bred from the same parents)."""
    population = pools[0].shape[0]
    n = population - ops.elites
    if chosen is None:
        chosen = selection(fitness, rng, n, ops.p_crossover)
    order, parent1, parent2, cross = chosen
    out = []
    for pool in pools:
        alpha = rng.random(n)[:, None, None]
        hard = rng.random(n) < ops.p_hard
        fresh = rng.normal(0.0, ops.init_sigma, (n, *pool.shape[1:]))
        soft = (rng.random(n) < ops.p_soft) & ~hard
        noise = rng.standard_normal((n, *pool.shape[1:]))
        q1, q2 = pool[parent1], pool[parent2]
        child = np.where(cross[:, None, None], alpha * q1 + (1.0 - alpha) * q2, q1)  # eq (19)
        child = np.where(hard[:, None, None], fresh, child)  # eq (17)
        sigma = ops.soft_scale * np.sqrt(np.sum(child * child, axis=(1, 2)))[:, None, None]
        child = np.where(soft[:, None, None], child + noise * sigma, child)  # eq (18)
        out.append(np.concatenate([pool[order[: ops.elites]], child]))
    return out
