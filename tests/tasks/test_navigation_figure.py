"""The navigation task's trajectory figure: robots keep colours of their own, apart from the
behaviours' (a robot's distance line is not read as the behaviour of that colour)."""

from __future__ import annotations

import importlib

import pandas as pd
from matplotlib.colors import to_hex

from coevo import tasks
from coevo.tasks.navigation import TASK
from coevo.tasks.navigation.figure import NONE_COLOUR, trajectory_figure


def _frame(robots: int = 3, steps: int = 6) -> pd.DataFrame:
    names = list(TASK.hand_order)
    rows = [
        {
            "robot": r,
            "step": k,
            "x": 1 + k,
            "y": 1 + r,
            "heading": 1,
            "controlling": names[(k + r) % len(names)],
            "distance": float(steps - k),
        }
        for r in range(robots)
        for k in range(steps + 1)
    ]
    return pd.DataFrame(rows)


def test_task_names_its_figure() -> None:
    module, _, name = tasks.get("navigation").presentation.figure.partition(":")
    assert getattr(importlib.import_module(module), name) is trajectory_figure


def test_robots_are_not_drawn_in_the_behaviours_colours() -> None:
    robots = 4
    fig = trajectory_figure(_frame(robots), {}, None, "title")
    behaviours = {to_hex(TASK.colour(n)) for n in TASK.behaviours} | {to_hex(NONE_COLOUR)}
    distance = fig.axes[-1]
    lines = {line.get_gid(): line for line in distance.get_lines()}
    colours = [to_hex(lines[f"distance:{r}"].get_color()) for r in range(robots)]
    assert len(set(colours)) == robots  # one colour each
    assert not set(colours) & behaviours
    # each robot's panel title is in its line's colour; the paths keep the behaviours' colours
    for r in range(robots):
        assert to_hex(fig.axes[r].title.get_color()) == colours[r]
        path = {to_hex(line.get_color()) for line in fig.axes[r].get_lines()[:-1]}
        assert path and path <= behaviours
