"""``--where KEY=VALUE``: parsing a condition, matching a config value against the text of an
override, and the one-line error for an unknown key."""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable
from typing import Any

import yaml

from coevo.config.convert import format_value
from coevo.errors import AnalysisError


def hashable(value: Any) -> Any:
    """Lists become tuples, so that config values can be grouped and compared."""
    return tuple(hashable(v) for v in value) if isinstance(value, list) else value


def plain(value: Any) -> Any:
    """Tuples back to lists (the inverse of [`hashable`][])."""
    return [plain(v) for v in value] if isinstance(value, tuple) else value


def parse_condition(condition: str) -> tuple[str, str]:
    """``"KEY=VALUE"`` as (key, value); AnalysisError (one line) if malformed."""
    key, sep, value = condition.partition("=")
    key = key.strip()
    if not sep or not key:
        raise AnalysisError(
            f"--where takes KEY=VALUE (e.g. structure.search=exact), got {condition!r}"
        )
    return key, value.strip()


def unknown_key(key: str, columns: Iterable[str], option: str) -> str:
    """The one-line error for an unknown ``key`` of ``option``, with the close matches."""
    close = difflib.get_close_matches(key, [c for c in columns if c != "path"], n=3, cutoff=0.85)
    if close:
        return f"{option}: unknown key '{key}'; did you mean {' or '.join(close)}?"
    return (
        f"{option}: unknown key '{key}'; keys: task, case, variant, seed, code_digest, "
        "coevo_version and the flattened config keys (e.g. structure.search, ga.p_hard)"
    )


def value_matches(actual: Any, text: str) -> bool:
    """Whether a config value equals the value written ``text`` in an override."""
    actual = plain(actual)
    if format_value(actual) == text or (actual is None and text in ("", "null", "None", "~")):
        return True
    try:
        parsed = yaml.safe_load(text)
    except yaml.YAMLError:
        return False
    number = isinstance(actual, int | float) and not isinstance(actual, bool)
    return _same(actual, parsed) or (number and _same_number(actual, text))


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, bool) or isinstance(b, bool):
        return isinstance(a, bool) and isinstance(b, bool) and a == b
    if isinstance(a, int | float) and isinstance(b, int | float):
        return float(a) == float(b) or (math.isnan(float(a)) and math.isnan(float(b)))
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return a == b


def _same_number(a: float, text: str) -> bool:
    try:
        return float(a) == float(text)
    except ValueError:
        return False
