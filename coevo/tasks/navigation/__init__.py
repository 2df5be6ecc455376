"""The paper's introductory example as a test bed (docs/tasks/navigation.md), its description;
[`coevo.tasks.navigation.kernel`][] has its numba functions, [`coevo.tasks.navigation.reference`][]
its plain version."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from coevo.tasks.contract import Presentation, SimulatorConf, Task, check_ranges

if TYPE_CHECKING:  # numpy is imported where the tables are built, not by a look-up of the task
    import numpy as np

ROBOTS = 3
BEHAVIOURS = ("GoForward", "AvoidObstacle", "SeekGoal", "Stop")
GO_FORWARD, AVOID_OBSTACLE, SEEK_GOAL, STOP = range(4)
HAND_ORDER = ("Stop", "AvoidObstacle", "SeekGoal", "GoForward")  # highest first
AHEAD, LEFT, RIGHT, BEHIND = range(4)  # where the goal lies, in the robot's frame
PERCEPTS = 64


@dataclass
class NavigationConf(SimulatorConf):
    """The ``simulator.*`` keys of ``simulator=navigation`` (docs/tasks/navigation.md)."""

    name: str = "navigation"
    steps: int = 60  # steps per episode
    size: int = 10  # free cells along each side of the arena, inside the border wall
    obstacles: int = 8  # obstacle segments tried per layout (placed when they keep clearance)
    max_length: int = 3  # longest obstacle segment, cells
    min_distance: int = 6  # Manhattan distance of every start from the goal, at least
    progress: float = 1.0  # reward per cell of Manhattan distance gained toward the goal
    goal: float = 1.0  # reward of a step that ends at the goal
    time: float = 0.1  # cost of a step that does not end at the goal
    bump: float = 0.5  # cost of driving into a wall or an obstacle


def check(p: NavigationConf) -> None:
    """Ranges the schema's types cannot express."""
    top, distance = p.size - 1, p.min_distance
    check_ranges(
        (p.steps >= 1, "steps", p.steps, "must be >= 1"),
        (3 <= p.size <= 60, "size", p.size, "must be in [3, 60]"),
        (p.obstacles >= 0, "obstacles", p.obstacles, "must be >= 0"),
        (1 <= p.max_length <= p.size, "max_length", p.max_length, f"must be in [1, size={p.size}]"),
        (1 <= distance <= top, "min_distance", distance, f"must be in [1, size - 1 = {top}]"),
        (p.time >= 0, "time", p.time, "must be >= 0 (a cost)"),
        (p.bump >= 0, "bump", p.bump, "must be >= 0 (a cost)"),
    )


def states(p: NavigationConf) -> tuple[int, ...]:
    """GoForward sees the cell ahead (2); AvoidObstacle the cells ahead and right (4); SeekGoal the
    goal's direction and whether the cell on that side is blocked (8); Stop the goal (2)."""
    return (2, 4, 8, 2)


def decode_percept(q: int) -> tuple[int, int, int, int, int]:
    """(at_goal, goal_direction, ahead, left, right) of a joint percept."""
    right, q = q % 2, q // 2
    left, q = q % 2, q // 2
    ahead, q = q % 2, q // 2
    direction, at_goal = q % 4, q // 4
    return at_goal, direction, ahead, left, right


def behaviour_state(b: int, q: int) -> int:
    """Behaviour b's state at joint percept ``q`` (its map M_b)."""
    at_goal, direction, ahead, left, right = decode_percept(q)
    if b == GO_FORWARD:
        return ahead
    if b == AVOID_OBSTACLE:
        return ahead * 2 + right
    if b == SEEK_GOAL:  # the side it would turn to: left for a goal on the left, else right
        side = ahead if direction == AHEAD else (left if direction == LEFT else right)
        return direction * 2 + side
    return at_goal  # Stop


def state_of_percept(p: NavigationConf) -> np.ndarray:
    import numpy as np

    return np.array(
        [[behaviour_state(b, q) for q in range(PERCEPTS)] for b in range(4)], dtype=np.int64
    )


def hand_activity(p: NavigationConf) -> np.ndarray:
    """The hand-designed behaviours (docs/tasks/navigation.md §3) as activity tables, 0/1."""
    import numpy as np

    act = np.zeros((4, 8), dtype=np.uint8)
    act[GO_FORWARD, 0] = 1
    act[AVOID_OBSTACLE, 2:4] = 1
    for direction in (LEFT, RIGHT, BEHIND):
        act[SEEK_GOAL, direction * 2 + 0] = 1
    act[STOP, 1] = 1
    return act


# The terms of the reward, as the kernel's step_terms writes them (docs/tasks/navigation.md §4).
REWARD_TERMS = ("progress", "goal", "bump")
OWN_TERMS = {  # each behaviour's own reward under behaviours.rule=q_learning (docs/method.md §10)
    GO_FORWARD: (0, 2),  # progress and bump: it gains cells, and it is what bumps
    AVOID_OBSTACLE: (2,),  # bump: it turns away from what is ahead
    SEEK_GOAL: (0,),  # progress: it turns toward the goal so that the next moves gain cells
    STOP: (1,),  # goal (or time): it holds the robot at the goal
}


def own_reward(p: NavigationConf) -> np.ndarray:
    """``(4, 3)``: the terms that make each behaviour's own reward (docs/method.md §10)."""
    import numpy as np

    own = np.zeros((4, len(REWARD_TERMS)))
    for b, terms in OWN_TERMS.items():
        own[b, list(terms)] = 1.0
    return own


def applicable(p: NavigationConf) -> np.ndarray:
    """``(4, 8)`` 0/1: where each behaviour applies under behaviours.rule=q_learning
    (docs/method.md §10): GoForward and Stop everywhere, AvoidObstacle where the cell ahead is
    blocked, SeekGoal where the goal is not ahead."""
    import numpy as np

    applies = np.zeros((4, 8), dtype=np.uint8)
    applies[GO_FORWARD, :2] = 1
    applies[AVOID_OBSTACLE, 2:4] = 1  # ahead * 2 + right, ahead blocked
    applies[SEEK_GOAL, 2:8] = 1  # direction * 2 + side, direction LEFT, RIGHT or BEHIND
    applies[STOP, :2] = 1
    return applies


TASK = Task(
    name="navigation",
    params=NavigationConf,
    robots=ROBOTS,
    behaviours=BEHAVIOURS,
    hand_order=HAND_ORDER,
    states=states,
    state_of_percept=state_of_percept,
    hand_activity=hand_activity,
    kernel="coevo.tasks.navigation.kernel",
    reference="coevo.tasks.navigation.reference",
    check=check,
    presentation=Presentation(
        description="Robots navigate a grid arena with obstacles to a goal (the paper's example).",
        actions=(
            "move one cell ahead (a bump if blocked)",
            "turn right",
            "turn toward the goal (left if it is on the left, else right)",
            "stay",
        ),
        abbreviations=("GF", "AO", "SG", "St"),
        colours=("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728"),
        figure="coevo.tasks.navigation.figure:trajectory_figure",
    ),
    reward_terms=REWARD_TERMS,
    own_reward=own_reward,
    applicable=applicable,
)
