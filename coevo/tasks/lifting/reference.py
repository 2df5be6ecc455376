"""The lifting task written literally from the paper (one trial, Python floats, the tilt in
degrees, Tables 4 and eqs 20-25 as printed), sharing nothing with [`coevo.tasks.lifting.kernel`][]:
the tests' oracle and the benchmark's baseline, through [`coevo.reference`][]. A state is a dict
of heights ``z``, velocities ``v`` and tilt ``tau``."""

from __future__ import annotations

import math

PUSH_MORE, DONT_GO_FAST, STOP, HURRY_UP, SLOW_DOWN = range(5)


def tilt_degrees(z: list[float], side: float) -> float:
    """Angle between the plane through the three contact points and the horizontal."""
    # contact points (0, 0), (s, 0), (s/2, s*sqrt(3)/2); plane z = z0 + gx*x + gy*y
    gx = (z[1] - z[0]) / side
    gy = (2.0 * z[2] - z[0] - z[1]) / (side * math.sqrt(3.0))
    return math.degrees(math.atan(math.sqrt(gx * gx + gy * gy)))


def rank_of(z: list[float], i: int) -> int:
    """0 for the lowest robot .. 2 for the highest; ties broken by robot index."""
    return sum(1 for j in range(len(z)) if (z[j], j) < (z[i], i))


def reset(world, t: int, e: int, sim) -> dict:
    z = [float(x) for x in world[0][t][e]]
    return {"z": z, "v": [0] * len(z), "tau": tilt_degrees(z, sim.side)}


def behaviour_state(state: dict, i: int, b: int, sim) -> int:
    """Behaviour b's own state for robot i (Table 4), from the state after the last step."""
    v, z = state["v"][i], state["z"][i]
    if b == PUSH_MORE:
        return 0
    if b == DONT_GO_FAST:  # buckets <= 0, 1, ..., v_max - 1, >= v_max
        return 0 if v <= 0 else min(v, sim.v_max)
    if b == STOP:
        return 0 if z < sim.z_goal else 1
    tilted = state["tau"] > sim.tau0
    return 2 * rank_of(state["z"], i) + (1 if tilted else 0)  # HurryUp and SlowDown


def act(state: dict, i: int, b: int, sim) -> None:
    """Behaviour b's action on robot i's velocity (Table 4)."""
    v, dv = state["v"][i], sim.dv
    # PushMore, DontGoFast, Stop, HurryUp, SlowDown
    state["v"][i] = (v + dv, min(v, sim.v_max), 0, min(v + dv, sim.v_max), max(v - dv, 0))[b]


def advance(state: dict, k: int, sim) -> list[float]:
    """Move every robot by v dt; the reward (20) of each robot at step k >= 1."""
    return advance_terms(state, k, sim)[0]


def advance_terms(state: dict, k: int, sim) -> tuple[list[float], list[list[float]]]:
    """[`advance`][], with every robot's terms (21)..(25) of its reward (docs/method.md §10)."""
    z = [zi + vi * sim.dt for zi, vi in zip(state["z"], state["v"], strict=True)]
    tau_prev, tau = state["tau"], tilt_degrees(z, sim.side)
    state["z"], state["tau"] = z, tau
    rewards, terms = [], []
    for zi, vi in zip(z, state["v"], strict=True):
        r21 = 1.0 if tau - tau_prev < -0.5 else -0.1
        r22 = 1.0 / math.sqrt(k) if tau < sim.tau0 else -0.1 * math.sqrt(k)
        r23 = 1.0 if abs(zi - sim.z_goal) < 0.5 else -0.1
        r24 = -1.0 if zi > sim.z_goal + 0.2 else 0.0
        r25 = -0.1 if vi > sim.v_max else 0.0
        rewards.append(r21 + r22 + r23 + r24 + r25)
        terms.append([r21, r22, r23, r24, r25])
    return rewards, terms
