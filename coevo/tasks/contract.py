"""The task contract: what a simulator gives coevo so that the method runs on it unchanged.

The method itself (behaviours as greedy tables, purely parallel subsumption, Zero-Order structure
learning, fitness sharing and breeding) is written once, for any task. A task supplies the rest in
two parts, so that composing a config or printing help never imports numba:

**The description**, a :class:`Task` (cheap to import): its parameters (a :class:`SimulatorConf`
subclass: the ``simulator.*`` keys), the number of robots in a team, its behaviours (names, the
number of percept states of each, the action of each in words), the hand-designed activity tables
and hand structure, how the initial state of every episode is drawn from the run's random stream,
and how a recorded episode becomes a trajectory table.

**The kernel module** (named by ``Task.kernel``), numba functions (``@njit(cache=True)``) that
the generic lifetime kernel calls by direct reference, each acting on a *block* of trials at once
(arrays are batch-last: ``(robots, block)``), so that the loops over trials vectorise:

``new_state(block) -> state``
    The task's state of ``block`` trials: a tuple of arrays, allocated once per block.
``reset(state, world, t0, e, p)``
    The initial state of episode ``e`` of trials ``t0 .. t0+block-1``, read from ``world``.
``perceive(state, world, t0, e, p, percept)``
    Every robot's joint percept index (``percept`` is ``(robots, block)``, int64), read from the
    state after the previous step; behaviour b's own state is ``state_of_percept[b, percept]``
    (the map M_b of eq 1).
``step(state, world, t0, e, k, p, behaviour, reward)``
    Step ``k`` (1-based): every robot executes the action of its controlling behaviour
    (``behaviour`` ``(robots, block)``; -1 where no layer acts: No-Action), the world moves, and
    each robot's reward is written to ``reward`` ``(robots, block)``.
``record(state, b, out)``
    The values named by ``Task.trace`` of trial ``b`` of the block, for the trajectory: ``out`` is
    ``(robots, len(trace))`` float64.

``world`` is the tuple of arrays :attr:`Task.draw_world` returned, each of leading shape
``(trials, episodes, ...)``; ``p`` is the tuple :attr:`Task.kernel_params` returned. The kernel
functions never draw random numbers: all randomness is drawn beforehand, so a lifetime is a pure
function of its inputs.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

MAX_BEHAVIOURS = 8  # structures are the n! orders of the behaviours; 8! = 40320


@dataclass
class SimulatorConf:
    """The keys every task has; a task's parameters subclass this (``simulator.*``)."""

    name: str = "lifting"  # the task, from the registry (coevo.tasks)
    steps: int = 100  # steps per episode


@dataclass(frozen=True)
class Task:
    """A task of the contract (module docstring). ``P`` below is an instance of ``params``."""

    name: str
    params: type  # a SimulatorConf subclass with a default for every key
    kernel: str  # the module holding the numba functions (new_state, reset, perceive, step, record)
    robots: int  # robots in a team; all run the same behaviour set
    behaviours: tuple[str, ...]  # behaviour kinds, one genetic pool each
    actions: tuple[str, ...]  # each behaviour's one action, in words
    hand_order: tuple[str, ...]  # the hand-designed structure, highest layer first
    states: Callable[[Any], tuple[int, ...]]  # P -> percept states of each behaviour
    state_of_percept: Callable[[Any], np.ndarray]  # P -> (n, percepts) int: M_b of eq (1)
    hand_activity: Callable[[Any], np.ndarray]  # P -> (n, max states) 0/1 hand behaviours
    kernel_params: Callable[[Any], tuple]  # P -> the (named) tuple the kernel functions take
    draw_world: Callable[..., tuple[np.ndarray, ...]]  # (rng, trials, episodes, P) -> world
    trace: tuple[str, ...]  # per-robot values `record` writes for the trajectory
    world: tuple[str, ...] = ()  # names of the arrays draw_world returns (the champion's replay)
    reference: str | None = None  # module of the plain scalar version (coevo.reference)
    trajectory: Callable[[Any, Any], Any] | None = None  # (columns, P) -> columns: units, extras
    check: Callable[[Any], None] | None = None  # P -> raise ValueError(one line) if unusable
    figure: str | None = None  # "module:function" drawing one episode (trajectory figure)
    abbreviations: tuple[str, ...] = ()  # short behaviour names for figures
    colours: tuple[str, ...] = ()  # one colour a behaviour, for figures
    description: str = ""
    extra: dict = field(default_factory=dict)  # anything else a task wants to carry
    block: int = 64  # most trials a kernel block steps together (measure: the best is per task)

    @property
    def n(self) -> int:
        """Number of behaviours (and of layers)."""
        return len(self.behaviours)

    def index(self, names) -> list[int]:
        """Behaviour indices of behaviour names."""
        return [self.behaviours.index(name) for name in names]

    def abbreviation(self, name: str) -> str:
        if self.abbreviations:
            return self.abbreviations[self.behaviours.index(name)]
        return name

    def colour(self, name: str) -> str:
        if self.colours:
            return self.colours[self.behaviours.index(name)]
        palette = ("#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02", "#a6761d")
        return palette[self.behaviours.index(name) % len(palette)]


def conformance(task: Task, params: Any | None = None) -> list[str]:
    """What is wrong with a task's description (an empty list when nothing): the checks every
    task must pass before coevo runs it (the kernel functions are checked by the test suite)."""
    problems = []
    p = params if params is not None else task.params()
    n = task.n
    if not 2 <= n <= MAX_BEHAVIOURS:
        problems.append(f"needs 2 to {MAX_BEHAVIOURS} behaviours, has {n}")
    if len(set(task.behaviours)) != n:
        problems.append("behaviour names must be distinct")
    if len(task.actions) != n:
        problems.append(f"needs one action a behaviour ({n}), has {len(task.actions)}")
    if sorted(task.hand_order) != sorted(task.behaviours):
        problems.append("hand_order must list each behaviour once")
    if task.robots < 1:
        problems.append("needs at least one robot")
    if not (isinstance(p, SimulatorConf) and p.name == task.name):
        problems.append(f"params must be a SimulatorConf with name '{task.name}'")
    states = tuple(task.states(p))
    if len(states) != n or min(states, default=0) < 1:
        problems.append("states must give a positive number of states for every behaviour")
        return problems
    sop = np.asarray(task.state_of_percept(p))
    if sop.ndim != 2 or sop.shape[0] != n:
        problems.append(f"state_of_percept must be (behaviours={n}, percepts)")
    elif ((sop < 0) | (sop >= np.array(states)[:, None])).any():
        problems.append("state_of_percept maps a percept outside a behaviour's states")
    hand = np.asarray(task.hand_activity(p))
    if hand.shape != (n, max(states)) or not np.isin(hand, (0, 1)).all():
        problems.append(f"hand_activity must be a 0/1 array of shape ({n}, {max(states)})")
    if len(task.abbreviations) not in (0, n) or len(task.colours) not in (0, n):
        problems.append("abbreviations and colours need one entry a behaviour")
    return problems
