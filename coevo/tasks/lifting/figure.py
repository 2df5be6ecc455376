"""The lifting task's trajectory figure (the paper's Fig. 4): one episode of a champion, as
``coevo plot`` draws it through ``TASK.presentation.figure``. Imported only to draw (matplotlib)."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from coevo.tasks.contract import robot_style
from coevo.tasks.lifting import TASK, LiftingConf

NONE = "none"  # no layer acts: the velocity stays as it was
NONE_COLOUR = "#dddddd"
COLUMNS = ("step", "robot", "z", "tilt", "controlling")


def trajectory_arrays(frame: pd.DataFrame) -> tuple[np.ndarray, ...]:
    """From a trajectory table: ``steps`` (S+1,), ``z`` (robots, S+1), ``tilt`` (S+1,),
    ``controlling`` (robots, S+1) behaviour names. ValueError if a column is missing."""
    missing = [c for c in COLUMNS if c not in frame.columns]
    if missing or frame.empty:
        raise ValueError(f"trajectory.parquet lacks {', '.join(missing) or 'rows'}")
    frame = frame.sort_values(["step", "robot"])
    z = frame.pivot(index="robot", columns="step", values="z")
    ctrl = frame.pivot(index="robot", columns="step", values="controlling")
    tilt = frame.groupby("step")["tilt"].first().to_numpy(dtype=float)
    return z.columns.to_numpy(), z.to_numpy(dtype=float), tilt, ctrl.to_numpy(dtype=object)


def trajectory_figure(
    frame: pd.DataFrame, config: dict, structures: list[list[str]] | None, title: str
) -> Figure:
    """Each robot's height with the goal height, the object's tilt with tau0, and the behaviour
    in control of each robot at each step, its learned structure at its right.

    Fig. 4: one episode of a champion (``frame``: its ``trajectory.parquet``): each robot's
    height with ``simulator.z_goal`` (gids ``z:<robot>``, ``z_goal``), the tilt with ``tau0``
    (``tilt``, ``tau0``), a strip a robot coloured by its controlling behaviour (``controlling``,
    codes in hand order, ``n``: none) and each robot's ``structures`` at its right (same gid).
    The first paragraph is the figure's caption in ``coevo report``."""
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    simulator = config.get("simulator") if isinstance(config.get("simulator"), dict) else {}
    defaults = LiftingConf()
    z_goal = float(simulator.get("z_goal", defaults.z_goal))  # type: ignore[union-attr]
    tau0 = float(simulator.get("tau0", defaults.tau0))  # type: ignore[union-attr]
    steps, z, tilt, ctrl = trajectory_arrays(frame)
    names = [*TASK.hand_order, NONE]
    code = {name: i for i, name in enumerate(names)}
    codes = np.vectorize(lambda s: code.get(str(s), len(TASK.hand_order)), otypes=[int])(ctrl)
    colours = [TASK.colour(n) for n in TASK.hand_order] + [NONE_COLOUR]

    fig = Figure(figsize=(8, 7.5), layout="constrained")
    ax_z, ax_t, ax_c = fig.subplots(3, 1, sharex=True, height_ratios=[3, 2, 1])
    for r in range(z.shape[0]):
        colour, style = robot_style(r)
        ax_z.plot(steps, z[r], color=colour, ls=style, lw=1.8, gid=f"z:{r}", label=f"robot {r}")
    ax_t.plot(steps, tilt, color="0.2", linewidth=1.8, gid="tilt", label="tilt")
    for ax, value, gid, label, axis, corner in (
        (ax_z, z_goal, "z_goal", f"goal height z = {z_goal:g}", "height z", "lower right"),
        (ax_t, tau0, "tau0", f"τ0 = {tau0:g}°", "tilt τ (degrees)", "upper right"),
    ):
        ax.axhline(value, color="tab:red", linestyle=":", linewidth=1.5, gid=gid, label=label)
        ax.set_ylabel(axis)
        ax.legend(loc=corner, fontsize="small")
        ax.grid(alpha=0.3)
    ax_c.imshow(
        codes,
        aspect="auto",
        interpolation="nearest",
        cmap=ListedColormap(colours),
        norm=BoundaryNorm(np.arange(len(names) + 1) - 0.5, len(names)),
        extent=(steps[0] - 0.5, steps[-1] + 0.5, z.shape[0] - 0.5, -0.5),
        gid="controlling",
    )
    ax_c.set_yticks(range(z.shape[0]), [f"robot {r}" for r in range(z.shape[0])])
    ax_c.set_xlabel("step")
    used = [n for n in names if (codes == code[n]).any()]
    handles = [Patch(color=colours[code[n]], label=TASK.label(n) if n != NONE else n) for n in used]
    fig.legend(
        handles=handles, loc="outside lower center", ncol=len(used), fontsize="small", frameon=False
    )
    heading = "controlling behaviour"
    if structures:
        ax_s = ax_c.twinx()
        ax_s.set_gid("structures")
        ax_s.set_ylim(ax_c.get_ylim())
        names_of = [s.split(">") if isinstance(s, str) else s for s in structures]  # "A>B" too
        short = [">".join(TASK.abbreviation(n) for n in s) for s in names_of]
        ax_s.set_yticks(range(len(short)), short, fontsize=8)
        heading += " (right: each robot's structure, highest layer first)"
    ax_c.set_title(heading, fontsize="small", loc="left")
    fig.suptitle(title or "Fig. 4: a sample trajectory", fontsize="medium")
    return fig
