"""The corridor written plainly, one trial at a time: the oracle the kernel is tested against."""

from __future__ import annotations

FORWARD, BACK, HOLD = range(3)


def reset(world, t, e, sim):
    goals, start = world
    return {"goal": goals[t][e], "x": list(start[t][e])}


def behaviour_state(state, i, b, sim):
    goal, x = state["goal"], state["x"][i]
    condition = {FORWARD: goal > x, BACK: goal < x, HOLD: goal == x}[b]
    return 1 if condition else 0


def act(state, i, b, sim):
    if b == FORWARD:
        state["x"][i] = min(state["x"][i] + 1, sim.length - 1)
    elif b == BACK:
        state["x"][i] = max(state["x"][i] - 1, 0)


def advance(state, k, sim):
    distances = [abs(state["goal"] - x) for x in state["x"]]
    return [1.0 if d == 0 else -d / sim.length for d in distances]
