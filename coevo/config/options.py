"""Where ``conf/`` is, and the config groups with their options, for ``--help`` without OmegaConf,
numpy or any task: ``case`` from [`coevo.config.schema.CASES`][], ``simulator`` from the tasks."""

from __future__ import annotations

from pathlib import Path

from coevo.errors import ConfigError, TaskError

FILE_GROUPS = ("behaviours", "structure", "ga")  # the groups that are folders of conf/


def conf_dir() -> Path:
    """The ``conf/`` folder: inside the package when installed from a wheel, else the checkout's."""
    here = Path(__file__).resolve().parent.parent
    for candidate in (here / "conf", here.parent / "conf"):
        if (candidate / "config.yaml").is_file():
            return candidate
    raise ConfigError(f"coevo's config folder conf/ was not found next to {here}")


def groups() -> dict[str, list[str]]:
    """Every config group and its options: the case, the simulator (every task coevo can load)
    and the folders of ``conf/``."""
    from coevo import tasks
    from coevo.config.schema import CASES

    files = {g: sorted(p.stem for p in (conf_dir() / g).glob("*.yaml")) for g in FILE_GROUPS}
    return {"case": list(CASES), "simulator": tasks.names(), **files}


def task_of(name: str):
    """The task of ``simulator.name`` (ConfigError, one line, for one coevo cannot load)."""
    from coevo import tasks

    try:
        return tasks.get(name)
    except TaskError as exc:
        raise ConfigError(str(exc)) from None
