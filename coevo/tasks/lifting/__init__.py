"""The paper's task (Section IV, Tables 2-5; docs/method.md §1-2), its description; the numba
functions are in [`coevo.tasks.lifting.kernel`][]. A joint percept is ``((bucket(v) * 2 + [z >=
z_goal]) * 3 + rank) * 2 + [tau > tau0]``, Table 4's velocity ``bucket`` 0 (v <= 0) .. v_max,
``rank`` 0 (lowest) .. 2, ties by robot index: 72 percepts at v_max = 5."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from coevo.tasks.contract import Presentation, SimulatorConf, Task, check_ranges

if TYPE_CHECKING:  # numpy is imported where the tables are built, not by a look-up of the task
    import numpy as np

ROBOTS = 3
BEHAVIOURS = ("PushMore", "DontGoFast", "Stop", "HurryUp", "SlowDown")
PUSH_MORE, DONT_GO_FAST, STOP, HURRY_UP, SLOW_DOWN = range(5)
HAND_ORDER = ("Stop", "SlowDown", "HurryUp", "DontGoFast", "PushMore")  # Table 2, highest first


@dataclass
class LiftingConf(SimulatorConf):
    """The task's constants (Table 5): the ``simulator.*`` keys of ``simulator=lifting``."""

    name: str = "lifting"
    side: float = 1.0  # side of the triangle of contact points (the paper never gives it)
    dt: float = 0.005  # z(k) = z(k-1) + v(k) * dt
    z_goal: float = 3.0  # goal height
    z_init: list[float] = field(default_factory=lambda: [2.0, 3.0])  # z_i(0) ~ U(low, high)
    v_max: int = 5  # speed limit (hand behaviours, reward 25) and top velocity bucket
    dv: int = 1  # velocity increment of PushMore, HurryUp, SlowDown
    tau0: float = 5.0  # tilt threshold, degrees (perception, reward 22)


def check(p: LiftingConf) -> None:
    """Ranges the schema's types cannot express."""
    ordered = len(p.z_init) == 2 and p.z_init[0] <= p.z_init[1]
    check_ranges(
        (p.side > 0, "side", p.side, "must be > 0"),
        (p.dt > 0, "dt", p.dt, "must be > 0"),
        (ordered, "z_init", list(p.z_init), "must be [low, high] with low <= high"),
        (p.v_max >= 1, "v_max", p.v_max, "must be >= 1"),
        (p.dv >= 1, "dv", p.dv, "must be >= 1"),
        (0 < p.tau0 < 90, "tau0", p.tau0, "must be in (0, 90) degrees"),
        (p.steps >= 1, "steps", p.steps, "must be >= 1"),
    )


def states(p: LiftingConf) -> tuple[int, ...]:
    """Percept states of each behaviour (Table 4): DontGoFast sees v_max + 1 velocity buckets."""
    return (1, int(p.v_max) + 1, 2, 6, 6)


def decode_percept(percept: int) -> tuple[int, int, int, int]:
    """(bucket, at_goal, rank, tilted) of a joint percept index."""
    tilted, rest = percept % 2, percept // 2
    rank, rest = rest % 3, rest // 3
    at_goal, bucket = rest % 2, rest // 2
    return bucket, at_goal, rank, tilted


def behaviour_state(b: int, percept: int) -> int:
    """The state of behaviour ``b`` at a joint percept: its perception map M_b (Table 4)."""
    bucket, at_goal, rank, tilted = decode_percept(percept)
    if b == PUSH_MORE:
        return 0
    if b == DONT_GO_FAST:
        return bucket
    if b == STOP:
        return at_goal
    return 2 * rank + tilted  # HurryUp, SlowDown


def state_of_percept(p: LiftingConf) -> np.ndarray:
    """``(5, percepts)``: behaviour b's state at every joint percept."""
    import numpy as np

    percepts = (int(p.v_max) + 1) * 2 * 3 * 2  # bucket, at goal, rank, tilted
    return np.array([[behaviour_state(b, q) for q in range(percepts)] for b in range(5)], np.int64)


def hand_activity(p: LiftingConf) -> np.ndarray:
    """Table 2's hand-designed behaviours as 0/1 activity tables ``(5, max states)``."""
    import numpy as np

    act = np.zeros((5, max(states(p))), dtype=np.uint8)
    act[PUSH_MORE, 0] = 1
    act[DONT_GO_FAST, int(p.v_max)] = 1
    act[STOP, 1] = 1
    act[HURRY_UP, 2 * 0 + 1] = 1
    act[SLOW_DOWN, 2 * 2 + 1] = 1
    return act


# The terms of reward (20), as the kernel's step_terms writes them (docs/method.md §1.5, §10).
REWARD_TERMS = ("drop", "level", "height", "overshoot", "speed")  # (21) .. (25)
OWN_TERMS = {  # each behaviour's own reward under behaviours.rule=q_learning (docs/method.md §10)
    PUSH_MORE: (2,),  # the height term: it raises the robot to the goal band
    DONT_GO_FAST: (4,),  # the speed term: it keeps v <= v_max
    STOP: (2, 3),  # the goal terms: it holds the robot at the goal, not above it
    HURRY_UP: (0, 1),  # the tilt terms: it levels the object from below
    SLOW_DOWN: (0, 1),  # the tilt terms: it levels the object from above
}


def own_reward(p: LiftingConf) -> np.ndarray:
    """``(5, 5)``: the terms (21)..(25) making each behaviour's own reward (docs/method.md §10)."""
    import numpy as np

    own = np.zeros((5, len(REWARD_TERMS)))
    for b, terms in OWN_TERMS.items():
        own[b, list(terms)] = 1.0
    return own


def applicable(p: LiftingConf) -> np.ndarray:
    """``(5, max states)`` 0/1: where each behaviour applies under behaviours.rule=q_learning
    (docs/method.md §10): PushMore and Stop everywhere, DontGoFast at the speed limit (v >= v_max),
    HurryUp and SlowDown where the object is tilted (tau > tau0), at every rank."""
    import numpy as np

    applies = np.zeros((5, max(states(p))), dtype=np.uint8)
    applies[PUSH_MORE, 0] = 1
    applies[DONT_GO_FAST, int(p.v_max)] = 1
    applies[STOP, :2] = 1
    applies[HURRY_UP, 1:6:2] = 1  # 2 * rank + 1
    applies[SLOW_DOWN, 1:6:2] = 1
    return applies


TASK = Task(
    name="lifting",
    params=LiftingConf,
    robots=ROBOTS,
    behaviours=BEHAVIOURS,
    hand_order=HAND_ORDER,
    states=states,
    state_of_percept=state_of_percept,
    hand_activity=hand_activity,
    kernel="coevo.tasks.lifting.kernel",
    reference="coevo.tasks.lifting.reference",
    check=check,
    presentation=Presentation(
        description="Three robots lift a bulky object to a goal height, keeping it level (the "
        "paper).",
        actions=("v + dv", "min(v, v_max)", "v = 0", "min(v + dv, v_max)", "max(v - dv, 0)"),
        abbreviations=("PM", "DGF", "St", "HU", "SD"),
        colours=("#1f77b4", "#9467bd", "#d62728", "#2ca02c", "#ff7f0e"),
        figure="coevo.tasks.lifting.figure:trajectory_figure",
    ),
    reward_terms=REWARD_TERMS,
    own_reward=own_reward,
    applicable=applicable,
)
