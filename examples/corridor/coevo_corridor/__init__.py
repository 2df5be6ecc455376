"""A small task for coevo: two robots walk a corridor of cells 0..length-1 to a goal cell.

Four behaviours, each with one action: Dash (x + 2) sees whether the goal is two or more cells
ahead, Forward (x + 1) whether it is ahead, Back (x - 1) whether it is behind, Hold (stay) whether
the robot is at the goal. A robot perceives where the goal lies: 0 behind, 1 here, 2 one cell
ahead, 3 two or more cells ahead. Reward each step: 1 at the goal, else minus the distance over
the length. The hand design is a cautious one: every behaviour acts where its condition holds,
but Dash sits below Forward, so it never controls and the robots walk; the best design dashes
while the goal is far and steps the last cell, which needs Dash above Forward. Learning the
structure can find that order; evolution can find behaviours that work in the hand order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coevo.tasks.contract import Presentation, SimulatorConf, Task

ROBOTS = 2
DASH, FORWARD, BACK, HOLD = range(4)
BEHIND, HERE, ONE_AHEAD, FAR_AHEAD = range(4)  # the percept: where the goal lies


@dataclass
class CorridorConf(SimulatorConf):
    name: str = "corridor"
    steps: int = 20  # steps per episode
    length: int = 12  # cells in the corridor


def check(p: CorridorConf) -> None:
    if p.length < 3:
        raise ValueError(f"simulator.length={p.length} is out of range: must be >= 3")


TASK = Task(
    name="corridor",
    params=CorridorConf,
    robots=ROBOTS,
    behaviours=("Dash", "Forward", "Back", "Hold"),
    hand_order=("Hold", "Back", "Forward", "Dash"),
    states=lambda p: (2, 2, 2, 2),  # each behaviour sees whether its condition holds
    # behaviour b's state at each percept (behind, here, one ahead, far ahead): M_b of eq (1)
    state_of_percept=lambda p: np.array([[0, 0, 0, 1], [0, 0, 1, 1], [1, 0, 0, 0], [0, 1, 0, 0]]),
    hand_activity=lambda p: np.array([[0, 1]] * 4, dtype=np.uint8),  # where the condition holds
    kernel="coevo_corridor.kernel",
    reference="coevo_corridor.reference",
    check=check,
    presentation=Presentation(description="Two robots walk a corridor to a goal (an example)."),
)
