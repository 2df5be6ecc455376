"""Behaviours as Q-tables (eq 15) with greedy action selection (eq 16), and their activity: the
0/1 phenotype the kernel sees, folded into one bit mask per joint percept (docs/method.md §2)."""

from __future__ import annotations

import numpy as np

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
    """A task's hand-designed behaviours ``(n, max states)`` as Q-tables ``(states_b, 2)``."""
    return [activity_to_q(hand[b, :s]) for b, s in enumerate(states)]


def stack_activity(tables: list[np.ndarray], width: int | None = None) -> np.ndarray:
    """Per-kind activity tables ``[(T, states_b)]`` -> one padded array ``(T, n, width)``."""
    width = width or max(t.shape[1] for t in tables)
    out = np.zeros((tables[0].shape[0], len(tables), width), dtype=np.uint8)
    for b, t in enumerate(tables):
        out[:, b, : t.shape[1]] = t
    return out


def percept_masks(activity: np.ndarray, state_of_percept: np.ndarray) -> np.ndarray:
    """Bit masks of active behaviours per joint percept, ``(T, n, width)`` -> ``(T, percepts)``:
    bit ``b`` of ``mask[t, p]`` is behaviour b's activity in state ``state_of_percept[b, p]``."""
    activity = np.asarray(activity, dtype=np.uint8)
    state_of_percept = np.asarray(state_of_percept, dtype=np.intp)
    n = state_of_percept.shape[0]
    kind = np.min_scalar_type((1 << n) - 1)
    chosen = activity[:, np.arange(n)[:, None], state_of_percept].astype(kind)  # (T, n, P)
    chosen <<= np.arange(n, dtype=kind)[:, None]
    return np.bitwise_or.reduce(chosen, axis=1).astype(np.int64)
