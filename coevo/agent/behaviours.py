"""Behaviours as Q-tables (eq 15) with greedy action selection (eq 16), and their activity.

A behaviour's genome is a real table ``Q`` of shape ``(states, 2)``: column 0 is its action, column
1 No-Action. Greedy choice acts where ``Q[s, 0] >= Q[s, 1]``, so the phenotype is a 0/1 *activity
table* over the behaviour's states; the lifetime kernel only ever sees activity, folded into one bit
mask per percept (bit ``b`` set when behaviour ``b`` is active)."""

from __future__ import annotations

import numpy as np

from coevo.tasks import lifting

ACT, NO_ACTION = 0, 1


def greedy_activity(q: np.ndarray) -> np.ndarray:
    """Eq (16): 1 where the action's value is at least No-Action's. ``q`` (..., states, 2)."""
    q = np.asarray(q)
    return (q[..., ACT] >= q[..., NO_ACTION]).astype(np.uint8)


def activity_to_q(activity: np.ndarray) -> np.ndarray:
    """The Q-table of an activity table: [1, 0] where it acts, [0, 1] elsewhere."""
    a = np.asarray(activity, dtype=np.float64)
    return np.stack([a, 1.0 - a], axis=-1)


def hand_q_tables() -> list[np.ndarray]:
    """The hand-designed behaviours (Table 2) as one Q-table per kind, shapes (states_b, 2)."""
    act = lifting.hand_activity()
    return [activity_to_q(act[b, : lifting.N_STATES[b]]) for b in range(5)]


def stack_activity(tables: list[np.ndarray]) -> np.ndarray:
    """Per-kind activity tables ``[(n, states_b)]`` -> one padded array ``(n, 5, MAX_STATES)``."""
    n = tables[0].shape[0]
    out = np.zeros((n, len(tables), lifting.MAX_STATES), dtype=np.uint8)
    for b, t in enumerate(tables):
        out[:, b, : t.shape[1]] = t
    return out


def percept_masks(activity: np.ndarray) -> np.ndarray:
    """Bit masks of active behaviours per percept, ``(n, 5, MAX_STATES)`` -> ``(n, N_PERCEPTS)``.

    Bit ``b`` of ``mask[t, p]`` is behaviour b's activity in its own state M_b(p).
    """
    activity = np.asarray(activity)
    n, kinds = activity.shape[:2]
    mask = np.zeros((n, lifting.N_PERCEPTS), dtype=np.int64)
    for b in range(kinds):
        mask |= activity[:, b, lifting.STATE_OF_PERCEPT[b]].astype(np.int64) << b
    return mask
