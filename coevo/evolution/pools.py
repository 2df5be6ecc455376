"""Behaviour pools (Section III.A): one pool of Q-tables per behaviour kind, ESP-style trial draws,
and the breeding of the next generation (elitism, roulette, crossover, hard/soft mutation)."""

from __future__ import annotations

import numpy as np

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
