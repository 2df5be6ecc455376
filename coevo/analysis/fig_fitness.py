"""Fig. 3: the mean over seeds of each generation's mean fitness (eq 13), per group, in small
multiples ([`coevo.analysis.groups.facets`][])."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from coevo.analysis import draw
from coevo.analysis.cases import case_label, case_short
from coevo.analysis.groups import Group, Panel, facets, grid

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

TITLE = "Fig. 3: average fitness over generations (mean over seeds)"


def seeds_line(panel: Panel) -> str:
    """How many seeds the lines of a panel have (the usual number, then the exceptions), and
    which lines have no band."""
    counts = [g.n for g in panel.groups]
    usual = max(set(counts), key=lambda n: (counts.count(n), n))
    head = "1 run per line: no band" if usual == 1 else f"n = {usual} seeds per line"
    one_case = len({g.case for g in panel.groups}) == 1
    parts = []
    for g in panel.groups:
        if g.n == usual:
            continue
        line = panel.lines[g.key]
        name = line if one_case and line else " ".join(filter(None, [case_short(g.case), line]))
        parts.append(f"{name}: 1 run, no band" if g.n == 1 else f"{name}: {g.n}")
    return "; ".join([head, *parts])


def fitness_figure(
    groups: Sequence[Group], by: str = "variant", band: str = "ci", title: str | None = None
) -> Figure:
    """Fig. 3 of one task's groups in [`facets`][] panels: per group the mean over seeds of the
    generation mean fitness (gid ``mean:<key>``), a band (``band:<key>``, none for one run; ``ci``:
    95 % bootstrap, ``std``: +-1 s.d.), the mean best trial (``best:<key>``, when every panel has
    one line per case), ``mutation_off:<g>`` lines, each optimum found (``optimum:<path>``)."""
    if band not in ("ci", "std"):
        raise ValueError(f"band must be 'ci' or 'std', not {band!r}")
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from matplotlib.ticker import MaxNLocator

    panels = facets(groups, by)
    rows, cols = grid(len(panels))
    single = len(panels) == 1
    size = (8.0, 5.6) if single else (4.3 * cols + 0.5, 3.2 * rows + 1.6)
    fig = draw.figure(figsize=size)
    same_length = len({g.last for g in groups}) == 1
    # one y scale for all panels, so a case reads across them; by case, each panel its own scale
    axes = fig.subplots(rows, cols, sharey=by != "case", sharex=same_length, squeeze=False)
    draw_best = all(len({g.case for g in p.groups}) == len(p.groups) for p in panels)
    banded = ceilings = False
    for ax, panel in zip(axes.flat, panels, strict=False):
        for g in panel.groups:
            gens, mean = g.generations, g.values["fitness_mean"]
            centre = mean.mean(axis=0)
            banded = draw.band(ax, g, gens, mean, f"band:{g.key}", sd=band == "std") or banded
            ax.plot(
                gens,
                centre,
                color=g.colour,
                linestyle=draw.style(panel.styles[g.key]),
                linewidth=1.8,
                gid=f"mean:{g.key}",
                label=g.name,
            )
            if draw_best:
                best = g.values["fitness_best"].mean(axis=0)
                ax.plot(gens, best, color=g.colour, **BEST_STYLE, gid=f"best:{g.key}")
        ceilings = _draw_optima(ax, panel.groups) or ceilings
        draw.mark_mutation_off(ax, draw.mutation_offs(panel.groups))
        heading = [draw.wrap(panel.title, 60 if single else 48)] if panel.title else []
        ax.set_title("\n".join([*heading, seeds_line(panel)]), fontsize="small")
        ax.set_xlim(0.5, max(g.last for g in panel.groups) + 0.5)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(panels) :]:
        ax.set_visible(False)
    for i, ax in enumerate(axes.flat[: len(panels)]):
        if i // cols == rows - 1 or i + cols >= len(panels):
            ax.set_xlabel("generation")
            ax.xaxis.set_tick_params(labelbottom=True)
        if i % cols == 0:
            ax.set_ylabel(draw.wrap(draw.fitness_label(groups), 60 if single else 40))
    cases = list(dict.fromkeys(g.case for g in groups))
    handles: list = [
        Line2D([], [], color=_colour(groups, c), linewidth=2, label=case_label(c)) for c in cases
    ]
    styles = {}
    for panel in panels:
        for g in panel.groups:
            if panel.lines[g.key]:
                styles.setdefault(panel.styles[g.key], panel.lines[g.key])
    handles += [
        Line2D([], [], color="0.3", linestyle=draw.style(i), linewidth=1.6, label=label)
        for i, label in sorted(styles.items())
    ]
    if draw_best:
        handles.append(Line2D([], [], color="0.3", **BEST_STYLE, label="mean best trial"))
    if ceilings:
        handles.append(
            Line2D([], [], **OPTIMUM_STYLE, label="the optimum of the config (coevo optimum)")
        )
    if banded:
        what = "95 % bootstrap CI of the mean over seeds" if band == "ci" else "±1 s.d. over seeds"
        handles.append(Patch(color="0.3", alpha=0.18, linewidth=0, label=f"shaded: {what}"))
    offs = draw.mutation_offs(groups)
    if offs:
        handles.append(draw.mutation_handle(offs))
    draw.legend_below(fig, handles)
    heading = (title or TITLE) + draw.all_runs(groups)
    fig.suptitle(heading, fontsize="medium")
    return fig


OPTIMUM_STYLE = {"color": "0.1", "linestyle": "-.", "linewidth": 1.1}
BEST_STYLE = {"linestyle": ":", "linewidth": 1.4}  # the mean best trial's dotted line


def optimum_name(optimum: dict) -> str:
    """``optimum, fixed structure 1.146`` or ``optimum, learned (stochastic search) 1.128``."""
    st = (optimum.get("config") or {}).get("structure") or {}
    if st.get("mode") == "fixed":
        kind = "fixed structure"
    else:
        kind = f"learned structure ({st.get('search', 'stochastic')} search)"
    return f"optimum, {kind}: {float(optimum['best_fitness']):.3f}"


def _draw_optima(ax, groups: Sequence[Group]) -> bool:
    """The distinct optima of a panel's groups as horizontal lines with a label at the left edge
    (the highest above its line, the others below); whether there was any."""
    optima = {g.optimum["path"]: g.optimum for g in groups if g.optimum is not None}
    ranked = sorted(optima.values(), key=lambda o: -float(o["best_fitness"]))
    for i, optimum in enumerate(ranked):
        value = float(optimum["best_fitness"])
        ax.axhline(value, **OPTIMUM_STYLE, gid=f"optimum:{optimum['path']}")
        ax.annotate(
            optimum_name(optimum),
            (0.01, value),
            xycoords=("axes fraction", "data"),
            xytext=(0, 2 if i == 0 else -2),
            textcoords="offset points",
            va="bottom" if i == 0 else "top",
            fontsize="x-small",
            color="0.1",
        )
    return bool(ranked)


def _colour(groups: Sequence[Group], case: str) -> str:
    return next(g.colour for g in groups if g.case == case)
