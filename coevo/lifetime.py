"""The hot path's Python side: all randomness drawn beforehand ([`draw_lifetimes`][]), then the
task's compiled kernel ([`coevo.kernel`][]) on every trial of a generation ([`evaluate`][]) or one
recorded episode ([`replay`][]); [`prepare`][] compiles it once. Shapes: T trials, E episodes, R
robots, K candidates, n behaviours, P joint percepts, S steps."""

from __future__ import annotations

import contextlib
import importlib
import math
import os
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import NamedTuple

import numpy as np

from coevo.agent.structure import permutations, value_offsets
from coevo.agent.subsumption import controller_codes
from coevo.tasks.contract import Task

MAX_BLOCK = 128  # most trials a kernel block steps together (below it, each task's BLOCK)


@dataclass
class Draws:
    """All randomness of a batch of lifetimes, drawn before the kernel runs."""

    world: tuple[np.ndarray, ...]  # the task's draws, each (T, E, ...)
    candidates: np.ndarray  # (T, E, R, K) structure indices for the stochastic search
    tie_u: np.ndarray  # (T, E, R) U[0,1) tie-breaks of the exact search
    eps_u: np.ndarray  # (T, E, R) U[0,1) epsilon-greedy draws
    eps_pick: np.ndarray  # (T, E, R) the random structure taken when exploring
    # (T, E, S, R, n) U[0,1) exploration draws of learned behaviours (§10), else (T, 0, 0, 0, 0)
    beh_u: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 0, 0, 0)))

    def subset(self, trials) -> Draws:
        """The draws of some trials (an index array or slice), contiguous."""
        world = tuple(np.ascontiguousarray(a[trials]) for a in self.world)
        rest = (np.ascontiguousarray(getattr(self, f.name)[trials]) for f in fields(self)[1:])
        return Draws(world, *rest)


@dataclass
class Lifetimes:
    """What the kernel returns for T trials."""

    episode_reward: np.ndarray  # (T, E) mean team reward per step of each episode
    structures: np.ndarray  # (T, E, R) structure (row of permutations(n)) of each robot
    values: np.ndarray  # (T, R, n, n) each robot's final Zero-Order table V[layer, behaviour]
    credit_sum: np.ndarray  # (T, n) rewards received while each behaviour controlled (window)
    credit_steps: np.ndarray  # (T, n) robot-steps each behaviour controlled (window)
    # (T, R, n, W, 2) learned behaviours' final tables (§10); (T, 1, n, W, 2): a team's shared
    q: np.ndarray | None = None
    # evaluate(record=True): trial 0's first episode, the TRACE values (S+1, R, len(TRACE)), the
    # controlling layer (S+1, R; -1 for none and at step 0) and reward (S+1, R; 0 at step 0)
    trace: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None


class Inputs(NamedTuple):
    """What the kernel reads (every array C-contiguous), beside the task's draws (``world``) and
    constants (``p``): numba's parallel loops take only flat named tuples."""

    masks: np.ndarray  # (T, P) uint8: bit b set where behaviour b is active at the percept
    cand: np.ndarray  # (T, E, R, K) int64 stochastic-search candidates
    tie_u: np.ndarray  # (T, E, R) exact-search tie-breaks
    eps_u: np.ndarray  # (T, E, R) epsilon-greedy draws
    eps_pick: np.ndarray  # (T, E, R) int64 structures taken when exploring
    fixed: np.ndarray  # (T, R) int64 the structures used when not learning
    alpha: np.ndarray  # (E,) the learning rate of each episode
    perms: np.ndarray  # (n!, n) every structure (coevo.agent.structure.permutations)
    offsets: np.ndarray  # (n!, n) where each structure's pairs sit in a flat V
    codes: np.ndarray  # (n!, 2**n) int8 controller of each structure and activity mask
    steps: int  # steps per episode
    learn: bool  # learn the structure (else ``fixed``)
    epsilon: float
    exact: bool  # the exact search (else the stochastic one)
    window: int  # credit is tallied from this episode on
    tally: bool  # tally each behaviour's rewards while it controls
    sop: np.ndarray  # (n, P) int64 each behaviour's own state at each joint percept
    beh_u: np.ndarray  # (T, E, S, R, n) exploration draws of learned behaviours, or empty
    qlearn: bool  # the behaviours are learned in the lifetime (docs/method.md §10): ``out.Q``
    beta: float  # their learning rate (behaviours.alpha)
    beh_epsilon: float  # their exploration rate (behaviours.epsilon)
    q_rule: bool  # behaviours.rule=q_learning (else the bandit): the four below
    gamma: float  # its discount (behaviours.discount)
    own: np.ndarray  # (n, M) each behaviour's own reward as weights of the M reward terms
    applicable: np.ndarray  # (n, W) uint8 where each behaviour applies (may act and learn)


class Outputs(NamedTuple):
    """What the kernel writes (in place)."""

    ep_reward: np.ndarray  # (T, E) mean team reward per step of each episode
    structures: np.ndarray  # (T, E, R) int64
    V: np.ndarray  # (T, R, n, n) the robots' Zero-Order tables (their initial values on entry)
    Q: np.ndarray  # (T, R or 1, n, W, 2) learned behaviours' tables (initial on entry), or (0, ...)
    credit_sum: np.ndarray  # (T, n)
    credit_steps: np.ndarray  # (T, n) int64
    trace: np.ndarray  # (S+1, R, len(TRACE)) the replayed episode (empty when not replaying)
    trace_ctrl: np.ndarray  # (S+1, R) int64 the controlling layer, -1 for none
    trace_reward: np.ndarray  # (S+1, R)


@dataclass(frozen=True)
class QLearning:
    """behaviours.rule=q_learning (docs/method.md §10): the discount, each behaviour's own reward
    as weights of the task's reward terms, and where each behaviour applies."""

    discount: float
    own: np.ndarray  # (n, M) weights of the M terms of Task.reward_terms (M = 1: the reward)
    applicable: np.ndarray  # (n, W) uint8: 1 where the behaviour may act and learn


def q_learning(task: Task, params, discount: float) -> QLearning:
    """The task's own rewards and applicability (``Task.own_reward``, ``Task.applicable``); a task
    without them credits every behaviour with the robot's reward, everywhere (§10)."""
    n, width = task.n, max(task.states(params))
    own = np.ones((n, 1)) if task.own_reward is None else task.own_reward(params)
    applies = np.ones((n, width)) if task.applicable is None else task.applicable(params)
    return QLearning(float(discount), np.array(own, np.float64, order="C"),
                     np.array(applies, np.uint8, order="C"))  # fmt: skip


def learning_rule(task: Task, params, behaviours) -> QLearning | None:
    """The rule of a config's ``behaviours`` (``rule``, ``discount``): None for the bandit."""
    if behaviours.rule != "q_learning":
        return None
    return q_learning(task, params, behaviours.discount)


def kernel_module(task: Task):
    """The task's kernel module (its numba functions, its draws)."""
    return importlib.import_module(task.kernel)


def kernel_params(task: Task, params) -> tuple:
    """The constants the task's numba functions take: its kernel module's ``params(P)``, else its
    ``Params`` named tuple filled from the parameters by field name, else ``()``."""
    module = kernel_module(task)
    if hasattr(module, "params"):
        return module.params(params)
    if hasattr(module, "Params"):
        return module.Params(**{name: getattr(params, name) for name in module.Params._fields})
    return ()


def trace_names(task: Task) -> tuple[str, ...]:
    return tuple(getattr(kernel_module(task), "TRACE", ()))


def draw_lifetimes(
    rngs: dict[str, np.random.Generator], task: Task, params, trials: int, episodes: int,
    candidates: int, *, learn: bool = True, exact: bool | None = None,
    epsilon: float | None = None, behaviour_epsilon: float = 0.0,
) -> Draws:  # fmt: skip
    """A batch's randomness, each kind from its own stream, so skipping the draws a lifetime cannot
    use (zeros instead: all but the task's when not ``learn``, candidates when ``exact``, ties when
    ``exact`` is False, exploration when ``epsilon`` is 0; None: draw it) changes no other number.
    ``behaviour_epsilon`` > 0: learned behaviours' exploration draws (docs/method.md §10)."""
    shape = (trials, episodes, task.robots)
    n_structures = math.factorial(task.n)
    world = kernel_module(task).draw_world(rngs["world"], trials, episodes, params)
    search = learn and exact is not True
    ties = learn and exact is not False
    explore = learn and epsilon != 0.0
    return Draws(
        world=tuple(np.ascontiguousarray(a) for a in world),
        candidates=rngs["search"].integers(0, n_structures, (*shape, candidates), dtype=np.int64)
        if search
        else np.zeros((*shape, 0), np.int64),
        tie_u=rngs["ties"].random(shape) if ties else np.zeros(shape),
        eps_u=rngs["explore"].random(shape) if explore else np.zeros(shape),
        eps_pick=rngs["explore"].integers(0, n_structures, shape, dtype=np.int64)
        if explore
        else np.zeros(shape, np.int64),
        beh_u=rngs["behaviours"].random((*shape[:2], int(params.steps), task.robots, task.n))
        if behaviour_epsilon > 0.0
        else np.zeros((trials, 0, 0, 0, 0)),
    )


def _block(trials: int, limit: int = MAX_BLOCK) -> int:
    """Trials per block: equal blocks, at least one per thread, at most ``limit`` and MAX_BLOCK."""
    import numba

    blocks = max(numba.get_num_threads(), -(-trials // max(1, min(limit, MAX_BLOCK))))
    return max(1, -(-trials // blocks))


def evaluate(
    task: Task,
    params,
    masks: np.ndarray,
    draws: Draws,
    alpha: np.ndarray,
    *,
    learn: bool,
    fixed=0,
    epsilon: float = 0.0,
    exact: bool = False,
    prior: np.ndarray | None = None,
    credit_window: int | None = None,
    block: int | None = None,
    q: np.ndarray | None = None,
    beta: float = 0.0,
    behaviour_epsilon: float = 0.0,
    rule: QLearning | None = None,
    record: bool = False,
) -> Lifetimes:
    """Every trial's lifetime; ``masks`` (T, P) one behaviour set a trial, ``fixed`` the structure
    (rows of ``permutations(n)``: one, one a robot, or (T, R)) when not ``learn``, ``prior`` the
    initial V, ``credit_window`` w: rewards summed over the last w episodes, ``record``: ``trace``
    too. ``block`` and the threads change no number. ``q`` (T, R, n, W, 2), or (T, 1, n, W, 2)
    for a team's shared tables: learned behaviours (§10), not ``masks``, learning at rate ``beta``
    by the bandit or, with ``rule``, by Q-learning (acting only where they apply)."""
    from coevo.kernel import module_for

    T, E, R = draws.tie_u.shape
    n = task.n
    S = int(params.steps) + 1 if record else 0
    trace = (np.zeros((S, R, len(trace_names(task)))), np.zeros((S, R), np.int64), np.zeros((S, R)))
    values = np.zeros((T, R, n, n)) if prior is None else np.array(prior, np.float64, order="C")
    out = Lifetimes(
        episode_reward=np.zeros((T, E)),
        structures=np.zeros((T, E, R), dtype=np.int64),
        values=values,
        credit_sum=np.zeros((T, n)),
        credit_steps=np.zeros((T, n), dtype=np.int64),
        q=None if q is None else np.array(q, np.float64, order="C"),
        trace=trace if record else None,
    )
    sop = task.state_of_percept(params) if q is not None else np.zeros((n, 0))
    if rule is not None and q is None:
        raise ValueError("a learning rule needs the learned behaviours' tables q")
    own = rule.own if rule is not None else np.zeros((n, 0))
    applies = rule.applicable if rule is not None else np.zeros((n, 0), np.uint8)
    fixed = np.array(np.broadcast_to(np.asarray(fixed, np.int64), (T, R)), order="C")  # writable
    inp = Inputs(
        np.ascontiguousarray(masks, dtype=np.uint8), draws.candidates, draws.tie_u, draws.eps_u,
        draws.eps_pick, fixed, np.ascontiguousarray(alpha, np.float64),
        permutations(n), value_offsets(n), controller_codes(n), int(params.steps), bool(learn),
        float(epsilon), bool(exact), E - (credit_window or 0), credit_window is not None,
        np.ascontiguousarray(sop, np.int64), np.ascontiguousarray(draws.beh_u, np.float64),
        q is not None, float(beta), float(behaviour_epsilon), rule is not None,
        0.0 if rule is None else rule.discount, own, applies,
    )  # fmt: skip
    tables = out.q if out.q is not None else np.zeros((0, R, n, 1, 2))
    written = Outputs(out.episode_reward, out.structures, out.values, tables, out.credit_sum,
                      out.credit_steps, *trace)  # fmt: skip
    limit = getattr(kernel_module(task), "BLOCK", 64)
    p = kernel_params(task, params)
    module_for(task).evaluate(block or _block(T, limit), inp, draws.world, p, written)
    return out


def replay(task: Task, params, mask: np.ndarray, structures, world: tuple, q=None,
           rule: QLearning | None = None) -> dict:  # fmt: skip
    """One recorded episode of a finished agent (``mask`` (P,) or frozen tables ``q`` (R, n, W, 2)
    or (1, n, W, 2), acting where they apply with ``rule``; ``structures`` (R,); ``world``: one
    trial's draws, leading shape (1, 1)): ``trace``, ``ctrl``, ``reward`` (those of
    [`Lifetimes`][]'s ``trace``) and ``episode_reward``."""
    shape = (1, 1, task.robots)
    draws = Draws(tuple(np.ascontiguousarray(a) for a in world), np.zeros((*shape, 1), np.int64),
                  np.zeros(shape), np.ones(shape), np.zeros(shape, np.int64))  # fmt: skip
    masks, alpha = np.asarray(mask)[None], np.zeros(1)
    frozen = None if q is None else np.asarray(q)[None]
    kw = dict(learn=False, fixed=structures, q=frozen, rule=rule, record=True)
    life = evaluate(task, params, masks, draws, alpha, **kw)
    trace, ctrl, reward = life.trace  # type: ignore[misc]
    episode_reward = float(life.episode_reward[0, 0])
    return {"trace": trace, "ctrl": ctrl, "reward": reward, "episode_reward": episode_reward}


def set_threads(n: int | None) -> int:
    """Use ``n`` numba threads (None or 0: all available); returns the number in use."""
    import numba

    limit = numba.config.NUMBA_NUM_THREADS  # type: ignore[attr-defined]
    numba.set_num_threads(max(1, min(limit, n or limit)))
    return numba.get_num_threads()


# --- compiling once -----------------------------------------------------------------------------


def prepare(task: Task, announce: Callable[[str], None] | None = None) -> float:
    """Compile (or load) everything a run of ``task`` calls, before the run's clock starts; returns
    the seconds. Processes that start at once compile once (the task's compile lock);
    ``announce(line)`` first when it was not compiled here ([`coevo.kernel.is_compiled`][])."""
    from coevo import kernel

    started = time.perf_counter()
    name = kernel.name_of(task)
    if name in _prepared:  # this process has it already
        return 0.0
    compiled = kernel.is_compiled(task)
    if announce is not None and not compiled:
        last = kernel.last_compile(task)  # measured, not promised (docs/commands.md)
        took = "" if last is None else f"; it took {last:.{1 if last < 10 else 0}f} s last time"
        announce(
            f"compiling the {task.name} kernel once (first use of this code here{took}; later "
            "runs load it from coevo's cache)"
        )
    with _compile_lock(kernel.folder() / f"{name}.lock"):
        kernel.module_for(task)
        _warm(task)
        if not compiled:
            kernel.mark_compiled(task, time.perf_counter() - started)
    _prepared.add(name)
    return time.perf_counter() - started


_prepared: set[str] = set()  # the kernels compiled or loaded in this process


@contextlib.contextmanager
def _compile_lock(path: Path) -> Iterator[None]:
    """Held while one process compiles a kernel; the others wait for it (not POSIX: none)."""
    try:
        import fcntl
    except ImportError:
        yield
        return
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def _warm(task: Task) -> None:
    """One tiny call of every compiled function a run uses, with the argument types of a run, so
    that numba compiles them (or loads them) here."""
    from coevo.agent.behaviours import percept_masks
    from coevo.evolution.pools import Operators, breed
    from coevo.streams import generation_streams

    sim = task.params()
    rng = generation_streams(0, 1)
    states = task.states(sim)
    activity = np.asarray(task.hand_activity(sim), np.uint8)[None]
    masks = percept_masks(activity, task.state_of_percept(sim))
    draws = draw_lifetimes(rng, task, sim, 1, 1, 2)
    evaluate(task, sim, masks, draws, np.ones(1), learn=True, credit_window=1)
    pool = rng["init"].normal(size=(3, states[0], 2))
    breed(pool, np.zeros(3), rng["breed"], Operators(1, 0.5, 0.1, 0.1, 0.1, 1.0))
