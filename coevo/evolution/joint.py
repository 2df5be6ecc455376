"""A standard one-population GA (``ga.method=joint``, docs/method.md §8): the alternative to the
paper's separate pools (Section III.A) that the paper argues against. One pool of ``population``
individuals, each a whole behaviour set (one Q-table per behaviour kind), is stored as the pools
of [`coevo.evolution.pools`][]: individual j is row j of every kind's pool. A trial takes one
individual whole; its fitness is eq (14) for the set; breeding selects and crosses whole sets and
applies the genetic operators (eqs 17-19) to each behaviour's table."""

from __future__ import annotations

import numpy as np

from coevo.evolution.fitness import share_fitness
from coevo.evolution.pools import draw_trials
from coevo.evolution.structures import selection


def draw_sets(
    rng: np.random.Generator, trials: int, population: int, kinds: int, sampling: str
) -> np.ndarray:
    """The individual (whole set) each trial takes, ``(trials, kinds)`` with equal columns: the
    draws of [`draw_trials`][coevo.evolution.pools.draw_trials] for one pool (``random`` or
    ``balanced``)."""
    one = draw_trials(rng, trials, population, 1, sampling)
    return np.repeat(one, kinds, axis=1)


def set_fitness(members: np.ndarray, trial_fit: np.ndarray, population: int) -> np.ndarray:
    """Eq (14) for whole sets: an individual's fitness is the mean fitness of the trials it joined
    (``members`` (T,): the individual of each trial); one that joined none gets the lowest
    fitness of the generation."""
    return share_fitness(members, trial_fit, population)


def breed_sets(
    pools: list[np.ndarray],
    fitness: np.ndarray,
    rng: np.random.Generator,
    *,
    elites: int,
    p_crossover: float,
    p_hard: float,
    p_soft: float,
    soft_scale: float,
    init_sigma: float,
    chosen: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None,
) -> list[np.ndarray]:
    """The next generation of the one pool of sets (the rules of
    [`breed`][coevo.evolution.pools.breed], on sets).

    The ``elites`` best sets are copied unchanged. Every other child: parent sets 1 and 2 by
    roulette on the set fitness; with ``p_crossover`` (one draw per child) every behaviour's table
    is eq (19) of the parents' tables, with its own ``alpha ~ U(0, 1)``, else the child is a copy
    of parent 1; then each behaviour's table on its own: with ``p_hard`` a fresh table (eq 17), or
    else with ``p_soft`` soft mutation (eq 18). All draws are taken whatever the rates.
    ``chosen``: the selection ([`selection`][coevo.evolution.structures.selection]) already drawn
    from ``rng``, so that an evolved structure, part of the set, is bred from the same parents."""
    population = pools[0].shape[0]
    n = population - elites
    if chosen is None:
        chosen = selection(fitness, rng, n, p_crossover)
    order, parent1, parent2, cross = chosen
    out = []
    for pool in pools:
        alpha = rng.random(n)[:, None, None]
        hard = rng.random(n) < p_hard
        fresh = rng.normal(0.0, init_sigma, (n, *pool.shape[1:]))
        soft = (rng.random(n) < p_soft) & ~hard
        noise = rng.standard_normal((n, *pool.shape[1:]))
        q1, q2 = pool[parent1], pool[parent2]
        child = np.where(cross[:, None, None], alpha * q1 + (1.0 - alpha) * q2, q1)  # eq (19)
        child = np.where(hard[:, None, None], fresh, child)  # eq (17)
        norm = np.sqrt(np.sum(child * child, axis=(1, 2)))[:, None, None]
        child = np.where(soft[:, None, None], child + noise * (soft_scale * norm), child)  # (18)
        out.append(np.concatenate([pool[order[:elites]], child]))
    return out
