"""Random search (``ga.method=random``, docs/method.md §8): fresh sets every trial, none bred."""

from __future__ import annotations

import numpy as np

from coevo.evolution.pools import init_pools


def random_sets(
    rng: np.random.Generator, trials: int, n_states: tuple[int, ...], sigma: float
) -> tuple[np.ndarray, list[np.ndarray]]:
    """``trials`` fresh sets: the members ``(trials, kinds)`` (set t is trial t's) and each kind's
    tables ``(trials, states_b, 2)`` ~ N(0, sigma^2), as the initial pools (Table 5)."""
    tables = init_pools(rng, trials, n_states, sigma)
    members = np.repeat(np.arange(trials)[:, None], len(n_states), axis=1)
    return members, tables
