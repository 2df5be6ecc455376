"""The re-evaluated best-so-far (``ga.assess``, docs/method.md §9) over generations, for the
groups whose runs have it."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from coevo.analysis import draw
from coevo.analysis.groups import Group

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure


def assessed(group: Group) -> bool:
    """Whether the group's runs re-evaluated their best sets (every value of ``best_so_far``)."""
    return bool(np.isfinite(group.values["best_so_far"]).all())


def best_figure(groups: Sequence[Group]) -> Figure:
    """For every group with ``best_so_far``: the mean over seeds of the best-so-far re-evaluated
    fitness (solid, gid ``best_so_far:<key>``) with its 95 % bootstrap band over seeds (gid
    ``band_best_so_far:<key>``; none for one run), and the mean of each generation's re-evaluated
    best set (thin dotted, gid ``assessed:<key>``; none under ``ga.incumbent=best_trial``, which
    re-evaluates a set only when the incumbent changes)."""
    from matplotlib.ticker import MaxNLocator

    shown = [g for g in groups if assessed(g)]  # (a twin of the same search without it: none)
    styles = {label: i for i, label in enumerate(dict.fromkeys(g.label for g in shown))}
    fig = draw.figure(figsize=(8.0, 5.0))
    ax = fig.subplots()
    banded, lines = False, []
    for g in shown:
        gens, best = g.generations, g.values["best_so_far"]
        banded = draw.band(ax, g, gens, best, f"band_best_so_far:{g.key}") or banded
        style = draw.style(styles[g.label])
        lines += ax.plot(gens, best.mean(axis=0), color=g.colour, linewidth=1.8, linestyle=style,
                         gid=f"best_so_far:{g.key}", label=f"{g.name} (n={g.n})")  # fmt: skip
        each = g.values["assessed"]
        if np.isfinite(each).all():  # ga.incumbent=best_trial assesses only when it changes
            ax.plot(gens, each.mean(axis=0), color=g.colour, linewidth=0.9, linestyle=":",
                    gid=f"assessed:{g.key}")  # fmt: skip
    ax.set_xlabel("generation")
    ax.set_ylabel("re-evaluated fitness (eq. 13)")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.grid(alpha=0.3)
    if not shown:
        draw.note(ax, "no runs with ga.assess > 0 in these results")
    else:
        draw.legend_below(fig, lines)
    what = "; shaded: 95 % bootstrap CI" if banded else ""
    heading = (
        f"Best so far, re-evaluated on fresh trials (mean over seeds{what}; dotted: each "
        "generation's best set)"
    )
    heading = draw.wrap(heading, 110) + draw.all_runs(groups)
    fig.suptitle(heading, fontsize="medium")
    return fig
