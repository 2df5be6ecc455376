"""The corridor written plainly, one trial at a time: the oracle its kernel is held against."""

from __future__ import annotations

from coevo_corridor import BACK, DASH, FORWARD, HOLD


def reset(world, t, e, sim):
    goals, start = world
    return {"goal": goals[t][e], "x": list(start[t][e])}


def behaviour_state(state, i, b, sim):
    goal, x = state["goal"], state["x"][i]
    ahead = goal - x
    return {
        DASH: int(ahead >= 2),
        FORWARD: int(ahead >= 1),
        BACK: int(ahead < 0),
        HOLD: int(ahead == 0),
    }[b]


def act(state, i, b, sim):
    if b == DASH:
        state["x"][i] = min(state["x"][i] + 2, sim.length - 1)
    elif b == FORWARD:
        state["x"][i] = min(state["x"][i] + 1, sim.length - 1)
    elif b == BACK:
        state["x"][i] = max(state["x"][i] - 1, 0)


def advance(state, k, sim):
    distances = [abs(state["goal"] - x) for x in state["x"]]
    return [1.0 if d == 0 else -d / sim.length for d in distances]
