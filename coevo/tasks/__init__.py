"""The task registry: ``simulator.name`` -> a [`Task`][coevo.tasks.contract.Task], built in
(``BUILTIN``) or from an installed package's entry point in group ``coevo.tasks``
(docs/adding-a-task.md). A look-up imports only the description, never numba."""

from __future__ import annotations

import importlib.util
from importlib.metadata import EntryPoint, entry_points
from pathlib import Path

from coevo.errors import TaskError
from coevo.tasks.contract import SimulatorConf, Task, conformance

BUILTIN = {
    "lifting": "coevo.tasks.lifting:TASK",
    "navigation": "coevo.tasks.navigation:TASK",
}
ENTRY_POINTS = "coevo.tasks"
_registered: dict[str, Task] = {}


def _entry_points() -> dict:
    return {ep.name: ep for ep in entry_points(group=ENTRY_POINTS)}


def names() -> list[str]:
    """Every task coevo can run: built in, registered, and from installed packages."""
    return sorted({*BUILTIN, *_registered, *_entry_points()})


def get(name: str) -> Task:
    """The task called ``name``."""
    if name in _registered:
        return _registered[name]
    found = {} if name in BUILTIN else _entry_points()
    if name not in BUILTIN and name not in found:
        raise TaskError(f"simulator.name={name} is unknown; choose one of: {', '.join(names())}")
    try:
        builtin = EntryPoint(name, BUILTIN[name], ENTRY_POINTS) if name in BUILTIN else None
        task = (builtin or found[name]).load()
    except Exception as exc:  # a broken plug-in: say which, in one line
        raise TaskError(f"task '{name}' cannot be loaded: {type(exc).__name__}: {exc}") from None
    if not isinstance(task, Task) or task.name != name:
        raise TaskError(f"task '{name}' does not load to a coevo Task named '{name}'")
    _registered[name] = task
    return task


def register(task: Task) -> Task:
    """Register a task by hand (tests, notebooks) and return it, if it passes the checks."""
    problems = conformance(task)
    if problems:
        raise TaskError(f"task '{task.name}': {'; '.join(problems)}")
    _registered[task.name] = task
    return task


def source_folders() -> list[Path]:
    """The folder of every task from outside coevo (plug-ins, registered), without importing it."""
    modules = [ep.value.partition(":")[0] for ep in _entry_points().values()]
    modules += [t.params.__module__ for t in _registered.values()]
    folders = set()
    for module in modules:
        try:
            found = importlib.util.find_spec(module)
        except (ImportError, ValueError):
            continue
        if found is not None and found.origin:
            folders.add(Path(found.origin).resolve().parent)
    return sorted(folders)


__all__ = [
    "BUILTIN", "SimulatorConf", "Task", "TaskError", "get", "names", "register", "source_folders",
]  # fmt: skip
