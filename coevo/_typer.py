"""Typer's value coercion, without pydantic for the plain values coevo's options take.

typer 0.2x coerces every command-line value through a pydantic ``TypeAdapter`` built on first
use; importing pydantic and building the adapters costs 60-80 ms of every command (a third of a
``run --cfg``). coevo's options are ``str``, ``int`` (with bounds), ``bool``, ``Path`` and
``list[str]``: :func:`install` has typer take such a value as it is when it is plain (a default,
or a string that is the value: digits for an int, a non-empty path; typer's own path checks
still run), and hand any other value to typer's pydantic coercion, so that every error reads as
typer writes it (tests/test_typer_plain.py compares the two on every option). Where typer's
internals are not the ones this was written against, :func:`install` does nothing.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

_INT = re.compile(r"-?[0-9]{1,18}")


def install() -> bool:
    """Give typer the plain coercion (idempotent); False where typer is not the one expected."""
    try:
        from typer import _coercion, _param_types, core
    except ImportError:
        return False
    build = getattr(core, "build_runtime_param", None)
    base = getattr(_coercion, "RuntimeParam", None)
    check_path = getattr(_param_types, "coerce_cli_path", None)
    if build is None or base is None or check_path is None:
        return False
    if getattr(build, "coevo_plain", False):
        return True
    if not _as_expected(base, check_path):
        return False

    @dataclass(frozen=True)
    class Plain(base):  # type: ignore[misc, valid-type]
        """A value coerced without pydantic when it is plain, by typer's own adapter if not."""

        descriptor: Any = None
        full: list = field(default_factory=list)  # typer's adapter, built when first needed

        def _coerce_value(self, value: Any, param: Any, ctx: Any) -> Any:
            plain = _plain(self.annotation, self.parameter_info, value)
            if plain is not None:
                kind, value = plain
                if kind is Path:  # typer's own checks (exists, resolve_path, ...)
                    value = check_path(
                        value, self.parameter_info, path_type=Path, param=param, ctx=ctx
                    )
                return value
            if not self.full:
                self.full.append(build(self.descriptor))
            return self.full[0]._coerce_value(value, param, ctx)

    def plain_build(descriptor: Any) -> Any:
        info = getattr(descriptor, "parameter_info", None)
        annotation = getattr(descriptor, "annotation", None)
        if (
            annotation not in _KINDS
            or getattr(descriptor, "file_annotation", None) is not None
            or getattr(info, "parser", None) is not None
            or getattr(info, "clamp", False)
        ):
            return build(descriptor)
        return Plain(parameter_info=info, annotation=annotation, descriptor=descriptor)

    plain_build.coevo_plain = True  # type: ignore[attr-defined]
    core.build_runtime_param = plain_build
    return True


_KINDS = (str, int, bool, Path, list[str])


def _as_expected(base: type, check_path: Any) -> bool:
    """Whether typer's coercion classes are the ones this module was written against (typer
    0.29): a dataclass ``RuntimeParam(parameter_info, annotation)`` whose subclasses implement
    ``_coerce_value(value, param, ctx)``, and ``coerce_cli_path(value, info, *, path_type,
    param, ctx)``."""
    import dataclasses
    import inspect

    try:
        names = [f.name for f in dataclasses.fields(base)]
        coerce = list(inspect.signature(base._coerce_value).parameters)
        path = inspect.signature(check_path).parameters
    except (TypeError, ValueError, AttributeError):
        return False
    return (
        names == ["parameter_info", "annotation"]
        and coerce == ["self", "value", "param", "ctx"]
        and {"path_type", "param", "ctx"} <= set(path)
    )


def _plain(annotation: Any, info: Any, value: Any) -> tuple[Any, Any] | None:
    """``(kind, value)`` when ``value`` is plainly one of ``annotation``, else None."""
    if annotation is str:
        return (str, value) if isinstance(value, str) else None
    if annotation is bool:
        return (bool, value) if isinstance(value, bool) else None
    if annotation is int:
        if isinstance(value, int) and not isinstance(value, bool):  # a default
            number = value
        elif isinstance(value, str) and _INT.fullmatch(value):
            number = int(value)
        else:
            return None
        if (info.min is not None and number < info.min) or (
            info.max is not None and number > info.max
        ):
            return None  # out of bounds: typer's message
        return int, number
    if annotation is Path:
        if isinstance(value, Path):  # a default
            return Path, value
        return (Path, Path(value)) if isinstance(value, str) and value else None
    if isinstance(value, list | tuple) and all(isinstance(v, str) for v in value):
        return list, list(value)  # list[str]
    return None
