"""Reading, comparing and drawing a tree of results (``coevo plot``, ``coevo report``,
``coevo.load``). One concern a module:

- :mod:`~coevo.analysis.load`: ``load(DIR)``, tidy pandas frames of a whole tree of run folders,
  and ``--where`` filters;
- :mod:`~coevo.analysis.cases`: the paper's cases: order, names, labels, colours (the one place);
- :mod:`~coevo.analysis.groups`: runs grouped by task, case and variant; labels naming only what
  varies; facets;
- :mod:`~coevo.analysis.stats`: bootstrap intervals, the summary, the pairwise tests within
  families;
- :mod:`~coevo.analysis.fig_fitness`, :mod:`~coevo.analysis.fig_final`,
  :mod:`~coevo.analysis.fig_structures`, :mod:`~coevo.analysis.fig_mutation`: one figure each
  (the trajectory figure is the task's own: ``Task.figure``);
- :mod:`~coevo.analysis.plot`: what ``coevo plot`` does, from a folder to files;
  :mod:`~coevo.analysis.outdir` its figures folder (stale figures of an earlier plot);
  :mod:`~coevo.analysis.parallel` the figures drawn over the cores;
- :mod:`~coevo.analysis.terminal`: the summary printed in the terminal;
- :mod:`~coevo.analysis.report`: the self-contained HTML page of ``coevo report``.

Nothing here imports matplotlib, pandas or scipy at import time of this package."""

from __future__ import annotations

from coevo.errors import AnalysisError

__all__ = ["AnalysisError"]
