"""The navigation task's numba functions (the kernel half of [`coevo.tasks.navigation`][]) on a
block of trials, batch-last: the state is ``(x, y, heading, distance)``, each (3, B) int64;
``world`` is ``(grid, goal, start)`` of [`draw_world`][]."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from coevo.tasks.navigation import (
    AHEAD,
    AVOID_OBSTACLE,
    BEHIND,
    GO_FORWARD,
    LEFT,
    RIGHT,
    ROBOTS,
    SEEK_GOAL,
    NavigationConf,
)

R = ROBOTS
TRACE = ("x", "y", "heading", "distance")  # what record writes, per robot
WORLD = ("grid", "goal", "start")  # the arrays draw_world returns, by name


class Params(NamedTuple):
    """The rewards the numba functions take (``p``), filled from simulator.* by name."""

    progress: float
    goal: float
    time: float
    bump: float


def draw_world(rng: np.random.Generator, trials: int, episodes: int, p: NavigationConf) -> tuple:
    """Every episode's layout, from uniform draws: ``grid`` (T, E, size+2, size+2) uint8, 1 for a
    wall or obstacle, indexed [y, x]; ``goal`` (T, E, 2) as (x, y); ``start`` (T, E, 3, 3) as
    (x, y, heading) of each robot."""
    n = trials * episodes
    segments = rng.random((n, p.obstacles, 4))
    goal_u = rng.random(n)
    start_u = rng.random((n, ROBOTS, 2))
    grid, goal, start = build_layouts(
        segments, goal_u, start_u, int(p.size), int(p.max_length), int(p.min_distance)
    )
    size = p.size + 2
    return (
        grid.reshape(trials, episodes, size, size),
        goal.reshape(trials, episodes, 2),
        start.reshape(trials, episodes, ROBOTS, 3),
    )


def trajectory(columns: dict[str, np.ndarray], p: NavigationConf) -> dict[str, np.ndarray]:
    """The replayed episode's table: integer cells and headings, and whether each robot is at the
    goal (after the distance)."""
    out = {}
    for name, values in columns.items():
        if name in TRACE:
            values = values.astype(np.int64)
        out[name] = values
        if name == "distance":
            out["at_goal"] = values == 0
    return out


@njit(cache=True, inline="always")
def unit(heading: int):
    """The (x, y) step of a heading (0 north, 1 east, 2 south, 3 west), as arithmetic."""
    dx = (1 if heading == 1 else 0) - (1 if heading == 3 else 0)
    return dx, (1 if heading == 0 else 0) - (1 if heading == 2 else 0)


@njit(cache=True, inline="always")
def goal_direction(ox: int, oy: int, heading: int) -> int:
    """Where the goal, at offset (ox, oy), lies in the robot's frame (docs/tasks/navigation.md §2;
    the left of heading (dx, dy) is (-dy, dx))."""
    dx, dy = unit(heading)
    forward = ox * dx + oy * dy
    left = oy * dx - ox * dy
    side = left if left >= 0 else -left
    direction = LEFT if left > 0 else RIGHT
    direction = BEHIND if -forward >= side else direction
    return AHEAD if forward >= side else direction


@njit(cache=True)
def new_state(block: int):
    x = np.empty((R, block), np.int64)
    return x, x.copy(), x.copy(), x.copy()


@njit(cache=True)
def reset(state, world, t0, e, p) -> None:
    """Episode ``e`` starts every robot at its drawn cell and heading."""
    x, y, heading, distance = state
    _, goal, start = world
    for b in range(x.shape[1]):
        t = t0 + b
        for i in range(R):
            x[i, b] = start[t, e, i, 0]
            y[i, b] = start[t, e, i, 1]
            heading[i, b] = start[t, e, i, 2]
            distance[i, b] = abs(goal[t, e, 0] - x[i, b]) + abs(goal[t, e, 1] - y[i, b])


@njit(cache=True)
def perceive(state, world, t0, e, p, out) -> None:
    """Each robot's joint percept (docs/tasks/navigation.md §2) after the last step."""
    x, y, heading, distance = state
    grid, goal, _ = world
    for b in range(x.shape[1]):
        t = t0 + b
        for i in range(R):
            h, xi, yi = heading[i, b], x[i, b], y[i, b]
            dx, dy = unit(h)
            ahead = grid[t, e, yi + dy, xi + dx]
            left = grid[t, e, yi + dx, xi - dy]  # the left of (dx, dy) is (-dy, dx)
            right = grid[t, e, yi - dx, xi + dy]
            at_goal = 1 if distance[i, b] == 0 else 0
            direction = goal_direction(goal[t, e, 0] - xi, goal[t, e, 1] - yi, h)
            out[i, b] = (((at_goal * 4 + direction) * 2 + ahead) * 2 + left) * 2 + right


@njit(cache=True)
def step(state, world, t0, e, k, p, behaviour, reward) -> None:
    """Every robot executes its controlling behaviour's action and gets its reward
    (docs/tasks/navigation.md §3-4); selects, not branches: who controls is unpredictable."""
    x, y, heading, distance = state
    grid, goal, _ = world
    for b in range(x.shape[1]):
        t = t0 + b
        gx, gy = goal[t, e, 0], goal[t, e, 1]
        for i in range(R):
            beh, h, xi, yi = behaviour[i, b], heading[i, b], x[i, b], y[i, b]
            dx, dy = unit(h)
            forward = beh == GO_FORWARD
            blocked = grid[t, e, yi + dy, xi + dx] != 0
            move = 1 if forward and not blocked else 0
            xi, yi = xi + dx * move, yi + dy * move
            direction = goal_direction(gx - x[i, b], gy - y[i, b], h)
            seek = beh == SEEK_GOAL
            right = (beh == AVOID_OBSTACLE) or (seek and direction >= RIGHT)  # RIGHT, BEHIND
            left = seek and direction == LEFT
            heading[i, b] = (h + (1 if right else 0) + (3 if left else 0)) % 4
            x[i, b], y[i, b] = xi, yi
            d = abs(gx - xi) + abs(gy - yi)
            r = p.progress * (distance[i, b] - d) + (p.goal if d == 0 else -p.time)
            reward[i, b] = r - p.bump if forward and blocked else r
            distance[i, b] = d


@njit(cache=True)
def step_terms(state, world, t0, e, k, p, behaviour, reward, terms) -> None:
    """[`step`][], and every robot's terms of its reward into ``terms`` (3, 3, B): progress,
    goal (or time), bump, in the order of ``Task.reward_terms`` (docs/method.md §10)."""
    x, y, heading, distance = state
    grid = world[0]
    before = distance.copy()
    for b in range(x.shape[1]):  # a bump: GoForward into a blocked cell, before the step
        t = t0 + b
        for i in range(R):
            dx, dy = unit(heading[i, b])
            blocked = grid[t, e, y[i, b] + dy, x[i, b] + dx] != 0
            terms[2, i, b] = -p.bump if behaviour[i, b] == GO_FORWARD and blocked else 0.0
    step(state, world, t0, e, k, p, behaviour, reward)
    for b in range(x.shape[1]):
        for i in range(R):
            d = distance[i, b]
            terms[0, i, b] = p.progress * (before[i, b] - d)
            terms[1, i, b] = p.goal if d == 0 else -p.time


@njit(cache=True)
def record(state, b, out) -> None:
    """Trial ``b``'s trace values (x, y, heading, distance) of every robot, ``out`` (3, 4)."""
    for i in range(R):
        for c, values in enumerate(state):
            out[i, c] = values[i, b]


@njit(cache=True)
def build_layouts(segments, goal_u, start_u, size, max_length, min_distance):
    """Layouts from uniform draws (docs/tasks/navigation.md §1): ``segments`` (n, S, 4) as (x, y,
    length, orientation), ``goal_u`` (n,), ``start_u`` (n, R, 2) each robot's start and heading;
    the arrays of [`draw_world`][] with a leading n."""
    n = segments.shape[0]
    g = size + 2
    grid = np.zeros((n, g, g), np.uint8)
    goal = np.empty((n, 2), np.int64)
    start = np.empty((n, R, 3), np.int64)
    cells = np.empty((size * size, 2), np.int64)
    distance = np.empty(size * size, np.int64)
    for j in range(n):
        grid[j] = 1  # the border wall around free cells
        grid[j, 1:-1, 1:-1] = 0
        for s in range(segments.shape[1]):
            u = segments[j, s]
            length = min(1 + int(u[2] * max_length), max_length)
            dx, dy = (1, 0) if u[3] < 0.5 else (0, 1)
            span_x = size - 2 - dx * (length - 1)  # x0 in [2, 1 + span_x]: its ring is inside
            span_y = size - 2 - dy * (length - 1)
            if span_x < 1 or span_y < 1:
                continue
            x0 = 2 + min(int(u[0] * span_x), span_x - 1)
            y0 = 2 + min(int(u[1] * span_y), span_y - 1)
            x1, y1 = x0 + dx * (length - 1), y0 + dy * (length - 1)
            if not grid[j, y0 - 1 : y1 + 2, x0 - 1 : x1 + 2].any():  # clear, its ring included
                grid[j, y0 : y1 + 1, x0 : x1 + 1] = 1
        free = 0
        for yy in range(1, size + 1):
            for xx in range(1, size + 1):
                if not grid[j, yy, xx]:
                    cells[free, 0], cells[free, 1] = xx, yy
                    free += 1
        pick = min(int(goal_u[j] * free), free - 1)
        gx, gy = cells[pick, 0], cells[pick, 1]
        goal[j, 0], goal[j, 1] = gx, gy
        for c in range(free):
            distance[c] = abs(cells[c, 0] - gx) + abs(cells[c, 1] - gy)
        need = min(min_distance, distance[:free].max())
        eligible = 0
        for c in range(free):  # the cells far enough from the goal, in order
            if distance[c] >= need:
                cells[eligible] = cells[c]
                eligible += 1
        for i in range(R):
            c = min(int(start_u[j, i, 0] * eligible), eligible - 1)
            start[j, i, 0], start[j, i, 1] = cells[c, 0], cells[c, 1]
            start[j, i, 2] = min(int(start_u[j, i, 1] * 4), 3)
    return grid, goal, start
