"""The generator of the tasks' compiled kernels: [`module_for`][] writes a task's copy of the
template ``lifetime.tmpl.py`` into coevo's cache folder under a name hashing every source it
compiles, and prunes the task's copies unused for [`PRUNE_AFTER`][] (docs/performance.md)."""

from __future__ import annotations

import contextlib
import importlib.util
import os
import platform
import sys
import time
from importlib.metadata import version
from pathlib import Path
from types import ModuleType

from coevo import cache
from coevo.identity import kernel_digest

TEMPLATE = Path(__file__).resolve().with_name("lifetime.tmpl.py")
TASK_LINE = "import coevo_task_kernel as task  # coevo:task"
PRUNE_AFTER = 7 * 24 * 3600  # seconds without a use after which a task's other kernels go
_modules: dict[str, ModuleType] = {}


def text(task) -> str:
    """The template with the task's kernel module in its task line."""
    template = TEMPLATE.read_text()
    if TASK_LINE not in template:
        raise RuntimeError(f"{TEMPLATE} lost its task line '{TASK_LINE}'")
    return template.replace(TASK_LINE, f"import {task.kernel} as task  # from {TEMPLATE.name}")


def name_of(task) -> str:
    """``coevo_kernel_<task>_<digest>``: the digest of its text and of every file it compiles
    ([`coevo.identity.kernel_digest`][])."""
    return f"coevo_kernel_{task.name}_{kernel_digest(task, text(task))}"


def folder() -> Path:
    return cache.folder("kernels")


def module_for(task) -> ModuleType:
    """The kernel module of ``task``, written (once) and imported."""
    if task.kernel in _modules:
        return _modules[task.kernel]
    name = name_of(task)
    path = folder() / f"{name}.py"
    if not path.exists():
        _write_once(path, text(task))
        prune(task, keep=name)
    with contextlib.suppress(OSError):  # a read-only cache still runs; no use is recorded
        (folder() / f"{name}.used").touch()
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
    sys.modules[name] = module
    spec.loader.exec_module(module)  # type: ignore[union-attr]
    _modules[task.kernel] = module
    return module


def _last_use(stem: str) -> float:
    """When a generated module was last imported (or written, if it never was)."""
    times = []
    for suffix in (".used", ".py"):
        with contextlib.suppress(OSError):
            times.append((folder() / f"{stem}{suffix}").stat().st_mtime)
    return max(times, default=0.0)


def prune(task, keep: str) -> list[Path]:
    """Remove, and return, the files of the task's generated modules other than ``keep`` unused for
    [`PRUNE_AFTER`][], their compiled code included (in ``__pycache__`` or ``NUMBA_CACHE_DIR``)."""
    head = f"coevo_kernel_{task.name}_"
    others = {p.stem for p in folder().glob(f"{head}*.*") if len(p.stem) == len(keep)} - {keep}
    old = {stem for stem in others if time.time() - _last_use(stem) >= PRUNE_AFTER}
    places = [folder()]
    if os.environ.get("NUMBA_CACHE_DIR"):
        places.append(Path(os.environ["NUMBA_CACHE_DIR"]))
    removed = [
        path
        for place in places
        if place.is_dir()
        for path in place.rglob(f"*{head}*")  # its compile lock too, ".<stem>.lock"
        if path.name.lstrip(".").split(".")[0] in old
    ]
    for path in removed:
        path.unlink(missing_ok=True)
    return removed


def _stamp() -> list[str]:
    """What, besides the sources, decides whether numba can load a compiled kernel."""
    numba_env = [os.environ.get(key, "") for key in ("NUMBA_CPU_NAME", "NUMBA_CACHE_DIR")]
    return [version("numba"), sys.version, platform.machine(), *numba_env]


def is_compiled(task) -> bool:
    """Whether ``task``'s kernel was compiled here for these sources and this numba (a hint for
    what to announce: numba decides what it loads)."""
    return cache.read(folder() / f"{name_of(task)}.ready") == _stamp()


def mark_compiled(task, seconds: float | None = None) -> None:
    """Record that ``task``'s kernel is compiled (after a first use), and the ``seconds`` that
    took ([`last_compile`][])."""
    cache.write(folder() / f"{name_of(task)}.ready", _stamp())
    if seconds is not None:
        cache.write(folder() / f"{task.name}.compile-seconds.json", round(seconds, 3))


def last_compile(task) -> float | None:
    """The seconds the last first use of a kernel of ``task`` took here (any version of its
    sources), or None when none was recorded."""
    value = cache.read(folder() / f"{task.name}.compile-seconds.json")
    return float(value) if isinstance(value, int | float) else None


def _write_once(path: Path, source: str) -> None:
    """Create ``path`` with ``source`` unless it exists, never half-written; never rewrite it
    (numba keys its cache on the file's time stamp)."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(source)
    try:
        with contextlib.suppress(FileExistsError):
            os.link(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
