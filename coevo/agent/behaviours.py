"""Behaviours as Q-tables (eq 15) with greedy action selection (eq 16), and their activity.

A behaviour's genome is a real table ``Q`` of shape ``(states, 2)``: column 0 is its action, column
1 No-Action. Greedy choice acts where ``Q[s, 0] >= Q[s, 1]``, so the phenotype is a 0/1 *activity
table* over the behaviour's states; the lifetime kernel only ever sees activity, folded into one bit
mask per joint percept (bit ``b`` set when behaviour ``b`` is active there)."""

from __future__ import annotations

import numpy as np
from numba import njit

ACT, NO_ACTION = 0, 1


def greedy_activity(q: np.ndarray) -> np.ndarray:
    """Eq (16): 1 where the action's value is at least No-Action's. ``q`` (..., states, 2)."""
    q = np.asarray(q)
    return (q[..., ACT] >= q[..., NO_ACTION]).astype(np.uint8)


def activity_to_q(activity: np.ndarray) -> np.ndarray:
    """The Q-table of an activity table: [1, 0] where it acts, [0, 1] elsewhere."""
    a = np.asarray(activity, dtype=np.float64)
    return np.stack([a, 1.0 - a], axis=-1)


def hand_q_tables(hand: np.ndarray, states: tuple[int, ...]) -> list[np.ndarray]:
    """A task's hand-designed behaviours ``(n, max states)`` as one Q-table per kind,
    shapes ``(states_b, 2)``."""
    return [activity_to_q(hand[b, :s]) for b, s in enumerate(states)]


def stack_activity(tables: list[np.ndarray], width: int | None = None) -> np.ndarray:
    """Per-kind activity tables ``[(T, states_b)]`` -> one padded array ``(T, n, width)``."""
    width = width or max(t.shape[1] for t in tables)
    out = np.zeros((tables[0].shape[0], len(tables), width), dtype=np.uint8)
    for b, t in enumerate(tables):
        out[:, b, : t.shape[1]] = t
    return out


def percept_masks(activity: np.ndarray, state_of_percept: np.ndarray) -> np.ndarray:
    """Bit masks of active behaviours per joint percept, ``(T, n, width)`` -> ``(T, percepts)``.

    Bit ``b`` of ``mask[t, p]`` is behaviour b's activity in its own state M_b(p)
    (``state_of_percept[b, p]``).
    """
    activity = np.ascontiguousarray(activity, dtype=np.uint8)
    return _masks(activity, np.ascontiguousarray(state_of_percept, dtype=np.int64))


@njit(cache=True)
def _masks(activity: np.ndarray, state_of_percept: np.ndarray) -> np.ndarray:
    trials, n, _ = activity.shape
    mask = np.zeros((trials, state_of_percept.shape[1]), dtype=np.int64)
    for t in range(trials):
        for b in range(n):
            for p in range(state_of_percept.shape[1]):
                mask[t, p] |= np.int64(activity[t, b, state_of_percept[b, p]]) << b
    return mask
