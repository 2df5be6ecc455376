"""coevo: hybrid behaviour co-evolution and structure learning (Farahmand, Nili Ahmadabadi, Lucas,
Araabi, IEEE CEC 2006) as a configurable experiment tool. From Python: ``coevo.run``,
``coevo.sweep`` and ``coevo.load`` ([`coevo.api`][]), imported on first use."""

from __future__ import annotations

from coevo.version import __version__ as __version__

_API = ("run", "sweep", "load")


def __getattr__(name: str):
    if name == "load":
        from coevo.analysis.load import load

        return load
    if name in _API:
        from coevo import api

        return getattr(api, name)
    raise AttributeError(f"module 'coevo' has no attribute {name!r}")


def __dir__() -> list[str]:
    return [*globals(), *_API]
