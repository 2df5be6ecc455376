"""Zero-Order structure learning (Section II, docs/method.md §4): structures are the n! permutations
of the behaviours (highest layer first), passed around as their row in [`permutations`][]."""

from __future__ import annotations

from functools import cache
from itertools import permutations as _permutations

import numpy as np
from numba import njit


@cache
def permutations(n: int) -> np.ndarray:
    """Every structure of n behaviours, ``(n!, n)`` int64, lexicographic; read-only."""
    table = np.array(list(_permutations(range(n))), dtype=np.int64)
    table.flags.writeable = False
    return table


def alpha_schedule(alpha0: float, decay: float, episodes: int) -> np.ndarray:
    """Learning rate per episode, alpha_e = alpha0 * decay**e for e = 0..episodes-1 (Table 5)."""
    return alpha0 * decay ** np.arange(episodes, dtype=np.float64)


def structure_index(structure, perms: np.ndarray) -> int:
    """Row of ``perms`` holding this structure (behaviour indices, highest layer first)."""
    return int(np.flatnonzero((np.asarray(structure) == perms).all(axis=1))[0])


@cache
def value_offsets(n: int) -> np.ndarray:
    """``offsets[p, l] = l * n + T_p(l)``: where structure p's layer-l pair sits in a robot's V
    table flattened row by row, ``(n!, n)``; read-only."""
    perms = permutations(n)
    table = np.arange(n, dtype=np.int64) * n + perms
    table.flags.writeable = False
    return table


@njit(cache=True, inline="always")
def flat_value(V_flat: np.ndarray, offsets: np.ndarray, p: int) -> float:
    """Eq (8) with the folded values of eq (11), sum_l V[l, T_p(l)], from the flattened V."""
    total = V_flat[offsets[p, 0]]
    for layer in range(1, offsets.shape[1]):
        total += V_flat[offsets[p, layer]]
    return total


@njit(cache=True, inline="always")
def exact_search(V_flat: np.ndarray, offsets: np.ndarray, tie_u: float, values) -> int:
    """The optimum of eq (8) over all n! structures (``values``: scratch of that length); ties
    broken uniformly by ``tie_u`` in [0, 1)."""
    n_structures = offsets.shape[0]
    best_value = -np.inf
    for p in range(n_structures):
        values[p] = flat_value(V_flat, offsets, p)
        if values[p] > best_value:
            best_value = values[p]
    ties = 0
    for p in range(n_structures):
        if values[p] == best_value:
            ties += 1
    pick = min(int(tie_u * ties), ties - 1)
    for p in range(n_structures):
        if values[p] == best_value:
            if pick == 0:
                return p
            pick -= 1
    return 0
