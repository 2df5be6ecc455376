"""Overrides as the user types them (Hydra's grammar: ``key=value``, ``group=option``, ``+key``,
``~key``): the one place that reads their keys, and the checks made before anything composes."""

from __future__ import annotations

import re
from collections.abc import Sequence

from coevo.errors import ConfigError

_PLAIN = re.compile(r"[A-Za-z_][\w.]*=[\w.+-]*")  # key=value with nothing to parse in it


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
