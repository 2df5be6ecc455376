"""Random search (``ga.method=random``, docs/method.md §8): the baseline for the genetic search.
Every trial of every generation takes a fresh behaviour set drawn as the initial pools are
(Table 5: Q-tables ~ N(0, init_sigma^2), the distribution of hard mutation, eq 17); nothing is
bred."""

from __future__ import annotations

import numpy as np


def random_sets(
    rng: np.random.Generator, trials: int, n_states: tuple[int, ...], sigma: float
) -> tuple[np.ndarray, list[np.ndarray]]:
    """``trials`` fresh behaviour sets: the members ``(trials, kinds)`` (set t is trial t's, so
    every column is ``0..trials-1``) and each kind's tables ``(trials, states_b, 2)`` ~
    N(0, sigma^2)."""
    tables = [rng.normal(0.0, sigma, size=(trials, s, 2)) for s in n_states]
    members = np.repeat(np.arange(trials)[:, None], len(n_states), axis=1)
    return members, tables
