"""The one name of a group of runs (a task, a case and a variant): its label, the keys that tell
it apart from the other groups of its task shown with it, in the terminal, the figures, the
report, the CSVs, ``coevo.load``'s frames and the sweep's table (docs/figures.md, "How runs are
grouped")."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

from coevo.analysis.where import hashable
from coevo.config.convert import flatten, format_value

NOT_VARIANT = {"seed", "case", "simulator.name"}  # identity, not variant keys
_MISSING = object()


class Named(Protocol):
    """What [`labels`][] reads of a group."""

    key: str
    flat: dict
    relevant: dict
    defaults: dict | None


@dataclass
class Member:
    """A group as [`labels`][] sees it, made from one of its configs ([`member`][])."""

    key: str
    flat: dict
    relevant: dict = field(default_factory=dict)
    defaults: dict | None = None


def group_key(case: str, variant: str) -> str:
    """A group's key, unique within a task: ``case`` or ``case [variant]``."""
    return f"{case} [{variant}]" if variant else case


def variant_keys(config: dict, case: str) -> dict[str, Any]:
    """The flattened config without identity keys, and without the keys the case sets itself
    when they have the case's values."""
    from coevo.config import CASES

    flat = {k: v for k, v in flatten(config).items() if k not in NOT_VARIANT}
    kind, mode = CASES.get(case, (None, None))
    for key, own in (("behaviours.kind", kind), ("structure.mode", mode)):
        if flat.get(key) == own:
            flat.pop(key)
    return flat


def ignored_keys(config: dict) -> set[str]:
    """The keys the run's case cannot use (``coevo.config.effective.ignored``)."""
    from coevo.config.effective import ignored

    try:
        return set(ignored(config))
    except (KeyError, TypeError):  # a config of another shape: every key counts
        return set()


def member(case: str, variant: str, config: dict, defaults: dict | None) -> Member:
    """The group of ``case`` and ``variant`` whose runs have ``config`` (but the seed)."""
    flat, skip = variant_keys(config, case), ignored_keys(config)
    relevant = {k: v for k, v in flat.items() if k not in skip}
    return Member(group_key(case, variant), flat, relevant, defaults)


def varying_keys(groups: Sequence[Named], exclude: Iterable[str] = ()) -> list[str]:
    """The config keys that some ``groups`` use with different values, in config order (a key
    only counts where the group's case uses it)."""
    exclude = set(exclude)
    keys = dict.fromkeys(k for g in groups for k in g.relevant)
    return [
        k
        for k in keys
        if k not in exclude
        and len({hashable(g.relevant[k]) for g in groups if k in g.relevant}) > 1
    ]


def is_default(group: Named, key: str) -> bool:
    """Whether the group has the value of its case's defaults for ``key``."""
    if group.defaults is None:
        return False
    return flatten(group.defaults).get(key, _MISSING) == group.flat.get(key)


def labels(groups: Sequence[Named], exclude: Iterable[str] = ()) -> dict[str, str]:
    """Group key -> label over the keys that vary among ``groups`` (except ``exclude``): each
    such key not at the case's default, as ``key=value``; ``defaults`` if none is; ``""`` if no
    key varies."""
    keys = varying_keys(groups, exclude)
    out = {}
    for g in groups:
        parts = [
            f"{k}={format_value(g.relevant[k])}"
            for k in keys
            if k in g.relevant and not is_default(g, k)
        ]
        out[g.key] = ", ".join(parts) if parts else ("defaults" if keys else "")
    return out


def labels_by_task(groups: Sequence[tuple[str, Named]]) -> dict[tuple[str, str], str]:
    """(task, group key) -> label, each group named among the groups of its task."""
    out = {}
    for task in dict.fromkeys(task for task, _ in groups):
        mine = [g for t, g in groups if t == task]
        out.update({(task, key): label for key, label in labels(mine).items()})
    return out


def label_order(label: str) -> tuple:
    """Defaults first, then by the number of keys named, then alphabetically."""
    return (label not in ("", "defaults"), label.count("="), label)
