"""The corridor's numba functions: a block of B trials at once, arrays (robots, B)."""

from __future__ import annotations

import numpy as np
from numba import njit

FORWARD, BACK, HOLD = range(3)
R = 2  # robots


@njit(cache=True)
def new_state(block):
    return np.empty((R, block), np.int64), np.empty(block, np.int64)  # x, goal


@njit(cache=True)
def reset(state, world, t0, e, p):
    x, goal = state
    goals, start = world
    for b in range(goal.shape[0]):
        goal[b] = goals[t0 + b, e]
        for i in range(R):
            x[i, b] = start[t0 + b, e, i]


@njit(cache=True)
def perceive(state, world, t0, e, p, out):
    x, goal = state
    for b in range(goal.shape[0]):
        for i in range(R):
            out[i, b] = 0 if goal[b] < x[i, b] else (1 if goal[b] == x[i, b] else 2)


@njit(cache=True)
def step(state, world, t0, e, k, p, behaviour, reward):
    x, goal = state
    for b in range(goal.shape[0]):
        for i in range(R):
            beh = behaviour[i, b]  # -1: no layer acts
            if beh == FORWARD:
                x[i, b] = min(x[i, b] + 1, p.length - 1)
            elif beh == BACK:
                x[i, b] = max(x[i, b] - 1, 0)
            d = abs(goal[b] - x[i, b])
            reward[i, b] = 1.0 if d == 0 else -d / p.length


@njit(cache=True)
def record(state, b, out):
    x, goal = state
    for i in range(R):
        out[i, 0] = x[i, b]
        out[i, 1] = goal[b]
