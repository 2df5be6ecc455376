"""Simulators. Each task module defines its robots, behaviour kinds with their perception maps and
actions, the reward, and the hand-designed behaviours; ``TASKS`` maps ``simulator.name`` to it."""

from coevo.tasks import lifting

TASKS = {"lifting": lifting}

__all__ = ["TASKS", "lifting"]
