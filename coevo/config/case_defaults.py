"""The default config of a case of a task: what ``coevo run case=CASE simulator=TASK`` composes,
built from the schema alone (the files of ``conf/`` only pick groups), so without Hydra."""

from __future__ import annotations

import copy
from functools import cache
from typing import cast

from coevo.config.convert import to_dict
from coevo.config.schema import CASES, BehavioursConf, Config, Kind, Mode, StructureConf
from coevo.errors import ConfigError, TaskError


@cache
def shared(case: str, task_name: str) -> dict:
    """[`defaults`][] without the copy, for readers that change nothing (one a run of a sweep:
    the copy would be most of a resume's cost)."""
    from coevo import tasks

    if case not in CASES:
        raise ConfigError(f"case={case} is unknown; choose one of: {', '.join(CASES)}")
    task = tasks.get(task_name)
    behaviours, structure = CASES[case]
    config = Config(
        case=case,
        simulator=task.params(),
        behaviours=BehavioursConf(kind=cast(Kind, behaviours)),
        structure=StructureConf(mode=cast(Mode, structure), order=list(task.hand_order)),
    )
    return to_dict(config)


def defaults(case: str, task: str) -> dict:
    """The default config of ``case`` on ``task``, a plain dict (a copy: change it freely).
    ConfigError or TaskError for a case or task coevo does not know."""
    return copy.deepcopy(shared(case, task))


def defaults_or_none(case: str, task: str) -> dict | None:
    """[`defaults`][], or None for a case or task that cannot be built here (a plug-in task
    that is not installed)."""
    try:
        return defaults(case, task)
    except (ConfigError, TaskError):
        return None
