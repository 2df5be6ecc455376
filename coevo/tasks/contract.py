"""The task contract (docs/adding-a-task.md): a [`Task`][] description (cheap to import: no
numba), a [`KernelModule`][] of numba functions acting on blocks of trials, and optionally a plain
[`ReferenceModule`][] the kernel is held against. All randomness is drawn beforehand."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

if TYPE_CHECKING:  # numpy is imported where it is used: a task's description needs none
    import numpy as np

MAX_BEHAVIOURS = 8  # structures are the n! orders of the behaviours; 8! = 40320
PALETTE = ("#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02", "#a6761d", "#666666")
# Robots in figures: their own colours and line styles, none a behaviour's, none grey ("none", the
# walls) or gold (a goal), so that a robot's line is not read as a behaviour.
ROBOT_STYLES = (("black", "-"), ("#8c564b", "--"), ("#17becf", "-."), ("#e377c2", ":"))


@dataclass
class SimulatorConf:
    """The keys every task has; a task's parameters subclass this (``simulator.*``)."""

    name: str = "lifting"  # the task, from the registry (coevo.tasks)
    steps: int = 100  # steps per episode


@runtime_checkable
class KernelModule(Protocol):
    """A task's kernel module, the functions of the table in docs/adding-a-task.md §1: ``state`` is
    what ``new_state`` returned, ``world`` what ``draw_world`` returned, ``p`` the named tuple of
    constants, ``t0`` the block's first trial, ``e`` the episode, ``k`` the step, 1-based.
    Optional, with ``Task.reward_terms`` (docs/method.md §10): ``step_terms(state, world, t0, e,
    k, p, behaviour, reward, terms)``, ``step`` that also writes every robot's reward terms into
    ``terms`` (terms, R, block), the reward being their sum, left to right."""

    def new_state(self, block: int) -> tuple: ...
    def reset(self, state, world, t0: int, e: int, p) -> None: ...
    def perceive(self, state, world, t0: int, e: int, p, percept) -> None: ...
    def step(self, state, world, t0: int, e: int, k: int, p, behaviour, reward) -> None: ...
    def record(self, state, b: int, out) -> None: ...
    def draw_world(self, rng: np.random.Generator, trials: int, episodes: int, params) -> tuple: ...


@runtime_checkable
class ReferenceModule(Protocol):
    """The task written plainly, one trial at a time (the oracle of [`coevo.reference`][]);
    ``state`` is any Python object, ``i`` a robot, ``b`` a behaviour. Optional, with
    ``Task.reward_terms``: ``advance_terms(state, k, sim)``, ``advance`` that returns the rewards
    and every robot's terms, ``(rewards, [[term, ...] for each robot])``."""

    def reset(self, world, t: int, e: int, sim) -> Any:
        """The state at the start of episode ``e`` of trial ``t`` (``world`` as lists)."""

    def behaviour_state(self, state, i: int, b: int, sim) -> int:
        """Behaviour ``b``'s own state for robot ``i``, from the state after the last step."""

    def act(self, state, i: int, b: int, sim) -> None:
        """Behaviour ``b``'s action on robot ``i``."""

    def advance(self, state, k: int, sim) -> list[float]:
        """Move the world by step ``k``; every robot's reward."""


@dataclass(frozen=True)
class Presentation:
    """How a task is shown: none of it changes a number."""

    description: str = ""  # one line for `coevo tasks`
    actions: tuple[str, ...] = ()  # each behaviour's action, in words
    abbreviations: tuple[str, ...] = ()  # short behaviour names for figures
    colours: tuple[str, ...] = ()  # one colour a behaviour
    figure: str | None = None  # "module:function" drawing one replayed episode (Fig. 4)


@dataclass(frozen=True)
class Task:
    """A task of the contract (module docstring). ``P`` below is an instance of ``params``."""

    name: str
    params: type  # a SimulatorConf subclass with a default for every key
    robots: int  # robots in a team; all run the same behaviour set
    behaviours: tuple[str, ...]  # behaviour kinds, one genetic pool each
    hand_order: tuple[str, ...]  # the hand-designed structure, highest layer first
    states: Callable[[Any], tuple[int, ...]]  # P -> percept states of each behaviour
    state_of_percept: Callable[[Any], np.ndarray]  # P -> (n, percepts) int: M_b of eq (1)
    hand_activity: Callable[[Any], np.ndarray]  # P -> (n, max states) 0/1 hand behaviours
    kernel: str  # the module of numba functions (KernelModule)
    reference: str | None = None  # the module of the plain version (ReferenceModule)
    check: Callable[[Any], None] | None = None  # P -> raise ValueError(one line) if unusable
    presentation: Presentation = field(default_factory=Presentation)
    # Optional, for behaviours.rule=q_learning (docs/method.md §10): the names of the reward's
    # terms (the kernel's step_terms, the reference's advance_terms write them), each behaviour's
    # own reward as weights of the terms, and where each behaviour applies (may act and learn).
    # Without them every behaviour is credited with the robot's reward and applies everywhere.
    reward_terms: tuple[str, ...] = ()
    own_reward: Callable[[Any], np.ndarray] | None = None  # P -> (n, terms) weights
    applicable: Callable[[Any], np.ndarray] | None = None  # P -> (n, max states) 0/1

    @property
    def n(self) -> int:
        """Number of behaviours (and of layers)."""
        return len(self.behaviours)

    @property
    def description(self) -> str:
        return self.presentation.description

    def index(self, names) -> list[int]:
        """Behaviour indices of behaviour names."""
        return [self.behaviours.index(name) for name in names]

    def abbreviation(self, name: str) -> str:
        short = self.presentation.abbreviations
        return short[self.behaviours.index(name)] if short else name

    def label(self, name: str) -> str:
        """``"Name (abbreviation)"``, for a figure's legend."""
        return f"{name} ({self.abbreviation(name)})"

    def colour(self, name: str) -> str:
        colours = self.presentation.colours
        b = self.behaviours.index(name)
        return colours[b] if colours else PALETTE[b % len(PALETTE)]


def robot_style(robot: int) -> tuple[str, str]:
    """(colour, line style) of a robot in a task's figures."""
    return ROBOT_STYLES[robot % len(ROBOT_STYLES)]


def check_ranges(*rules: tuple[bool, str, Any, str]) -> None:
    """A task's ``check``: ValueError for the first failing ``(ok, key, value, allowed)`` rule, one
    line naming the key and what is allowed."""
    for ok, key, value, allowed in rules:
        if not ok:
            raise ValueError(f"simulator.{key}={value} is out of range: {allowed}")


def conformance(task: Task) -> list[str]:
    """What is wrong with a task's description (empty when nothing), checked before a run."""
    problems = []
    p = task.params()
    n = task.n
    if not 2 <= n <= MAX_BEHAVIOURS:
        problems.append(f"needs 2 to {MAX_BEHAVIOURS} behaviours, has {n}")
    if len(set(task.behaviours)) != n:
        problems.append("behaviour names must be distinct")
    if sorted(task.hand_order) != sorted(task.behaviours):
        problems.append("hand_order must list each behaviour once")
    if task.robots < 1:
        problems.append("needs at least one robot")
    if not (isinstance(p, SimulatorConf) and p.name == task.name):
        problems.append(f"params must be a SimulatorConf with name '{task.name}'")
    shown = task.presentation
    for what in ("actions", "abbreviations", "colours"):
        if len(getattr(shown, what)) not in (0, n):
            problems.append(f"presentation.{what} needs one entry a behaviour ({n})")
    states = tuple(task.states(p))
    if len(states) != n or min(states, default=0) < 1:
        problems.append("states must give a positive number of states for every behaviour")
        return problems
    import numpy as np

    sop = np.asarray(task.state_of_percept(p))
    if sop.ndim != 2 or sop.shape[0] != n:
        problems.append(f"state_of_percept must be (behaviours={n}, percepts)")
    elif ((sop < 0) | (sop >= np.array(states)[:, None])).any():
        problems.append("state_of_percept maps a percept outside a behaviour's states")
    hand = np.asarray(task.hand_activity(p))
    if hand.shape != (n, max(states)) or not np.isin(hand, (0, 1)).all():
        problems.append(f"hand_activity must be a 0/1 array of shape ({n}, {max(states)})")
    return problems + _own_problems(task, p, n, max(states))


def _own_problems(task: Task, p, n: int, width: int) -> list[str]:
    """What is wrong with the optional pieces of behaviours.rule=q_learning (docs/method.md §10)."""
    import numpy as np

    problems = []
    terms = len(task.reward_terms)
    if (task.own_reward is None) != (terms == 0):
        problems.append("reward_terms and own_reward go together: give both or neither")
    elif task.own_reward is not None:
        own = np.asarray(task.own_reward(p))
        if own.shape != (n, terms) or not np.isfinite(own).all():
            problems.append(f"own_reward must be a finite array of shape ({n}, {terms})")
    if task.applicable is not None:
        applies = np.asarray(task.applicable(p))
        if applies.shape != (n, width) or not np.isin(applies, (0, 1)).all():
            problems.append(f"applicable must be a 0/1 array of shape ({n}, {width})")
    return problems
