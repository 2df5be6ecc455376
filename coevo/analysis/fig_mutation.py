"""The mutation rates p_hard (eq 17) and p_soft (eq 18) over generations, for the evolving
groups that breed (not random search, ``ga.method=random``)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from coevo.analysis import draw
from coevo.analysis.groups import Group

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure


def mutation_figure(groups: Sequence[Group]) -> Figure:
    """p_hard and p_soft over generations of one task's breeding groups (a ``same_as`` group named
    on its twin's line): mean over seeds (gid ``p_hard:<key>`` ...; colour: case, style: variant),
    the 95 % bootstrap band (``band_p_hard:<key>`` ...) and the mutation-off marker. Row g is the
    rate that bred generation g (row 1: the initial rates)."""
    from matplotlib.ticker import MaxNLocator

    evolving = [g for g in groups if g.breeds and g.same_as is None]  # random search: no rates
    twins = {g.key: [t.label for t in groups if t.same_as == g.key] for g in evolving}
    styles = {label: i for i, label in enumerate(dict.fromkeys(g.label for g in evolving))}
    fig = draw.figure(figsize=(10, 4.6))
    axes = fig.subplots(1, 2, sharex=True)
    banded = False
    for ax, column, title in zip(
        axes, ("p_hard", "p_soft"), ("hard (eq. 17)", "soft (eq. 18)"), strict=True
    ):
        for g in evolving:
            gens, values = g.generations, g.values[column]
            gid = f"band_{column}:{g.key}"
            banded = draw.band(ax, g, gens, values, gid, step="mid") or banded
            name = g.name + (f" (= {'; '.join(twins[g.key])})" if twins[g.key] else "")
            ax.plot(
                gens,
                values.mean(axis=0),
                color=g.colour,
                linewidth=1.8,
                linestyle=draw.style(styles[g.label]),
                drawstyle="steps-mid",
                gid=f"{column}:{g.key}",
                label=f"{name} (n={g.n}{', 1 run: no band' if g.n == 1 else ''})",
            )
        draw.mark_mutation_off(ax, draw.mutation_offs(evolving))
        ax.set_title(f"{column}: {title} mutation rate", fontsize="medium")
        ax.set_xlabel("generation (rate that bred it)")
        ax.set_ylabel(column)
        ax.set_ylim(bottom=0)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.grid(alpha=0.3)
    if not evolving:
        for ax in axes:
            draw.note(ax, "no evolving runs in these results")
        fig.suptitle("Mutation rates", fontsize="medium")
        return fig
    handles = [h for h in axes[0].get_lines() if not str(h.get_gid()).startswith("mutation_off")]
    offs = draw.mutation_offs(evolving)
    if offs:
        handles.append(draw.mutation_handle(offs))
    draw.legend_below(fig, handles)
    what = "; shaded: 95 % bootstrap CI" if banded else ""
    heading = f"Mutation rates (mean over seeds{what})" + draw.all_runs(groups)
    fig.suptitle(heading, fontsize="medium")
    return fig
