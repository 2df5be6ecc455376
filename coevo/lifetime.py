"""The hot path: every trial's whole lifetime (Table 1's inner loop), batched, in numba.

A trial is a team of three robots sharing one behaviour set, living E episodes of S steps; each
robot keeps its own Zero-Order table and picks its own structure at the start of every episode. One
call of :func:`evaluate` runs all trials of a generation, in parallel over trials (numba threads).
All randomness is drawn beforehand (:func:`draw_lifetimes`), so the kernel is a pure function of its
inputs: the same draws give the same numbers whatever the number of threads, and the same numbers as
the plain implementation in :mod:`coevo.reference`.

Array shapes: T trials, E episodes, R = 3 robots, K stochastic-search candidates, S steps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from numba import njit, prange

from coevo.agent.structure import (
    N_LAYERS,
    N_STRUCTURES,
    PERMS,
    choose_structure,
    zero_order_update,
)
from coevo.agent.subsumption import N_MASKS, controller_table
from coevo.tasks.lifting import (
    N_ROBOTS,
    LiftingParams,
    apply_action,
    initial_heights,
    percept,
    ranks,
    robot_reward,
    shared_reward,
    tilt_slope,
)


@dataclass
class Draws:
    """All randomness of a batch of lifetimes, drawn before the kernel runs."""

    z0: np.ndarray  # (T, E, R) initial heights of every episode
    candidates: np.ndarray  # (T, E, R, K) structure indices for the stochastic search
    tie_u: np.ndarray  # (T, E, R) U[0,1) tie-breaks of the exact search
    eps_u: np.ndarray  # (T, E, R) U[0,1) epsilon-greedy draws
    eps_pick: np.ndarray  # (T, E, R) the random structure taken when exploring

    def subset(self, trials) -> Draws:
        return Draws(*(np.ascontiguousarray(a[trials]) for a in vars(self).values()))


@dataclass
class Lifetimes:
    """What the kernel returns for T trials."""

    episode_reward: np.ndarray  # (T, E) mean team reward per step of each episode
    structures: np.ndarray  # (T, E, R) structure (row of PERMS) each robot ran in each episode
    values: np.ndarray  # (T, R, 5, 5) each robot's final Zero-Order table V[layer, behaviour]


def draw_lifetimes(
    rngs: dict[str, np.random.Generator], trials: int, episodes: int, candidates: int, sim
) -> Draws:
    """Draw a batch's randomness, each kind from its own stream (common random numbers: the initial
    heights do not depend on the search settings, nor the candidates on the task)."""
    shape = (trials, episodes, N_ROBOTS)
    return Draws(
        z0=initial_heights(rngs["heights"], shape, sim.z_low, sim.z_high),
        candidates=rngs["search"].integers(0, N_STRUCTURES, (*shape, candidates), dtype=np.int64),
        tie_u=rngs["ties"].random(shape),
        eps_u=rngs["explore"].random(shape),
        eps_pick=rngs["explore"].integers(0, N_STRUCTURES, shape, dtype=np.int64),
    )


@njit(cache=True)
def lifetime(
    mask, z0, cand, tie_u, eps_u, eps_pick, learn, fixed, epsilon, exact, alpha,
    side, dt, z_goal, v_max, dv, tan_tau0, tan_drop, steps,
    ep_reward, structures, V, trace, tz, tv, tctrl, treward, tslope,
):  # fmt: skip
    """One trial's lifetime: E episodes of S steps for the R robots of a team (Table 1, inner loop).

    Inputs: ``mask`` (72,) activity masks of the team's behaviour set, ``z0`` (E, R), ``cand``
    (E, R, K), ``tie_u``/``eps_u``/``eps_pick`` (E, R), ``fixed`` (R,) structures used when not
    learning, ``alpha`` (E,). Outputs, written in place: ``ep_reward`` (E,) mean team reward per
    step, ``structures`` (E, R), ``V`` (R, 5, 5), zero on entry. With ``trace``, every step's z, v,
    controlling layer, reward (E, S+1, R) and slope (E, S+1) are recorded too.

    The loop is written out in one function on purpose: numba does not inline functions that take
    arrays, and a call per step costs more than the step itself.
    """
    E, R = z0.shape
    st = np.empty((R, N_LAYERS), np.int64)
    table = np.empty((R, N_MASKS), np.int64)
    w = np.empty((R, N_LAYERS))  # V[i, l, T_i(l)] during an episode
    z = np.empty(R)
    v = np.empty(R, np.int64)
    ctrl = np.empty(R, np.int64)
    for e in range(E):
        for i in range(R):  # each robot picks its structure for the episode (eq 4, 8)
            if learn:
                p = choose_structure(
                    V[i], cand[e, i], tie_u[e, i], eps_u[e, i], eps_pick[e, i], epsilon, exact
                )
            else:
                p = fixed[i]
            structures[e, i] = p
            st[i, :] = PERMS[p]
            for layer in range(N_LAYERS):  # this episode's pairs (l, T(l)), updated locally
                w[i, layer] = V[i, layer, st[i, layer]]
            controller_table(st[i], table[i])
            z[i] = z0[e, i]
            v[i] = 0
        a = alpha[e]
        g = tilt_slope(z[0], z[1], z[2], side)  # tan(tau(0))
        if trace:
            tslope[e, 0] = g
            for i in range(R):
                tz[e, 0, i], tv[e, 0, i], tctrl[e, 0, i], treward[e, 0, i] = z[i], 0, -1, 0.0
        total = 0.0
        for k in range(1, steps + 1):
            # every robot perceives the state after step k-1 (SPEC 1.4) ...
            tilted = 1 if g > tan_tau0 else 0
            rank = ranks(z[0], z[1], z[2])
            for i in range(R):
                # ... the highest active layer controls (subsumption); none active: v unchanged
                c = table[i, mask[percept(v[i], z[i], rank[i], tilted, z_goal)]]
                if c >= 0:
                    v[i] = apply_action(st[i, c], v[i], dv, v_max)
                ctrl[i] = c
                z[i] = z[i] + v[i] * dt
            g_prev = g
            g = tilt_slope(z[0], z[1], z[2], side)
            shared = shared_reward(g_prev, g, k, tan_tau0, tan_drop)  # (21) + (22)
            team = 0.0
            for i in range(R):
                r = robot_reward(shared, z[i], v[i], z_goal, v_max)  # (20)
                team += r
                if learn:
                    for layer in range(N_LAYERS):  # eq (12), every pair of the structure
                        w[i, layer] = zero_order_update(w[i, layer], a, r, layer == ctrl[i])
                if trace:
                    tz[e, k, i], tv[e, k, i], tctrl[e, k, i], treward[e, k, i] = (
                        z[i],
                        v[i],
                        ctrl[i],
                        r,
                    )
            if trace:
                tslope[e, k] = g
            total += team / R  # the team's reward: mean over robots
        ep_reward[e] = total / steps
        for i in range(R):
            for layer in range(N_LAYERS):
                V[i, layer, st[i, layer]] = w[i, layer]


_NO_TRACE = (
    np.zeros((0, 0, 0)),
    np.zeros((0, 0, 0), np.int64),
    np.zeros((0, 0, 0), np.int64),
    np.zeros((0, 0, 0)),
    np.zeros((0, 0)),
)


@njit(cache=True, parallel=True)
def _evaluate(
    masks, z0, cand, tie_u, eps_u, eps_pick, learn, fixed, epsilon, exact, alpha,
    side, dt, z_goal, v_max, dv, tan_tau0, tan_drop, steps,
    ep_reward, structures, V, tz, tv, tctrl, treward, tslope,
):  # fmt: skip
    for t in prange(masks.shape[0]):
        lifetime(
            masks[t], z0[t], cand[t], tie_u[t], eps_u[t], eps_pick[t], learn, fixed, epsilon,
            exact, alpha, side, dt, z_goal, v_max, dv, tan_tau0, tan_drop, steps,
            ep_reward[t], structures[t], V[t], False, tz, tv, tctrl, treward, tslope,
        )  # fmt: skip


def _sim_args(sim: LiftingParams) -> tuple:
    return (
        float(sim.side), float(sim.dt), float(sim.z_goal), int(sim.v_max), int(sim.dv),
        float(sim.tan_tau0), float(sim.tan_drop), int(sim.steps),
    )  # fmt: skip


def _fixed(fixed, robots: int) -> np.ndarray:
    return np.broadcast_to(np.asarray(fixed, dtype=np.int64), (robots,)).copy()


def evaluate(
    masks: np.ndarray,
    draws: Draws,
    sim: LiftingParams,
    alpha: np.ndarray,
    *,
    learn: bool,
    fixed=0,
    epsilon: float = 0.0,
    exact: bool = False,
) -> Lifetimes:
    """Run every trial's lifetime. ``masks`` (T, 72): one behaviour set a trial; ``fixed``: the
    structure (row of PERMS, or one per robot) used when ``learn`` is False."""
    T, E, R = draws.z0.shape
    out = Lifetimes(
        episode_reward=np.zeros((T, E)),
        structures=np.zeros((T, E, R), dtype=np.int64),
        values=np.zeros((T, R, N_LAYERS, N_LAYERS)),
    )
    _evaluate(
        np.ascontiguousarray(masks, dtype=np.int64), draws.z0, draws.candidates, draws.tie_u,
        draws.eps_u, draws.eps_pick, bool(learn), _fixed(fixed, R), float(epsilon), bool(exact),
        np.ascontiguousarray(alpha, dtype=np.float64), *_sim_args(sim),
        out.episode_reward, out.structures, out.values, *_NO_TRACE,
    )  # fmt: skip
    return out


def replay(mask: np.ndarray, structures, z0: np.ndarray, sim: LiftingParams) -> dict:
    """One episode of a finished agent with frozen structures (no learning), recorded step by step.

    ``mask`` (72,), ``structures`` (R,) rows of PERMS, ``z0`` (R,). Returns arrays over steps
    0..S: ``z``, ``v``, ``ctrl`` (R each; at step k the layer that set v(k), -1 for none),
    ``reward`` (R) and ``slope`` = tan(tau); plus ``episode_reward``.
    """
    S = int(sim.steps)
    R = len(z0)
    z, v = np.zeros((1, S + 1, R)), np.zeros((1, S + 1, R), np.int64)
    ctrl, reward, slope = (
        np.zeros((1, S + 1, R), np.int64),
        np.zeros((1, S + 1, R)),
        np.zeros((1, S + 1)),
    )
    empty = np.zeros((1, R, 0), np.int64)
    ep_reward = np.zeros(1)
    lifetime(
        np.ascontiguousarray(mask, dtype=np.int64), np.asarray(z0, np.float64).reshape(1, R),
        empty, np.zeros((1, R)), np.ones((1, R)), np.zeros((1, R), np.int64), False,
        _fixed(structures, R), 0.0, False, np.zeros(1), *_sim_args(sim),
        ep_reward, np.zeros((1, R), np.int64), np.zeros((R, N_LAYERS, N_LAYERS)), True,
        z, v, ctrl, reward, slope,
    )  # fmt: skip
    return {
        "z": z[0], "v": v[0], "ctrl": ctrl[0], "reward": reward[0], "slope": slope[0],
        "episode_reward": float(ep_reward[0]),
    }  # fmt: skip


def set_threads(n: int | None) -> int:
    """Use ``n`` numba threads (None or 0: all available); returns the number in use."""
    limit = numba.config.NUMBA_NUM_THREADS
    numba.set_num_threads(max(1, min(limit, n or limit)))
    return numba.get_num_threads()
