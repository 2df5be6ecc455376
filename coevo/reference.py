"""A plain, scalar implementation of a trial's lifetime, written the way one first writes it from
the paper: Python loops, lists and ``math``, tilt in degrees, every behaviour's perception computed
literally from Table 4, every equation as printed.

It shares nothing with the kernel in :mod:`coevo.lifetime` but the input draws and the order of
the 120 structures (``itertools.permutations``), so it serves as the tests' oracle (both must return
identical per-episode rewards on the same draws) and as the benchmark's baseline.
"""

from __future__ import annotations

import math
from itertools import permutations

import numpy as np

STRUCTURES = list(permutations(range(5)))  # the same order as coevo.agent.structure.PERMS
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


def state_of(b: int, v: int, z: float, rank: int, tilted: bool, z_goal: float) -> int:
    """Behaviour b's own state (Table 4)."""
    if b == PUSH_MORE:
        return 0
    if b == DONT_GO_FAST:
        return 0 if v <= 0 else min(v, 5)
    if b == STOP:
        return 0 if z < z_goal else 1
    return 2 * rank + (1 if tilted else 0)  # HurryUp and SlowDown see rank and tilt


def act(b: int, v: int, dv: int, v_max: int) -> int:
    """Behaviour b's action on the velocity (Table 4)."""
    if b == PUSH_MORE:
        return v + dv
    if b == DONT_GO_FAST:
        return min(v, v_max)
    if b == STOP:
        return 0
    if b == HURRY_UP:
        return min(v + dv, v_max)
    return max(v - dv, 0)


def reward(k: int, tau_prev: float, tau: float, z: float, v: int, sim) -> float:
    """Eq (20): r = r21 + r22 + r23 + r24 + r25 for one robot at step k >= 1."""
    r21 = 1.0 if tau - tau_prev < -0.5 else -0.1
    r22 = 1.0 / math.sqrt(k) if tau < sim.tau0 else -0.1 * math.sqrt(k)
    r23 = 1.0 if abs(z - sim.z_goal) < 0.5 else -0.1
    r24 = -1.0 if z > sim.z_goal + 0.2 else 0.0
    r25 = -0.1 if v > sim.v_max else 0.0
    return r21 + r22 + r23 + r24 + r25


def structure_value(V: list[list[float]], structure) -> float:
    """Eq (8): the sum over layers of V[layer][behaviour in that layer]."""
    total = 0.0
    for layer, b in enumerate(structure):
        total += V[layer][b]
    return total


def choose(V, candidates, tie_u, eps_u, eps_pick, epsilon, exact) -> int:
    """Index (into STRUCTURES) of the structure for the next episode."""
    if eps_u < epsilon:
        return int(eps_pick)
    if exact:
        values = [structure_value(V, s) for s in STRUCTURES]
        best = max(values)
        ties = [p for p, value in enumerate(values) if value == best]
        return ties[min(int(tie_u * len(ties)), len(ties) - 1)]
    best_p = int(candidates[0])
    best_value = structure_value(V, STRUCTURES[best_p])
    for p in candidates[1:]:
        value = structure_value(V, STRUCTURES[int(p)])
        if value > best_value:
            best_p, best_value = int(p), value
    return best_p


def lifetime(
    activity, z0, cand, tie_u, eps_u, eps_pick, *, learn, fixed, epsilon, exact, alpha, sim
):
    """One trial. ``activity[b][s]`` is 1 where behaviour b acts in its state s. Returns the
    per-episode mean team reward, the structure of each robot in each episode, and the final V."""
    episodes, robots = len(z0), len(z0[0])
    V = [[[0.0] * 5 for _ in range(5)] for _ in range(robots)]
    episode_rewards, structures = [], []
    for e in range(episodes):
        if learn:
            chosen = [
                choose(V[i], cand[e][i], tie_u[e][i], eps_u[e][i], eps_pick[e][i], epsilon, exact)
                for i in range(robots)
            ]
        else:
            chosen = [int(f) for f in fixed]
        structures.append(chosen)
        T = [STRUCTURES[p] for p in chosen]
        z = [float(x) for x in z0[e]]
        v = [0] * robots
        tau = tilt_degrees(z, sim.side)
        total = 0.0
        for k in range(1, sim.steps + 1):
            tilted = tau > sim.tau0
            ranks = [rank_of(z, i) for i in range(robots)]
            controlling = []
            for i in range(robots):
                ctrl = -1
                for layer, b in enumerate(T[i]):
                    s = state_of(b, v[i], z[i], ranks[i], tilted, sim.z_goal)
                    if activity[b][s]:
                        ctrl = layer
                        v[i] = act(b, v[i], sim.dv, sim.v_max)
                        break
                controlling.append(ctrl)
            z = [z[i] + v[i] * sim.dt for i in range(robots)]
            tau_prev, tau = tau, tilt_degrees(z, sim.side)
            team = 0.0
            for i in range(robots):
                r = reward(k, tau_prev, tau, z[i], v[i], sim)
                team += r
                if learn:
                    a = alpha[e]
                    for layer, b in enumerate(T[i]):
                        hit = 1.0 if layer == controlling[i] else 0.0
                        V[i][layer][b] = (1 - a) * V[i][layer][b] + a * r * hit
            total += team / robots
        episode_rewards.append(total / sim.steps)
    return episode_rewards, structures, V


def evaluate(activity, draws, sim, alpha, *, learn, fixed=0, epsilon=0.0, exact=False):
    """Every trial of a batch, one after the other: the same contract as ``lifetime.evaluate`` but
    taking per-behaviour activity tables ``(T, 5, states)`` instead of percept masks."""
    from coevo.lifetime import Lifetimes

    T, E, R = draws.z0.shape
    fixed = np.broadcast_to(np.asarray(fixed), (R,)).tolist()
    out = Lifetimes(np.zeros((T, E)), np.zeros((T, E, R), np.int64), np.zeros((T, R, 5, 5)))
    for t in range(T):
        rewards, structures, V = lifetime(
            np.asarray(activity[t]).tolist(),
            draws.z0[t].tolist(),
            draws.candidates[t].tolist(),
            draws.tie_u[t].tolist(),
            draws.eps_u[t].tolist(),
            draws.eps_pick[t].tolist(),
            learn=learn,
            fixed=fixed,
            epsilon=epsilon,
            exact=exact,
            alpha=list(alpha),
            sim=sim,
        )
        out.episode_reward[t] = rewards
        out.structures[t] = structures
        out.values[t] = V
    return out
