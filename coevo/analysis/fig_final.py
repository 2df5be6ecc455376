"""The final generation's mean fitness of every group at a glance: one row per group, a dot per
seed, the mean over seeds and its 95 % bootstrap interval; groups of a case together, in the case's
colour. Groups with the same numbers seed by seed as an earlier one share its row."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from coevo.analysis import draw
from coevo.analysis.cases import case_label
from coevo.analysis.groups import Group
from coevo.analysis.stats import bootstrap_ci

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

JITTER_SEED = 0  # the vertical spread of the seed dots is fixed, so figures are reproducible
MEAN_MARKER = {"marker": "D", "markeredgecolor": "black", "linestyle": "none"}  # mean over seeds


def final_figure(groups: Sequence[Group], title: str | None = None) -> Figure:
    """One row per group of one task (a group with ``same_as`` is named on its twin's row): the
    per-seed final mean fitness as dots (gid ``seeds:<key>``, x = the values), the mean over seeds
    (gid ``mean:<key>``) and its 95 % percentile bootstrap interval (gid ``ci:<key>``; none for one
    run), with the numbers written at the right."""
    from matplotlib.lines import Line2D

    kept = [g for g in groups if g.same_as is None]
    twins = {g.key: [t.label for t in groups if t.same_as == g.key] for g in kept}
    several = any(g.label for g in kept)  # variants: rows grouped under a case heading
    layout: list[tuple[float, Group | str]] = []
    y = 0.0
    for case in dict.fromkeys(g.case for g in kept):
        if several:
            layout.append((y, case))
            y += 0.9
        for g in (g for g in kept if g.case == case):
            layout.append((y, g))
            y += 1.0 + 0.4 * len(_twin_lines(twins[g.key]))
        y += 0.4 if several else 0.0
    fig = draw.figure(figsize=(9.0, 1.5 + 0.34 * y))
    ax = fig.add_subplot()
    rng = np.random.default_rng(JITTER_SEED)
    ticks, names = [], []

    def write(x: float, y: float, text: str, **kwargs) -> None:  # x in axes, y in data units
        ax.text(x, y, text, transform=ax.get_yaxis_transform(), va="center", **kwargs)

    for pos, item in layout:
        if isinstance(item, str):
            colour = next(g.colour for g in kept if g.case == item)
            write(0.005, pos, case_label(item), fontweight="bold", fontsize="small", color=colour)
            continue
        g = item
        final = g.final()
        jitter = rng.uniform(-0.2, 0.2, size=len(final))
        ax.scatter(
            final, pos + jitter, s=12, color=g.colour, alpha=0.5, linewidths=0, gid=f"seeds:{g.key}"
        )
        mean = float(final.mean())
        if g.n > 1:
            low, high = (float(v) for v in bootstrap_ci(final))
            ax.plot([low, high], [pos, pos], color="black", linewidth=2, gid=f"ci:{g.key}")
            text = f"{mean:.3f} [{low:.3f}, {high:.3f}]  n={g.n}"
        else:
            text = f"{mean:.3f}  (1 run: no CI)"
        ax.plot([mean], [pos], markersize=6, color=g.colour, gid=f"mean:{g.key}", **MEAN_MARKER)
        write(1.01, pos, text, fontsize="small", family="monospace")
        for k, line in enumerate(_twin_lines(twins[g.key])):
            write(1.01, pos + 0.42 * (k + 1), line, fontsize="x-small", color="0.35")
        ticks.append(pos)
        names.append(g.label if several else case_label(g.case))
    ax.set_yticks(ticks, names, fontsize="small")
    ax.set_ylim(y - 0.2, -0.8)
    ax.grid(axis="x", alpha=0.3)
    ks = {g.fitness_episodes for g in groups if g.fitness_episodes is not None}
    last = {g.last for g in groups}
    which = f"generation {min(last)}" if len(last) == 1 else "the final generation"
    ax.set_xlabel(f"mean fitness of {which} (eq. 13), one dot per seed")
    dot = {"marker": "o", "color": "0.5", "alpha": 0.5, "linestyle": "none", "markersize": 4}
    handles = [
        Line2D([], [], color="0.5", label="mean over seeds", **MEAN_MARKER),
        Line2D([], [], color="black", linewidth=2, label="95 % bootstrap CI of the mean"),
        Line2D([], [], label="one seed", **dot),
    ]
    draw.legend_below(fig, handles)
    heading = (title or "Final fitness per group") + draw.all_runs(groups)
    if len(ks) > 1:
        heading += f"\nfitness windows differ: ga.fitness_episodes = {sorted(ks)}"
    fig.suptitle(heading, fontsize="medium")
    return fig


def _twin_lines(labels: list[str]) -> list[str]:
    """The groups with the same numbers as a row, as lines under its numbers."""
    if not labels:
        return []
    return draw.wrap("same numbers: " + "; ".join(labels), 58).splitlines()
