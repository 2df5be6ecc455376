"""The navigation task's trajectory figure (docs/tasks/navigation.md §6): one replayed episode of
a champion, its layout drawn again from the run's ``replay`` stream."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from coevo.tasks.contract import robot_style
from coevo.tasks.navigation import TASK, NavigationConf

HEADING_MARKERS = ("^", ">", "v", "<")  # north, east, south, west
NONE_COLOUR = "#bbbbbb"


def layout(config: dict):
    """The grid, goal and starts of the champion's replayed episode, drawn again from the seed
    (None when the config is not a navigation one)."""
    from coevo.config import to_config
    from coevo.streams import stream
    from coevo.tasks.navigation.kernel import draw_world

    try:
        sim = to_config(config, check=False).simulator
    except Exception:
        return None
    if not isinstance(sim, NavigationConf):
        return None
    grid, goal, start = draw_world(stream(int(config["seed"]), "replay"), 1, 1, sim)
    return grid[0, 0], (int(goal[0, 0, 0]), int(goal[0, 0, 1])), start[0, 0]


def trajectory_figure(
    frame: pd.DataFrame, config: dict, structures: list[list[str]] | None, title: str
) -> Figure:
    """One panel per robot: the arena, the goal (star), the start (a triangle along the heading)
    and the path, each move coloured by the behaviour in control; below, each robot's distance
    to the goal over the steps.

    The figure of one episode (``frame``: the run's trajectory.parquet); the first paragraph is
    its caption in ``coevo report``."""
    robots = sorted(frame["robot"].unique())
    fig = Figure(figsize=(4.0 * len(robots), 6.2), layout="constrained")
    grid_spec = fig.add_gridspec(2, len(robots), height_ratios=[3.2, 1.0])
    drawn = layout(config)
    if drawn is not None:  # the same episode? the robots must start where the table says
        first = frame[frame["step"] == 0].sort_values("robot")[["x", "y", "heading"]].to_numpy()
        if not np.array_equal(first, drawn[2]):
            drawn = None
    for i in robots:
        ax = fig.add_subplot(grid_spec[0, i])
        path = frame[frame["robot"] == i].sort_values("step")
        x, y, heading = (path[c].to_numpy() for c in ("x", "y", "heading"))
        if drawn is not None:
            grid, (gx, gy), _ = drawn
            ax.imshow(grid, cmap="Greys", vmin=0, vmax=1.6, origin="lower", interpolation="none")
            ax.plot(gx, gy, marker="*", markersize=18, color="gold", markeredgecolor="black")
        controlling = path["controlling"].to_numpy()
        for k in range(1, len(path)):
            name = controlling[k]
            colour = TASK.colour(name) if name in TASK.behaviours else NONE_COLOUR
            if (x[k], y[k]) != (x[k - 1], y[k - 1]):
                ax.plot(x[k - 1 : k + 1], y[k - 1 : k + 1], color=colour, lw=2.5)
            elif heading[k] != heading[k - 1]:
                ax.plot(x[k], y[k], marker=HEADING_MARKERS[heading[k]], color=colour, ms=6)
        ax.plot(x[0], y[0], marker=HEADING_MARKERS[heading[0]], ms=11, color="black")
        ax.set(xticks=[], yticks=[])
        label = f"robot {i}"
        if structures is not None and i < len(structures):
            label += "\n" + ">".join(TASK.abbreviation(n) for n in structures[i])
        ax.set_title(label, fontsize=9, color=robot_style(i)[0])
    ax = fig.add_subplot(grid_spec[1, :])
    for i in robots:
        path = frame[frame["robot"] == i].sort_values("step")
        colour, style = robot_style(i)
        distance, gid = path["distance"], f"distance:{i}"
        ax.plot(path["step"], distance, label=f"robot {i}", lw=1.5, color=colour, ls=style, gid=gid)
    ax.set(xlabel="step", ylabel="distance to goal", ylim=(0, None))
    handles = [Patch(color=TASK.colour(n), label=TASK.label(n)) for n in TASK.hand_order]
    handles.append(Patch(color=NONE_COLOUR, label="none"))
    handles.append(Line2D([], [], marker="^", ls="", color="black", label="start"))  # type: ignore[arg-type]
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize=8)
    ax.legend(fontsize=8, loc="upper right")
    fig.suptitle(title, fontsize=10)
    return fig
