"""Test oracles: the breeding of a pool written plainly with NumPy, which the compiled one is held
to: the same draws from the Generator in the same order, the same arithmetic in the same order."""

from __future__ import annotations

from dataclasses import astuple

import numpy as np


def roulette(fitness: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    weights = np.asarray(fitness, dtype=np.float64) - np.min(fitness) + 1e-6
    cumulative = np.cumsum(weights)
    picks = np.searchsorted(cumulative, rng.random(n) * cumulative[-1], side="right")
    return np.minimum(picks, len(weights) - 1)


def crossover(q1: np.ndarray, q2: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    a = np.asarray(alpha, dtype=np.float64)[:, None, None]
    return a * q1 + (1.0 - a) * q2


def soft_mutation(q: np.ndarray, noise: np.ndarray, scale: float) -> np.ndarray:
    sigma = scale * np.sqrt(np.sum(q * q, axis=(1, 2)))
    return q + noise * sigma[:, None, None]


def breed_reference(pool, fitness, rng, ops):
    """coevo.evolution.pools.breed, in NumPy."""
    elites, p_crossover, p_hard, p_soft, soft_scale, init_sigma = astuple(ops)
    population = pool.shape[0]
    n = population - elites
    order = np.argsort(-np.asarray(fitness), kind="stable")
    parent1 = pool[roulette(fitness, n, rng)]
    parent2 = pool[roulette(fitness, n, rng)]
    cross = rng.random(n) < p_crossover
    alpha = rng.random(n)
    children = np.where(cross[:, None, None], crossover(parent1, parent2, alpha), parent1)
    hard = rng.random(n) < p_hard
    fresh = rng.normal(0.0, init_sigma, size=children.shape)
    soft = ~hard & (rng.random(n) < p_soft)
    noise = rng.standard_normal(children.shape)
    children = np.where(hard[:, None, None], fresh, children)
    children = np.where(soft[:, None, None], soft_mutation(children, noise, soft_scale), children)
    return np.concatenate([pool[order[:elites]], children])
