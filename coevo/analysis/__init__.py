"""Reading, comparing and drawing a tree of results (``coevo plot``, ``coevo report``,
``coevo.load``). One concern a module:

- [`load`][coevo.analysis.load]: ``load(DIR)``, tidy pandas frames of a whole tree of run folders,
  and ``--where`` filters;
- [`cases`][coevo.analysis.cases]: the paper's cases: order, names, labels, colours (the one place);
- [`groups`][coevo.analysis.groups]: runs grouped by task, case and variant; labels naming only what
  varies; facets;
- [`stats`][coevo.analysis.stats]: bootstrap intervals, the summary, the pairwise tests within
  families;
- [`fig_fitness`][coevo.analysis.fig_fitness], [`fig_final`][coevo.analysis.fig_final],
  [`fig_structures`][coevo.analysis.fig_structures], [`fig_mutation`][coevo.analysis.fig_mutation]:
  one figure each
  (the trajectory figure is the task's own: ``Task.figure``);
- [`plot`][coevo.analysis.plot]: what ``coevo plot`` does, from a folder to files;
  [`outdir`][coevo.analysis.outdir] its figures folder (stale figures of an earlier plot);
  [`parallel`][coevo.analysis.parallel] the figures drawn over the cores;
- [`terminal`][coevo.analysis.terminal]: the summary printed in the terminal;
- [`report`][coevo.analysis.report]: the self-contained HTML page of ``coevo report``.

Nothing here imports matplotlib, pandas or scipy at import time of this package."""

from __future__ import annotations

from coevo.errors import AnalysisError

__all__ = ["AnalysisError"]
