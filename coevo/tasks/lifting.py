"""The paper's task: three robots lift a bulky object to a goal height, keeping it level
(Section IV, Tables 2-5), with no communication.

Robots hold the object at the corners of an equilateral triangle of side ``s`` in the horizontal
plane: robot 0 at (0, 0), robot 1 at (s, 0), robot 2 at (s/2, s*sqrt(3)/2). Robot i has height
``z_i`` and integer velocity ``v_i``. At step k = 1..S every robot perceives the state after step
k-1, its controlling behaviour sets ``v_i(k)``, then ``z_i(k) = z_i(k-1) + v_i(k) * dt``.

Perception is one *percept* index per robot, from which each behaviour's own state (its map M_i of
eq 1, Table 4) is read:

    percept = ((bucket(v) * 2 + [z >= z_goal]) * 3 + rank) * 2 + [tau > tau0]     (72 values)

with ``bucket(v)`` = 0 for v <= 0, v for 1..4, 5 for v >= 5 and ``rank`` 0 (lowest) .. 2 (highest),
ties broken by robot index.

The kernel compares tilts through their tangent, the slope ``g = |grad z| = tan(tau)`` of the
contact plane: tau > tau0 iff g > tan(tau0), and tau(k) - tau(k-1) < -d iff g(k-1) > tan(d) and
g(k) < tan(atan(g(k-1)) - d) = (g(k-1) - tan d) / (1 + g(k-1) tan d). That is exact in real
arithmetic and spares an ``atan`` per step; :mod:`coevo.reference` works in degrees, literally, and
the tests check both give the same rewards.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

N_ROBOTS = 3
BEHAVIOURS = ("PushMore", "DontGoFast", "Stop", "HurryUp", "SlowDown")
PUSH_MORE, DONT_GO_FAST, STOP, HURRY_UP, SLOW_DOWN = range(5)
N_STATES = (1, 6, 2, 6, 6)  # states of each behaviour's perception (Table 4)
MAX_STATES = 6
N_PERCEPTS = 72
TILT_DROP = 0.5  # degrees: reward (21) pays for a tilt drop larger than this in one step
_SQRT3 = math.sqrt(3.0)
_DEG = 180.0 / math.pi


@dataclass(frozen=True)
class LiftingParams:
    """The task's constants (Table 5) in the form the kernels take."""

    side: float = 1.0
    dt: float = 0.005
    z_goal: float = 3.0
    z_low: float = 2.0
    z_high: float = 3.0
    v_max: int = 5
    dv: int = 1
    tau0: float = 5.0
    steps: int = 100

    @classmethod
    def from_config(cls, sim) -> LiftingParams:
        return cls(
            side=float(sim.side),
            dt=float(sim.dt),
            z_goal=float(sim.z_goal),
            z_low=float(sim.z_init[0]),
            z_high=float(sim.z_init[1]),
            v_max=int(sim.v_max),
            dv=int(sim.dv),
            tau0=float(sim.tau0),
            steps=int(sim.steps),
        )

    @property
    def tan_tau0(self) -> float:
        return math.tan(self.tau0 / _DEG)

    @property
    def tan_drop(self) -> float:
        return math.tan(TILT_DROP / _DEG)


def initial_heights(rng: np.random.Generator, shape: tuple[int, ...], low: float, high: float):
    """z_i(0) ~ U(low, high) (Table 5), shape ``(..., robots)``."""
    return rng.uniform(low, high, size=shape)


def tilt_deg(z: np.ndarray, side: float) -> np.ndarray:
    """Tilt tau in degrees of the plane through the contact points, ``z`` of shape (..., 3)."""
    z = np.asarray(z, dtype=np.float64)
    gx = (z[..., 1] - z[..., 0]) / side
    gy = (2.0 * z[..., 2] - z[..., 0] - z[..., 1]) / (side * _SQRT3)
    return np.degrees(np.arctan(np.hypot(gx, gy)))


@njit(cache=True)
def tilt_slope(z0: float, z1: float, z2: float, side: float) -> float:
    """tan(tau) = |grad z| of the plane z = z0 + gx*x + gy*y through the three contact points."""
    gx = (z1 - z0) / side
    gy = (2.0 * z2 - z0 - z1) / (side * _SQRT3)
    return math.sqrt(gx * gx + gy * gy)


@njit(cache=True)
def ranks(z0: float, z1: float, z2: float):
    """Rank of each robot among the heights, 0 lowest .. 2 highest, ties broken by robot index."""
    c01 = 1 if z0 <= z1 else 0
    c02 = 1 if z0 <= z2 else 0
    c12 = 1 if z1 <= z2 else 0
    return 2 - c01 - c02, c01 + 1 - c12, c02 + c12


@njit(cache=True)
def percept(v: int, z: float, rank: int, tilted: int, z_goal: float) -> int:
    """A robot's percept index (module docstring) from its velocity, height, rank and tilt flag."""
    bucket = 0 if v <= 0 else (5 if v >= 5 else v)
    at_goal = 1 if z >= z_goal else 0
    return ((bucket * 2 + at_goal) * 3 + rank) * 2 + tilted


def decode_percept(p: int) -> tuple[int, int, int, int]:
    """(bucket, at_goal, rank, tilted) of a percept index."""
    tilted, p = p % 2, p // 2
    rank, p = p % 3, p // 3
    at_goal, bucket = p % 2, p // 2
    return bucket, at_goal, rank, tilted


def behaviour_state(b: int, p: int) -> int:
    """The state of behaviour ``b`` at percept ``p``: its perception map M_b (Table 4)."""
    bucket, at_goal, rank, tilted = decode_percept(p)
    if b == PUSH_MORE:
        return 0
    if b == DONT_GO_FAST:
        return bucket
    if b == STOP:
        return at_goal
    return 2 * rank + tilted  # HurryUp, SlowDown


STATE_OF_PERCEPT = np.array(
    [[behaviour_state(b, p) for p in range(N_PERCEPTS)] for b in range(5)], dtype=np.int64
)


@njit(cache=True)
def apply_action(b: int, v: int, dv: int, v_max: int) -> int:
    """The velocity after behaviour ``b`` acts (Table 4; No-Action is handled by the caller)."""
    if b == PUSH_MORE:
        return v + dv  # no cap
    if b == DONT_GO_FAST:
        return v if v < v_max else v_max
    if b == STOP:
        return 0
    if b == HURRY_UP:
        return v + dv if v + dv < v_max else v_max
    return v - dv if v - dv > 0 else 0  # SLOW_DOWN


@njit(cache=True)
def shared_reward(g_prev: float, g_now: float, k: int, tan_tau0: float, tan_drop: float) -> float:
    """The team terms (21) + (22) at step k >= 1, from the slopes tan(tau(k-1)), tan(tau(k))."""
    drop = g_prev > tan_drop and g_now < (g_prev - tan_drop) / (1.0 + g_prev * tan_drop)
    r21 = 1.0 if drop else -0.1
    r22 = 1.0 / math.sqrt(k) if g_now < tan_tau0 else -0.1 * math.sqrt(k)
    return r21 + r22


@njit(cache=True)
def robot_reward(shared: float, z: float, v: int, z_goal: float, v_max: int) -> float:
    """Reward (20) of one robot: the team terms plus its own (23), (24), (25)."""
    r23 = 1.0 if abs(z - z_goal) < 0.5 else -0.1
    r24 = -1.0 if z > z_goal + 0.2 else 0.0
    r25 = -0.1 if v > v_max else 0.0
    return shared + r23 + r24 + r25


def hand_activity() -> np.ndarray:
    """The hand-designed behaviours of Table 2 as activity tables, shape (5, MAX_STATES), 0/1.

    PushMore acts always; DontGoFast only for v >= 5; Stop only at z >= z_goal; HurryUp only when
    lowest and tilted; SlowDown only when highest and tilted.
    """
    act = np.zeros((5, MAX_STATES), dtype=np.uint8)
    act[PUSH_MORE, 0] = 1
    act[DONT_GO_FAST, 5] = 1
    act[STOP, 1] = 1
    act[HURRY_UP, 2 * 0 + 1] = 1
    act[SLOW_DOWN, 2 * 2 + 1] = 1
    return act
