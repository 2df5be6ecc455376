"""Genetic operators on Q-tables (Section III.B), batched over children: arrays ``(n, states, 2)``.

Each function takes its random draws (or its Generator) explicitly.
"""

from __future__ import annotations

import numpy as np


def roulette(fitness: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` indices drawn with probability proportional to ``f - min(f) + 1e-6`` (roulette)."""
    weights = np.asarray(fitness, dtype=np.float64) - np.min(fitness) + 1e-6
    cumulative = np.cumsum(weights)
    picks = np.searchsorted(cumulative, rng.random(n) * cumulative[-1], side="right")
    return np.minimum(picks, len(weights) - 1)


def crossover(q1: np.ndarray, q2: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """Eq (19): ``alpha * Q1 + (1 - alpha) * Q2`` with one ``alpha ~ U(0, 1)`` per child."""
    a = np.asarray(alpha, dtype=np.float64)[:, None, None]
    return a * q1 + (1.0 - a) * q2


def hard_mutation(rng: np.random.Generator, shape: tuple[int, ...], sigma: float) -> np.ndarray:
    """Eq (17): completely new tables ``N(0, sigma^2)`` (sigma = 1 in Table 5)."""
    return rng.normal(0.0, sigma, size=shape)


def soft_mutation(q: np.ndarray, noise: np.ndarray, scale: float) -> np.ndarray:
    """Eq (18): ``Q + N(0, sigma^2)`` on every entry with ``sigma = scale * ||Q||_F`` per table;
    ``noise`` is standard normal of Q's shape."""
    sigma = scale * np.sqrt(np.sum(q * q, axis=(1, 2)))
    return q + noise * sigma[:, None, None]
