"""The default config of a case of a task: what ``coevo run case=CASE simulator=TASK`` composes.
Built from the schema alone (its defaults are the only ones; the files of ``conf/`` only pick
groups), so it needs no Hydra: the reference against which a run's variant and folded keys are
named."""

from __future__ import annotations

from functools import cache

from coevo.config.convert import to_dict
from coevo.config.schema import CASES, BehavioursConf, Config, StructureConf
from coevo.errors import ConfigError, TaskError


@cache
def _defaults(case: str, task_name: str) -> dict:
    from coevo import tasks

    if case not in CASES:
        raise ConfigError(f"case={case} is unknown; choose one of: {', '.join(CASES)}")
    task = tasks.get(task_name)
    behaviours, structure = CASES[case]
    config = Config(
        case=case,
        simulator=task.params(),
        behaviours=BehavioursConf(kind=behaviours),
        structure=StructureConf(mode=structure, order=list(task.hand_order)),
    )
    return to_dict(config)


def defaults(case: str, task: str) -> dict:
    """The default config of ``case`` on ``task``, a plain dict (a copy: change it freely).
    ConfigError or TaskError for a case or task coevo does not know."""
    import copy

    return copy.deepcopy(_defaults(case, task))


def shared(case: str, task: str) -> dict:
    """[`defaults`][] without the copy, for readers that change nothing (one a run of a sweep:
    the copy would be most of a resume's cost)."""
    return _defaults(case, task)


def defaults_or_none(case: str, task: str) -> dict | None:
    """[`defaults`][], or None for a case or task that cannot be built here (a plug-in task
    that is not installed)."""
    try:
        return defaults(case, task)
    except (ConfigError, TaskError):
        return None


def key(config: dict) -> tuple[str, str]:
    """What a config's defaults depend on: its case and its task."""
    return config["case"], config["simulator"]["name"]
