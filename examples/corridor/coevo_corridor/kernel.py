"""The corridor's kernel: its numba functions (a block of B trials at once, arrays (robots, B))
and its random starts."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from coevo_corridor import BACK, BEHIND, DASH, FAR_AHEAD, FORWARD, HERE, ONE_AHEAD, ROBOTS

TRACE = ("x", "goal")  # what record writes, per robot


class Params(NamedTuple):
    """The numbers the numba functions take (``p``), filled from simulator.* by name."""

    length: int


def draw_world(rng: np.random.Generator, trials: int, episodes: int, p) -> tuple:
    """Each episode's goal cell (T, E) and the robots' start cells (T, E, robots)."""
    goal = rng.integers(0, p.length, size=(trials, episodes))
    start = rng.integers(0, p.length, size=(trials, episodes, ROBOTS))
    return goal, start


@njit(cache=True)
def new_state(block):
    return np.empty((ROBOTS, block), np.int64), np.empty(block, np.int64)  # x, goal


@njit(cache=True)
def reset(state, world, t0, e, p):
    x, goal = state
    goals, start = world
    for b in range(goal.shape[0]):
        goal[b] = goals[t0 + b, e]
        for i in range(ROBOTS):
            x[i, b] = start[t0 + b, e, i]


@njit(cache=True)
def perceive(state, world, t0, e, p, out):
    x, goal = state
    for b in range(goal.shape[0]):
        for i in range(ROBOTS):
            d = goal[b] - x[i, b]
            out[i, b] = (
                BEHIND if d < 0 else (HERE if d == 0 else (ONE_AHEAD if d == 1 else FAR_AHEAD))
            )


@njit(cache=True)
def step(state, world, t0, e, k, p, behaviour, reward):
    x, goal = state
    for b in range(goal.shape[0]):
        for i in range(ROBOTS):
            act = behaviour[i, b]  # -1: no layer acts
            if act == DASH:
                x[i, b] = min(x[i, b] + 2, p.length - 1)
            elif act == FORWARD:
                x[i, b] = min(x[i, b] + 1, p.length - 1)
            elif act == BACK:
                x[i, b] = max(x[i, b] - 1, 0)
            d = abs(goal[b] - x[i, b])
            reward[i, b] = 1.0 if d == 0 else -d / p.length


@njit(cache=True)
def record(state, b, out):
    x, goal = state
    for i in range(ROBOTS):
        out[i, 0] = x[i, b]
        out[i, 1] = goal[b]
