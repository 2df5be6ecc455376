"""The learned structures: for each structure-learning group, the share of robots whose final
structure puts each behaviour in each layer, next to the task's hand-designed structure."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from coevo.analysis import draw
from coevo.analysis.groups import Group

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from coevo.tasks.contract import Task

PER_ROW = 4  # panels a row: the figure wraps instead of growing wide
# a share in its cell (inside it: the layout need not measure it)
CELL_TEXT = {"ha": "center", "va": "center", "fontsize": 7, "in_layout": False}


def parse_structure(text: str, behaviours: Sequence[str]) -> list[str]:
    """``"A>B>..."`` (highest layer first) as a list; ValueError unless it orders every behaviour
    of the task once."""
    names = text.split(">")
    if sorted(names) != sorted(behaviours):
        raise ValueError(f"{text!r} is not a structure of the behaviours {', '.join(behaviours)}")
    return names


def layer_counts(modes: pd.Series, order: Sequence[str]) -> np.ndarray:
    """counts[layer, behaviour] from the counts of whole structure strings (``modes``: string ->
    count); behaviours (columns) in ``order``, layer 0 the highest."""
    counts = np.zeros((len(order), len(order)))
    column = {name: i for i, name in enumerate(order)}
    for text, n in modes.items():
        for layer, name in enumerate(parse_structure(str(text), order)):
            counts[layer, column[name]] += n
    return counts


def abbreviate(structure: str, task: Task) -> str:
    """``"Stop>SlowDown>..."`` as ``"St>SD>..."`` with the task's abbreviations."""
    return ">".join(
        task.abbreviation(n) if n in task.behaviours else n for n in structure.split(">")
    )


def structures_figure(groups: Sequence[Group], task: Task) -> Figure:
    """One heatmap per structure-learning group of ``task`` (a ``same_as`` group named in its
    twin's panel; axes gid ``structure:<key>``): the share of the final generation's robots, pooled
    over seeds, whose structure has behaviour b (columns, the task's hand order) in layer l (rows,
    highest first); last the hand-designed structure (``structure:hand``); four panels a row."""
    order = list(task.hand_order)
    n = len(order)
    learning = [g for g in groups if g.learn and g.structures is not None and g.same_as is None]
    twins = {g.key: [t.label for t in groups if t.same_as == g.key] for g in learning}
    panels = [*learning, None]
    cols = min(PER_ROW, len(panels))
    rows = math.ceil(len(panels) / cols)
    side = n * 0.52  # of a heatmap, in inches
    fig = draw.figure(figsize=(cols * (side + 1.3) + 1.6, rows * (side + 2.1) + 0.9))
    axes = fig.subplots(rows, cols, squeeze=False)
    image = None
    for ax, g in zip(axes.flat, panels, strict=False):
        counts = np.eye(n) if g is None else layer_counts(g.structures, order)
        share = counts / counts.sum(axis=1, keepdims=True)
        image = ax.imshow(share, vmin=0, vmax=1, cmap="Blues")
        for (i, j), value in np.ndenumerate(share):
            colour = "white" if value > 0.6 else "black"
            ax.text(j, i, f"{100 * value:.0f}", color=colour, **CELL_TEXT)
        ax.set_xticks(range(n), order, rotation=45, ha="right", fontsize="small")
        ax.set_yticks(range(n), [f"layer {k + 1}" for k in range(n)], fontsize="small")
        if g is None:
            ax.set_gid("structure:hand")
            ax.set_title("hand-designed structure", fontsize="small")
            continue
        ax.set_gid(f"structure:{g.key}")
        total = g.structures.sum()
        top = str(g.structures.idxmax())
        lines = [draw.wrap(g.name, 40)]
        if twins[g.key]:
            lines.append(draw.wrap("same numbers: " + "; ".join(twins[g.key]), 40))
        lines.append(f"n={g.n} seeds, {int(total)} robots")
        lines.append(
            f"most common ({100 * g.structures[top] / total:.0f} %): {abbreviate(top, task)}"
        )
        ax.set_title("\n".join(lines), fontsize="x-small")
    for ax in axes.flat[len(panels) :]:
        ax.set_visible(False)
    for ax in axes[:, 0]:
        ax.set_ylabel("layer (1 = highest priority)", fontsize="small")
    fig.colorbar(
        image,
        ax=list(axes.flat[: len(panels)]),
        shrink=0.7,
        label="share of robots (%)",
        format=lambda x, _: f"{100 * x:.0f}",
    )
    heading = "Learned structures at the final generation (% of robots)"
    if not learning:
        heading = "No structure-learning runs in these results: the hand-designed structure"
    key = ", ".join(f"{task.abbreviation(b)} = {b}" for b in order)
    heading += "\n" + draw.wrap(key, 120) + draw.all_runs(groups, 120)
    fig.suptitle(heading, fontsize="medium")
    return fig
