"""Figures drawn over the cores: the figure jobs of an analysis, each drawn and finished
(saved, or made PNG bytes) in a forked worker ([`coevo.analysis.draw.in_parallel`][])."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from coevo.analysis import draw

FigureJob = Callable[[list[str]], Any]  # draws one figure (None: none), appends its warnings


@dataclass
class FigurePlan:
    """The figures to draw ([`figure_jobs`][coevo.analysis.plot.figure_jobs]), with those
    drawn already (by index)."""

    jobs: list[tuple[str, str, FigureJob]]
    ready: dict[int, Any] = field(default_factory=dict)


def drawn_in_parallel(
    warnings: list[str],
    plan: FigurePlan,
    finish: Callable[[str, Any], Any],
    jobs: int | None = None,
    meanwhile: Callable[[], Any] | None = None,
) -> list[tuple[str, str, Any]]:
    """(stem, task, ``finish(stem, figure)``) for every figure of the plan, in its order, drawn
    and finished in ``jobs`` forked processes ([`coevo.analysis.draw.in_parallel`][], with
    ``meanwhile``); the jobs' warnings are added to ``warnings`` in that order, afterwards."""

    def work(i: int) -> tuple[Any, list[str]]:
        stem, _, job = plan.jobs[i]
        said: list[str] = []
        with draw.quiet():
            fig = plan.ready[i] if i in plan.ready else job(said)
            return (None if fig is None else finish(stem, fig)), said

    done = draw.in_parallel([lambda i=i: work(i) for i in range(len(plan.jobs))], jobs, meanwhile)
    out = []
    for (stem, task, _), (result, said) in zip(plan.jobs, done, strict=True):
        warnings.extend(said)
        if result is not None:
            out.append((stem, task, result))
    return out
