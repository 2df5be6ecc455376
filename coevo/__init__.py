"""coevo: hybrid behaviour co-evolution and structure learning (Farahmand, Nili Ahmadabadi, Lucas,
Araabi, IEEE CEC 2006) as a configurable experiment tool. From Python: ``coevo.run``,
``coevo.sweep`` and ``coevo.load`` ([`coevo.api`][]), imported on first use."""

from __future__ import annotations

from coevo.exports import lazy
from coevo.version import __version__ as __version__

__getattr__, __dir__ = lazy(
    "coevo", {"run": "coevo.api", "sweep": "coevo.api", "load": "coevo.analysis.load"}
)
