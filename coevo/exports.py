"""Lazy re-exports for a package's ``__init__`` (PEP 562): ``coevo.config.compose`` is
``coevo.config.composition.compose``, imported when first asked for (docs/development.md)."""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable
from typing import Any


def lazy(package: str, names: dict[str, str]) -> tuple[Callable[[str], Any], Callable[[], list]]:
    """``__getattr__`` and ``__dir__`` for ``package`` that take each of ``names`` (name ->
    module: a submodule of the package, or a whole ``coevo.`` name) from it on first use."""

    def __getattr__(name: str) -> Any:
        if name not in names:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        module = names[name]
        return getattr(importlib.import_module(module if module.startswith("coevo.") else
                                               f"{package}.{module}"), name)  # fmt: skip

    def __dir__() -> list:  # the package's own attributes too, as dir() of a module lists them
        return sorted({*vars(sys.modules[package]), *names})

    return __getattr__, __dir__
