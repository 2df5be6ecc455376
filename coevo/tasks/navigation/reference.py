"""The navigation task written plainly from docs/tasks/navigation.md, one robot at a time: the
tests' oracle for [`coevo.tasks.navigation.kernel`][], through [`coevo.reference`][]. A state is a
dict: ``grid`` (rows ``[y][x]``), ``goal``, and each robot's ``x``, ``y``, ``heading``,
``distance`` before the step and ``bump``."""

from __future__ import annotations

GO_FORWARD, AVOID_OBSTACLE, SEEK_GOAL, STOP = range(4)
AHEAD, LEFT, RIGHT, BEHIND = range(4)
STEP = {0: (0, 1), 1: (1, 0), 2: (0, -1), 3: (-1, 0)}  # north, east, south, west


def reset(world, t: int, e: int, sim) -> dict:
    grid, goal, start = world
    robots = start[t][e]
    state = {
        "grid": grid[t][e],
        "goal": tuple(goal[t][e]),
        "x": [r[0] for r in robots],
        "y": [r[1] for r in robots],
        "heading": [r[2] for r in robots],
        "bump": [False] * len(robots),
    }
    state["distance"] = [distance(state, i) for i in range(len(robots))]
    return state


def blocked(state: dict, i: int, turn: int) -> int:
    """1 if the cell next to robot i in direction heading + turn (quarter turns) is blocked."""
    dx, dy = STEP[(state["heading"][i] + turn) % 4]
    return state["grid"][state["y"][i] + dy][state["x"][i] + dx]


def direction_of_goal(state: dict, i: int) -> int:
    """AHEAD, LEFT, RIGHT or BEHIND (docs/tasks/navigation.md §2)."""
    ox, oy = state["goal"][0] - state["x"][i], state["goal"][1] - state["y"][i]
    fx, fy = STEP[state["heading"][i]]
    lx, ly = STEP[(state["heading"][i] + 3) % 4]
    forward, left = ox * fx + oy * fy, ox * lx + oy * ly
    if forward >= abs(left):
        return AHEAD
    if -forward >= abs(left):
        return BEHIND
    return LEFT if left > 0 else RIGHT


def behaviour_state(state: dict, i: int, b: int, sim) -> int:
    if b == GO_FORWARD:
        return blocked(state, i, 0)
    if b == AVOID_OBSTACLE:
        return 2 * blocked(state, i, 0) + blocked(state, i, 1)
    if b == SEEK_GOAL:
        direction = direction_of_goal(state, i)
        turn = {AHEAD: 0, LEFT: -1, RIGHT: 1, BEHIND: 1}[direction]
        return 2 * direction + blocked(state, i, turn)
    return 1 if (state["x"][i], state["y"][i]) == state["goal"] else 0  # Stop: at the goal


def act(state: dict, i: int, b: int, sim) -> None:
    if b == GO_FORWARD:
        if blocked(state, i, 0):
            state["bump"][i] = True
        else:
            dx, dy = STEP[state["heading"][i]]
            state["x"][i] += dx
            state["y"][i] += dy
    elif b == AVOID_OBSTACLE:
        state["heading"][i] = (state["heading"][i] + 1) % 4
    elif b == SEEK_GOAL:
        direction = direction_of_goal(state, i)
        if direction == LEFT:
            state["heading"][i] = (state["heading"][i] - 1) % 4
        elif direction in (RIGHT, BEHIND):
            state["heading"][i] = (state["heading"][i] + 1) % 4


def distance(state: dict, i: int) -> int:
    return abs(state["goal"][0] - state["x"][i]) + abs(state["goal"][1] - state["y"][i])


def advance(state: dict, k: int, sim) -> list[float]:
    """Rewards of step k: the acts have moved the robots already; score the move of each."""
    return advance_terms(state, k, sim)[0]


def advance_terms(state: dict, k: int, sim) -> tuple[list[float], list[list[float]]]:
    """[`advance`][], with every robot's terms of its reward: progress, goal (or time), bump
    (docs/tasks/navigation.md §4, docs/method.md §10)."""
    rewards, terms = [], []
    for i in range(len(state["x"])):
        before, now = state["distance"][i], distance(state, i)
        progress = sim.progress * (before - now)
        goal = sim.goal if now == 0 else -sim.time
        r = progress + goal
        rewards.append(r - sim.bump if state["bump"][i] else r)
        terms.append([progress, goal, -sim.bump if state["bump"][i] else 0.0])
        state["distance"][i] = now
        state["bump"][i] = False
    return rewards, terms
