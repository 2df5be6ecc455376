"""Reading, comparing and drawing a tree of results (``coevo plot``, ``coevo report``,
``coevo.load``), one concern a module (docs/development.md, "Layout"). Nothing here imports
matplotlib, pandas or scipy at import time of this package."""

from __future__ import annotations

from coevo.errors import AnalysisError

__all__ = ["AnalysisError"]
