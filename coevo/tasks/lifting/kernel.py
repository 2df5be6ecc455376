"""The lifting task's numba functions (the kernel half of [`coevo.tasks.lifting`][]) on a block of
trials, batch-last: heights ``z`` (3, B), integer velocities ``v`` (3, B), slope ``g = tan(tau)``
(B,). How and why they are written so: docs/performance.md."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from coevo.crmath import atan_degrees, tan_degrees
from coevo.tasks.lifting import (
    DONT_GO_FAST,
    HURRY_UP,
    PUSH_MORE,
    ROBOTS,
    SLOW_DOWN,
    STOP,
    LiftingConf,
)

_SQRT3 = math.sqrt(3.0)
R = ROBOTS
TILT_DROP = 0.5  # degrees: reward (21) pays for a tilt drop larger than this in one step
TRACE = ("z", "v", "slope")  # what record writes, per robot
WORLD = ("z0",)  # the arrays draw_world returns, by name (the champion's replay)
BLOCK = 128  # measured: a paper-size generation (100 trials) in one block is the fastest


class KernelParams(NamedTuple):
    """What the kernel functions take: the constants, with tilts as slopes ``tan(tau)``."""

    side: float
    dt: float
    z_goal: float
    v_max: int
    dv: int
    tan_tau0: float  # tan(tau0)
    tan_drop: float  # tan(0.5 degrees)
    inv_side: float  # 1 / side
    side_pow2: bool  # side is a power of two: x / side == x * inv_side exactly


def params(p: LiftingConf) -> KernelParams:
    return KernelParams(
        float(p.side),
        float(p.dt),
        float(p.z_goal),
        int(p.v_max),
        int(p.dv),
        tan_degrees(p.tau0),
        tan_degrees(TILT_DROP),
        1.0 / float(p.side),
        math.frexp(float(p.side))[0] == 0.5,
    )


def draw_world(rng: np.random.Generator, trials: int, episodes: int, p: LiftingConf) -> tuple:
    """Initial heights z_i(0) ~ U(low, high) (Table 5) of every episode: ``((T, E, 3),)``."""
    return (rng.uniform(p.z_init[0], p.z_init[1], size=(trials, episodes, ROBOTS)),)


def trajectory(columns: dict[str, np.ndarray], p: LiftingConf) -> dict[str, np.ndarray]:
    """The replayed episode's table: heights, integer velocities and the tilt in degrees (in the
    slope's place), correctly rounded ([`coevo.crmath`][])."""
    out = {}
    for name, values in columns.items():
        if name == "slope":
            out["tilt"] = np.array([atan_degrees(g) for g in values.tolist()])
        else:
            out[name] = values.astype(np.int64) if name == "v" else values
    return out


@njit(cache=True, inline="always", error_model="numpy")
def tilt_slope(z0: float, z1: float, z2: float, p, pow2: bool) -> float:
    """tan(tau) = |grad z| of the plane z = z0 + gx*x + gy*y through the three contact points,
    multiplying by the exact ``1 / side`` when ``pow2`` (side a power of two; a constant where it
    is called in a loop, so that each loop keeps one of the two)."""
    gx = (z1 - z0) * p.inv_side if pow2 else (z1 - z0) / p.side
    gy = (2.0 * z2 - z0 - z1) / (p.side * _SQRT3)
    return math.sqrt(gx * gx + gy * gy)


@njit(cache=True, inline="always", error_model="numpy")
def apply_action(b: int, v: int, dv: int, v_max: int) -> int:
    """The velocity after behaviour ``b`` acts (Table 4; -1, none: unchanged), as selects so that
    it vectorises."""
    up = v + dv
    down = v - dv
    out = v
    out = up if b == PUSH_MORE else out  # no cap
    out = (v if v < v_max else v_max) if b == DONT_GO_FAST else out
    out = 0 if b == STOP else out
    out = (up if up < v_max else v_max) if b == HURRY_UP else out
    out = (down if down > 0 else 0) if b == SLOW_DOWN else out
    return out


@njit(cache=True, inline="always", error_model="numpy")
def ranks(z0: float, z1: float, z2: float):
    """Rank of each robot among the heights, 0 lowest .. 2 highest, ties broken by robot index."""
    c01 = 1 if z0 <= z1 else 0
    c02 = 1 if z0 <= z2 else 0
    c12 = 1 if z1 <= z2 else 0
    return 2 - c01 - c02, c01 + 1 - c12, c02 + c12


@njit(cache=True, inline="always", error_model="numpy")
def percept(v: int, z: float, rank: int, tilted: int, z_goal: float, v_max: int) -> int:
    """A robot's joint percept (the formula of [`coevo.tasks.lifting`][])."""
    bucket = 0 if v <= 0 else (v_max if v >= v_max else v)
    at_goal = 1 if z >= z_goal else 0
    return ((bucket * 2 + at_goal) * 3 + rank) * 2 + tilted


@njit(cache=True, inline="always", error_model="numpy")
def team_terms(g_prev: float, g_now: float, k: int, tan_tau0: float, tan_drop: float):
    """The team terms (21), (22) at step k >= 1, from the slopes tan(tau(k-1)), tan(tau(k))."""
    drop = (g_prev > tan_drop) & (g_now < (g_prev - tan_drop) / (1.0 + g_prev * tan_drop))
    r21 = 1.0 if drop else -0.1
    r22 = 1.0 / math.sqrt(k) if g_now < tan_tau0 else -0.1 * math.sqrt(k)
    return r21, r22


@njit(cache=True, inline="always", error_model="numpy")
def shared_reward(g_prev: float, g_now: float, k: int, tan_tau0: float, tan_drop: float) -> float:
    """The team terms (21) + (22)."""
    r21, r22 = team_terms(g_prev, g_now, k, tan_tau0, tan_drop)
    return r21 + r22


@njit(cache=True, inline="always", error_model="numpy")
def robot_terms(z: float, v: int, z_goal: float, v_max: int):
    """A robot's own terms (23), (24), (25)."""
    r23 = 1.0 if abs(z - z_goal) < 0.5 else -0.1
    r24 = -1.0 if z > z_goal + 0.2 else 0.0
    r25 = -0.1 if v > v_max else 0.0
    return r23, r24, r25


@njit(cache=True, inline="always", error_model="numpy")
def robot_reward(shared: float, z: float, v: int, z_goal: float, v_max: int) -> float:
    """Reward (20) of one robot: the team terms plus its own (23), (24), (25)."""
    r23, r24, r25 = robot_terms(z, v, z_goal, v_max)
    return shared + r23 + r24 + r25


@njit(cache=True, error_model="numpy")
def new_state(block: int):
    return np.empty((R, block)), np.empty((R, block), np.int64), np.empty(block)


@njit(cache=True, error_model="numpy")
def reset(state, world, t0, e, p) -> None:
    """Episode ``e`` starts at the drawn heights, at rest (docs/method.md §1.3)."""
    z, v, g = state
    z_init = world[0]
    for b in range(g.shape[0]):
        for i in range(R):
            z[i, b] = z_init[t0 + b, e, i]
            v[i, b] = 0
        g[b] = tilt_slope(z[0, b], z[1, b], z[2, b], p, p.side_pow2)  # tan(tau(0))


@njit(cache=True, inline="always", error_model="numpy")
def perceive(state, world, t0, e, p, out) -> None:
    """Each robot's joint percept, from the state after the previous step (docs/method.md §1.4)."""
    z, v, g = state
    z0, z1, z2, v0, v1, v2 = z[0], z[1], z[2], v[0], v[1], v[2]  # rows: the loop vectorises
    out0, out1, out2 = out[0], out[1], out[2]
    for b in range(g.shape[0]):
        tilted = 1 if g[b] > p.tan_tau0 else 0
        rank0, rank1, rank2 = ranks(z0[b], z1[b], z2[b])
        out0[b] = percept(v0[b], z0[b], rank0, tilted, p.z_goal, p.v_max)
        out1[b] = percept(v1[b], z1[b], rank1, tilted, p.z_goal, p.v_max)
        out2[b] = percept(v2[b], z2[b], rank2, tilted, p.z_goal, p.v_max)


@njit(cache=True, inline="always", error_model="numpy")
def step(state, world, t0, e, k, p, behaviour, reward) -> None:
    """Step k: the controlling behaviours set v(k), z moves by v(k) dt, and each robot gets
    reward (20) = the team terms (21) + (22) and its own (23), (24), (25)."""
    if p.side_pow2:
        _step(state, k, p, behaviour, reward, True)
    else:
        _step(state, k, p, behaviour, reward, False)


@njit(cache=True, inline="always", error_model="numpy")
def _step(state, k, p, behaviour, reward, pow2) -> None:
    z, v, g = state
    for i in range(R):  # each robot's controlling behaviour sets v(k); z moves
        zi, vi, act = z[i], v[i], behaviour[i]
        for b in range(g.shape[0]):
            velocity = apply_action(act[b], vi[b], p.dv, p.v_max)
            vi[b] = velocity
            zi[b] = zi[b] + velocity * p.dt
    z0, z1, z2, v0, v1, v2 = z[0], z[1], z[2], v[0], v[1], v[2]
    r0, r1, r2 = reward[0], reward[1], reward[2]
    for b in range(g.shape[0]):
        g_prev = g[b]
        g[b] = tilt_slope(z0[b], z1[b], z2[b], p, pow2)
        shared = shared_reward(g_prev, g[b], k, p.tan_tau0, p.tan_drop)  # (21) + (22)
        r0[b] = robot_reward(shared, z0[b], v0[b], p.z_goal, p.v_max)
        r1[b] = robot_reward(shared, z1[b], v1[b], p.z_goal, p.v_max)
        r2[b] = robot_reward(shared, z2[b], v2[b], p.z_goal, p.v_max)


@njit(cache=True, error_model="numpy")
def step_terms(state, world, t0, e, k, p, behaviour, reward, terms) -> None:
    """[`step`][], and every robot's terms (21), (22), (23), (24), (25) of reward (20) into
    ``terms`` (5, 3, B), in the order of ``Task.reward_terms`` (docs/method.md §10)."""
    z, v, g = state
    g_prev = g.copy()
    step(state, world, t0, e, k, p, behaviour, reward)
    for b in range(g.shape[0]):
        r21, r22 = team_terms(g_prev[b], g[b], k, p.tan_tau0, p.tan_drop)
        for i in range(R):
            r23, r24, r25 = robot_terms(z[i, b], v[i, b], p.z_goal, p.v_max)
            terms[0, i, b], terms[1, i, b], terms[2, i, b] = r21, r22, r23
            terms[3, i, b], terms[4, i, b] = r24, r25


@njit(cache=True, error_model="numpy")
def record(state, b, out) -> None:
    """Trial ``b``'s trace values (z, v, slope) of every robot, ``out`` (3, 3)."""
    z, v, g = state
    for i in range(R):
        out[i, 0] = z[i, b]
        out[i, 1] = v[i, b]
        out[i, 2] = g[b]
