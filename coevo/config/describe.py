"""Every key of a config schema with its type, default and meaning (the comment after the field,
``side: float = 1.0  # ...``), read from the dataclasses: for ``coevo tasks NAME`` and the docs."""

from __future__ import annotations

import inspect
import io
import tokenize
from dataclasses import MISSING, dataclass, fields, is_dataclass
from functools import cache
from typing import Any, get_type_hints

from coevo.config.convert import format_value


@dataclass(frozen=True)
class Key:
    """One key of the schema."""

    key: str  # dotted, e.g. ga.adapt.eta
    type: str
    default: str  # as an override writes it
    help: str


@cache
def comments(cls: type) -> dict[str, str]:
    """The trailing comment of each field of a dataclass, by field name (those of its bases
    too); empty where the source cannot be read."""
    out: dict[str, str] = {}
    for klass in reversed(cls.__mro__):
        if not is_dataclass(klass):
            continue
        try:
            source = inspect.getsource(klass)
        except (OSError, TypeError):
            continue
        names, lines = {f.name for f in fields(klass)}, source.splitlines()
        for token in tokenize.generate_tokens(io.StringIO(source).readline):
            line = lines[token.start[0] - 1] if token.type == tokenize.COMMENT else ""
            if ":" in line and (name := line.strip().split(":", 1)[0].strip()) in names:
                out[name] = token.string.lstrip("#").strip()
    return out


def keys(cls: type, prefix: str = "", instance: Any = None) -> list[Key]:
    """Every key of the dataclass ``cls`` (nested ones dotted), with its default, in order."""
    instance = instance if instance is not None else cls()
    hints = get_type_hints(cls)
    help_of = comments(cls)
    out: list[Key] = []
    for f in fields(cls):
        value = getattr(instance, f.name)
        name = f"{prefix}{f.name}"
        if is_dataclass(value):
            out += keys(type(value), f"{name}.", value)
            continue
        default = "(required)" if value is MISSING else format_value(value)
        out.append(Key(name, _type_name(hints.get(f.name)), default, help_of.get(f.name, "")))
    return out


def _type_name(kind: Any) -> str:
    if isinstance(kind, type):
        if hasattr(kind, "__members__"):  # an enum: its values
            return " | ".join(str(m) for m in kind)  # type: ignore[attr-defined]
        return kind.__name__
    return str(kind).replace("typing.", "")
