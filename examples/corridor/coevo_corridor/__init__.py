"""A tiny task for coevo: two robots walk a corridor of cells 0..length-1 to a goal cell.

Three behaviours: Forward (x + 1) sees whether the goal is ahead, Back (x - 1) whether it is
behind, Hold (stay) whether the robot is at the goal. The joint percept is where the goal lies:
0 behind, 1 here, 2 ahead. Reward each step: 1 at the goal, else minus the distance / length.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from coevo.tasks.contract import SimulatorConf, Task

BEHAVIOURS = ("Forward", "Back", "Hold")


@dataclass
class CorridorConf(SimulatorConf):
    name: str = "corridor"
    steps: int = 20  # steps per episode
    length: int = 10  # cells in the corridor


class KernelParams(NamedTuple):
    length: int


def draw_world(rng: np.random.Generator, trials: int, episodes: int, p: CorridorConf) -> tuple:
    """Each episode's goal cell (T, E) and the robots' start cells (T, E, 2)."""
    goal = rng.integers(0, p.length, size=(trials, episodes))
    start = rng.integers(0, p.length, size=(trials, episodes, 2))
    return goal, start


def check(p: CorridorConf) -> None:
    if p.length < 2:
        raise ValueError(f"simulator.length={p.length} is out of range: must be >= 2")


TASK = Task(
    name="corridor",
    params=CorridorConf,
    kernel="coevo_corridor.kernel",
    robots=2,
    behaviours=BEHAVIOURS,
    actions=("x + 1", "x - 1", "stay"),
    hand_order=("Hold", "Back", "Forward"),
    # M_b: Forward sees "ahead?", Back "behind?", Hold "here?", each from the joint percept
    states=lambda p: (2, 2, 2),
    state_of_percept=lambda p: np.array([[0, 0, 1], [1, 0, 0], [0, 1, 0]]),
    # the hand design: act exactly where the behaviour's condition holds (state 1)
    hand_activity=lambda p: np.array([[0, 1], [0, 1], [0, 1]], dtype=np.uint8),
    kernel_params=lambda p: KernelParams(int(p.length)),
    draw_world=draw_world,
    trace=("x", "goal"),
    world=("goal", "start"),
    reference="coevo_corridor.reference",
    check=check,
    description="Two robots walk a corridor to a goal cell (coevo's worked example).",
)
