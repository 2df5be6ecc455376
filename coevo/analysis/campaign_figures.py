"""The figures of a campaign (docs/figures.md, "Claims statistics"): learning curves against robot
steps in small multiples, COCO's fixed-target ECDFs and rliable's performance profiles, each
from a tidy frame. Every view is three functions: ``*_data`` (the numbers, a DataFrame),
``*_figure`` (those numbers drawn, artists tagged by gid) and the view itself (one PNG)."""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from coevo.analysis import claims_stats, draw
from coevo.analysis.groups import grid
from coevo.analysis.stats import bootstrap_ci
from coevo.errors import AnalysisError
from coevo.results import write_atomic

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

COLUMNS = ("task", "method", "seed", "generation", "robot_steps", "fitness_mean", "best_so_far")
SCORE_COLUMNS = ("task", "method", "seed", "score")
STATISTICS = {"fitness_mean": "mean fitness", "best_so_far": "best so far"}
FRACTIONS = (0.90, 0.95, 0.98, 0.99)
DPI = 150
CONTEXT = {"color": "0.82", "linewidth": 0.8, "zorder": 1}  # the other methods, behind
TAUS = 101  # thresholds of a performance profile, besides the scores themselves


def _checked(frame: pd.DataFrame, columns: Sequence[str], statistic: str | None = None) -> None:
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise AnalysisError(f"the frame lacks the columns {missing} (it needs {list(columns)})")
    if frame.empty:
        raise AnalysisError("the frame holds no rows")
    if statistic is not None and statistic not in STATISTICS:
        raise AnalysisError(f"statistic must be one of {list(STATISTICS)}, not {statistic!r}")


def _order(values: pd.Series) -> list:
    return list(dict.fromkeys(values))


def method_styles(methods: Sequence[Hashable]) -> dict[Hashable, dict[str, Any]]:
    """A colour and line style a method, the same in every view: matplotlib's ten tab10
    colours, then the same colours again with the next line style of
    [`coevo.analysis.draw.STYLES`][]."""
    from matplotlib import colormaps

    colours = colormaps["tab10"].colors
    return {
        m: {"color": colours[i % len(colours)], "linestyle": draw.style(i // len(colours))}
        for i, m in enumerate(methods)
    }


def _runs(rows: pd.DataFrame, statistic: str) -> list[tuple[np.ndarray, np.ndarray]]:
    """(robot steps, values) of every seed with a value, by generation."""
    out = []
    for seed, run in rows.groupby("seed", sort=True):
        run = run.sort_values("generation")
        steps, values = run["robot_steps"].to_numpy(float), run[statistic].to_numpy(float)
        if np.isnan(values).all():
            continue
        if (np.diff(steps) < 0).any():
            where = f"task {run['task'].iloc[0]!r}, method {run['method'].iloc[0]!r}, seed {seed!r}"
            raise AnalysisError(
                f"robot_steps must not fall from one generation to the next: {where}"
            )
        out.append((steps, values))
    return out


def on_grid(runs: Sequence[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """(grid, values (seeds, grid)): every seed's value at each robot-steps count that any seed
    reached, within the range all seeds cover: the value of its last generation at or below
    it. Seeds that spend the same steps per generation are simply aligned by generation."""
    lo, hi = max(s[0] for s, _ in runs), min(s[-1] for s, _ in runs)
    steps = np.unique(np.concatenate([s for s, _ in runs]))
    steps = steps[(steps >= lo) & (steps <= hi)]
    return steps, np.array([v[np.searchsorted(s, steps, side="right") - 1] for s, v in runs])


def curves_data(frame: pd.DataFrame, statistic: str = "fitness_mean") -> pd.DataFrame:
    """Per task and method, the mean over seeds of ``statistic`` against robot steps
    ([`on_grid`][]), with its 95 % percentile bootstrap band (``low``, ``high``:
    [`coevo.analysis.stats.bootstrap_ci`][], NaN for one seed) and ``seeds``; a method without
    values (``best_so_far`` all NaN) has no rows."""
    _checked(frame, COLUMNS, statistic)
    parts = []
    for (task, method), rows in frame.groupby(["task", "method"], sort=False):
        runs = _runs(rows, statistic)
        if not runs:
            continue
        steps, values = on_grid(runs)
        low, high = bootstrap_ci(values)
        parts.append(
            pd.DataFrame(
                {"task": task, "method": method, "robot_steps": steps, "mean": values.mean(0)}
                | {"low": low, "high": high, "seeds": len(runs)}
            )
        )
    columns = ["task", "method", "robot_steps", "mean", "low", "high", "seeds"]
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=columns)


def curves_figure(
    data: pd.DataFrame, tasks: Sequence[Hashable], methods: Sequence[Hashable], statistic: str
) -> Figure:
    """[`curves_data`][] in small multiples: a block of panels a task, a panel a method (shared
    axes within a task), its mean (gid ``mean:<task>:<method>``) and band
    (``band:<task>:<method>``) over the other methods' means in grey."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    styles = method_styles(methods)
    rows, cols = grid(len(methods))
    fig = draw.figure(figsize=(2.9 * cols + 0.6, 2.2 * rows * len(tasks) + 1.2))
    axes = fig.subplots(rows * len(tasks), cols, squeeze=False)
    for t, task in enumerate(tasks):
        block = axes[t * rows : (t + 1) * rows].flat
        mine = data[data["task"] == task]
        lines = {m: d for m, d in mine.groupby("method", sort=False)}
        for i, (ax, method) in enumerate(zip(block, methods, strict=False)):
            if i:
                ax.sharex(axes[t * rows, 0])
                ax.sharey(axes[t * rows, 0])
            for other, d in lines.items():
                if other != method:
                    ax.plot(d["robot_steps"], d["mean"], **CONTEXT)
            d = lines.get(method)
            if d is None:
                draw.note(ax, f"no {statistic}")
                ax.set_title(str(method), fontsize="small")
            else:
                colour = styles[method]["color"]
                x = d["robot_steps"].to_numpy()
                ax.fill_between(
                    x, d["low"], d["high"], color=colour, alpha=0.2, linewidth=0,
                    gid=f"band:{task}:{method}", zorder=2,
                )  # fmt: skip
                ax.plot(x, d["mean"], color=colour, linewidth=1.8, gid=f"mean:{task}:{method}")
                ax.set_title(f"{method} (n = {int(d['seeds'].iloc[0])})", fontsize="small")
            ax.grid(alpha=0.3)
            ax.tick_params(labelsize="x-small")
            if i % cols == 0:
                ax.set_ylabel(draw.wrap(f"{task}: {STATISTICS[statistic]}", 28), fontsize="small")
            if i + cols >= len(methods):
                ax.set_xlabel("robot steps", fontsize="small")
        for ax in list(block)[len(methods) :]:
            ax.set_visible(False)
    handles = [
        Patch(
            color="0.3", alpha=0.2, linewidth=0, label="95 % bootstrap CI of the mean over seeds"
        ),
        Line2D([], [], **CONTEXT, label="the other methods' means"),
    ]
    draw.legend_below(fig, handles)
    fig.suptitle(f"{STATISTICS[statistic]} against robot steps: mean over seeds", fontsize="medium")
    return fig


def curves(frame: pd.DataFrame, path: Path | str, statistic: str = "fitness_mean") -> Path:
    """The learning curves of a campaign ([`curves_figure`][] of [`curves_data`][]) as a PNG at
    ``path``; returns it."""
    with draw.quiet():
        data = curves_data(frame, statistic)
        fig = curves_figure(data, _order(frame["task"]), _order(frame["method"]), statistic)
        return _write(fig, path)


def _ceilings(ceiling: Mapping[Hashable, float], tasks: Sequence[Hashable]) -> dict:
    """The tasks with a finite positive ceiling, in order: only those have percentage views."""
    return {
        t: float(ceiling[t]) for t in tasks if t in ceiling and 0 < float(ceiling[t]) < math.inf
    }


def fixed_target_data(
    frame: pd.DataFrame,
    ceiling: Mapping[Hashable, float],
    fractions: Sequence[float] = FRACTIONS,
    statistic: str = "fitness_mean",
) -> pd.DataFrame:
    """For every task with a ceiling, fraction and method: the fixed-target ECDF
    ([`coevo.analysis.claims_stats.fixed_target_ecdf`][]) over seeds of the robot steps each
    needs to reach ``fraction * ceiling`` ([`steps_to_target`][coevo.analysis.claims_stats.
    steps_to_target]), at every robot-steps count of the task (``budget``)."""
    _checked(frame, COLUMNS, statistic)
    parts = []
    for task, target_of in _ceilings(ceiling, _order(frame["task"])).items():
        rows = frame[frame["task"] == task]
        budgets = np.unique(rows["robot_steps"].to_numpy(float))
        for fraction in fractions:
            target = fraction * target_of
            for method, mine in rows.groupby("method", sort=False):
                steps = [
                    claims_stats.steps_to_target(v, s, target) for s, v in _runs(mine, statistic)
                ]
                if not steps:
                    continue
                ecdf = claims_stats.fixed_target_ecdf(steps, budgets)
                parts.append(
                    pd.DataFrame(
                        {"task": task, "fraction": fraction, "target": target, "method": method}
                        | {"budget": budgets, "ecdf": ecdf, "seeds": len(steps)}
                    )
                )
    columns = ["task", "fraction", "target", "method", "budget", "ecdf", "seeds"]
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=columns)


def fixed_target_figure(
    data: pd.DataFrame, tasks: Sequence[Hashable], methods: Sequence[Hashable], statistic: str
) -> Figure:
    """[`fixed_target_data`][]: a row a task, a panel a fraction, each method's ECDF as steps
    (gid ``ecdf:<task>:<fraction>:<method>``), the legend below the panels."""
    from matplotlib.lines import Line2D

    styles = method_styles(methods)
    fractions = _order(data["fraction"])
    if not tasks or not fractions:
        return _empty("no task has a ceiling: no fixed-target view")
    fig = draw.figure(figsize=(3.2 * len(fractions) + 0.6, 2.6 * len(tasks) + 1.6))
    axes = fig.subplots(len(tasks), len(fractions), squeeze=False, sharey=True)
    for r, task in enumerate(tasks):
        for c, fraction in enumerate(fractions):
            ax = axes[r, c]
            mine = data[(data["task"] == task) & (data["fraction"] == fraction)]
            for method, d in mine.groupby("method", sort=False):
                ax.step(
                    d["budget"], d["ecdf"], where="post", linewidth=1.4, **styles[method],
                    gid=f"ecdf:{task}:{fraction}:{method}",
                )  # fmt: skip
            target = mine["target"].iloc[0] if len(mine) else math.nan
            ax.set_title(f"{task}: {fraction:.0%} of the ceiling ({target:.4g})", fontsize="small")
            ax.set_ylim(-0.02, 1.02)
            ax.grid(alpha=0.3)
            ax.tick_params(labelsize="x-small")
            ax.set_xlabel("robot steps (budget)", fontsize="small")
            if c == 0:
                ax.set_ylabel("share of seeds at the target", fontsize="small")
    handles = [Line2D([], [], linewidth=1.6, **styles[m], label=str(m)) for m in methods]
    draw.legend_below(fig, handles, title="method")
    fig.suptitle(
        f"fixed-target ECDF: the robot steps a seed's {STATISTICS[statistic]} needs to reach "
        "a fraction of the task's ceiling",
        fontsize="medium",
    )
    return fig


def fixed_target(
    frame: pd.DataFrame,
    ceiling: Mapping[Hashable, float],
    path: Path | str,
    fractions: Sequence[float] = FRACTIONS,
    statistic: str = "fitness_mean",
) -> Path:
    """The fixed-target view ([`fixed_target_figure`][] of [`fixed_target_data`][]) as a PNG
    at ``path``; a task without a ceiling is left out. Returns ``path``."""
    with draw.quiet():
        data = fixed_target_data(frame, ceiling, fractions, statistic)
        tasks = list(_ceilings(ceiling, _order(frame["task"])))
        fig = fixed_target_figure(data, tasks, _order(frame["method"]), statistic)
        return _write(fig, path)


def profiles_data(final_scores: pd.DataFrame, ceiling: Mapping[Hashable, float]) -> pd.DataFrame:
    """For every task with a ceiling and method: the performance profile
    ([`coevo.analysis.claims_stats.performance_profile`][]) of ``score / ceiling`` over the
    runs, at ``tau`` from min(0, lowest) to max(1, highest) in 100 steps and at every score."""
    _checked(final_scores, SCORE_COLUMNS)
    parts = []
    for task, top in _ceilings(ceiling, _order(final_scores["task"])).items():
        rows = final_scores[final_scores["task"] == task]
        share = rows["score"].to_numpy(float) / top
        if not np.isfinite(share).all():
            raise AnalysisError(
                f"the scores of task {task!r} hold NaN or inf: every run needs a final score"
            )
        lo, hi = min(0.0, np.nanmin(share)), max(1.0, np.nanmax(share))
        taus = np.unique(np.concatenate([np.linspace(lo, hi, TAUS), share]))
        for method, mine in rows.groupby("method", sort=False):
            profile = claims_stats.performance_profile(mine["score"].to_numpy(float) / top, taus)
            parts.append(
                pd.DataFrame(
                    {"task": task, "method": method, "tau": taus, "profile": profile}
                    | {"runs": len(mine)}
                )
            )
    columns = ["task", "method", "tau", "profile", "runs"]
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=columns)


def profiles_figure(
    data: pd.DataFrame, tasks: Sequence[Hashable], methods: Sequence[Hashable]
) -> Figure:
    """[`profiles_data`][]: a panel a task, each method's profile as steps (gid
    ``profile:<task>:<method>``), the legend below the panels."""
    from matplotlib.lines import Line2D

    if not tasks:
        return _empty("no task has a ceiling: no performance profile")
    styles = method_styles(methods)
    rows, cols = grid(len(tasks), most=3)
    fig = draw.figure(figsize=(4.2 * cols + 0.6, 3.2 * rows + 1.6))
    axes = fig.subplots(rows, cols, squeeze=False, sharey=True)
    for ax, task in zip(axes.flat, tasks, strict=False):
        for method, d in data[data["task"] == task].groupby("method", sort=False):
            ax.step(
                d["tau"], d["profile"], where="post", linewidth=1.4, **styles[method],
                gid=f"profile:{task}:{method}",
            )  # fmt: skip
        ax.set_title(str(task), fontsize="small")
        ax.set_xlabel("tau: final score as a fraction of the ceiling", fontsize="small")
        ax.set_ylabel("share of runs with score > tau", fontsize="small")
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(tasks) :]:
        ax.set_visible(False)
    handles = [Line2D([], [], linewidth=1.6, **styles[m], label=str(m)) for m in methods]
    draw.legend_below(fig, handles, title="method")
    fig.suptitle("performance profiles of the final score (rliable)", fontsize="medium")
    return fig


def profiles(
    final_scores: pd.DataFrame, ceiling: Mapping[Hashable, float], path: Path | str
) -> Path:
    """The performance profiles ([`profiles_figure`][] of [`profiles_data`][]) as a PNG at
    ``path``; a task without a ceiling is left out. Returns ``path``."""
    with draw.quiet():
        data = profiles_data(final_scores, ceiling)
        tasks = list(_ceilings(ceiling, _order(final_scores["task"])))
        fig = profiles_figure(data, tasks, _order(final_scores["method"]))
        return _write(fig, path)


def _empty(text: str) -> Figure:
    fig = draw.figure(figsize=(5.0, 2.0))
    ax = fig.add_subplot()
    ax.set_axis_off()
    draw.note(ax, text)
    return fig


def _write(fig: Figure, path: Path | str) -> Path:
    """``fig`` as a PNG at ``path``, atomically, with reproducible bytes
    ([`coevo.analysis.draw.lay_out`][], [`coevo.analysis.draw.PNG`][])."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    bbox = draw.lay_out(fig, DPI)
    write_atomic(
        path, lambda tmp: fig.savefig(tmp, format="png", dpi=DPI, bbox_inches=bbox, **draw.PNG)
    )
    return path
