"""Overrides as the user types them (Hydra's grammar: ``key=value``, ``group=option``, ``+key``,
``~key``): the one place that reads their keys, and the checks made before anything composes."""

from __future__ import annotations

import re
from collections.abc import Sequence

from coevo.config.options import FILE_GROUPS
from coevo.errors import ConfigError

_PLAIN = re.compile(r"[A-Za-z_][\w.]*=[\w.+-]*")  # key=value with nothing to parse in it
GROUPS = ("case", "simulator", *FILE_GROUPS)  # every config group (docs/configuration.md)
_OPTION = re.compile(r"[A-Za-z_][\w-]*")  # an option name that Hydra reads as a string
_KEYWORDS = {"true", "false", "null", "nan", "inf"}  # words Hydra reads as a bool, null or float


def key_of(override: str) -> str:
    """The key an override sets: ``+a.b=1`` -> ``a.b``, ``~seed`` -> ``seed``."""
    return override.split("=", 1)[0].lstrip("+~")


def value_of(override: str) -> str:
    """What follows the first ``=`` (empty for a deletion such as ``~key``)."""
    return override.split("=", 1)[1] if "=" in override else ""


def check_keys(overrides: Sequence[str]) -> None:
    """ConfigError for an override of Hydra's own settings: coevo composes configs with Hydra's
    Compose API only, so ``hydra.*`` keys and groups would be accepted and do nothing."""
    for o in overrides:
        key = key_of(o)
        if key == "hydra" or key.startswith(("hydra.", "hydra/")):
            raise ConfigError(
                f"'{o}': coevo uses Hydra to compose configs only, so hydra settings have no "
                "effect; the results folder is --out"
            )


def check_groups(overrides: Sequence[str]) -> None:
    """ConfigError unless every override of a config group (``case``, ``simulator``,
    ``behaviours``, ``structure``, ``ga``; docs/configuration.md) names one option: a list, a
    number, true/false, null, an interpolation or a sweep, which Hydra's defaults list would
    trip over, is refused in one line. A dict (``ga={generations: 3}``) sets keys of the group's
    node, as Hydra does; ``~group`` deletes the choice. Plain option names need no parser."""
    given = [o for o in overrides if key_of(o).split("@")[0] in GROUPS]
    words = [value_of(o) for o in given]
    if all(_OPTION.fullmatch(w) and w.lower() not in _KEYWORDS for w in words):
        return
    for o in parse(given):
        group = o.key_or_group.split("@")[0]
        if o.is_delete() and o.value() is None:
            continue
        what = _not_an_option(o, group)
        if what:
            from coevo.config.options import groups

            options = groups().get(group, [])
            raise ConfigError(
                f"'{o.input_line}': {group} takes the name of one of its options, not {what}; "
                f"choose one of: {', '.join(options)}"
            )


def _not_an_option(override, group: str) -> str | None:
    """What a group override's value is when it is not one option name (None when it is)."""
    if override.is_sweep_override():
        return "a sweep (coevo sweep takes a,b or glob(...) of option names, each a run)"
    value = override.value()
    if isinstance(value, dict) and group != "case":
        return None  # keys of the group's node, set as any key=value is
    if isinstance(value, str):
        return "an interpolation" if "${" in value else None
    kinds = {bool: "true/false", int: "a number", float: "a number", list: "a list",
             dict: "a dict", type(None): "null"}  # fmt: skip
    return kinds.get(type(value), type(value).__name__)


def check_single(overrides: Sequence[str]) -> None:
    """ConfigError unless every override sets one value (``run`` and ``optimum`` take no sweep,
    and ``seeds=`` is a sweep axis). Plain ``key=value`` words need no parser."""
    check_keys(overrides)
    for o in overrides:
        if key_of(o) == "seeds":
            raise ConfigError(f"'{o}': seeds= is a sweep axis; use seed=N here")
    if all(_PLAIN.fullmatch(o) for o in overrides):
        return
    for o in parse(overrides):
        if o.is_sweep_override():
            raise ConfigError(
                f"'{o.input_line}' is a sweep; this command takes one value per key (use coevo "
                "sweep)"
            )


def parse(overrides: Sequence[str]) -> list:
    """Hydra's parsed overrides (``hydra.core.override_parser.types.Override``); ConfigError
    (one line) for one Hydra cannot parse."""
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import OverrideParseException

    try:
        return OverridesParser.create().parse_overrides(list(overrides))
    except OverrideParseException as exc:
        raise ConfigError(" ".join(str(exc).split())) from None
