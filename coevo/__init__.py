"""coevo: hybrid behaviour co-evolution and structure learning (Farahmand, Nili Ahmadabadi, Lucas,
Araabi), with the paper's multi-robot object-lifting task, as a configurable experiment tool."""

from __future__ import annotations

import hashlib
import os
import sys
import tempfile
from pathlib import Path

__version__ = "0.1.0"

# Modules holding numba functions that are cached. Numba keys a cached function on its own file
# only, so a function calling into an edited helper in another module would load stale code: the
# cache folder is named after a hash of all of them instead. (A task's generated kernel module is
# named after a hash of its own sources: coevo.lifetime.kernel_for.)
_KERNEL_SOURCES = ("kernel.py", "lifetime.py", "tasks", "agent", "evolution")
# Everything that decides a run's numbers: a results folder made by other code is stale.
_SCIENCE_SOURCES = (
    "kernel.py",
    "lifetime.py",
    "experiment.py",
    "streams.py",
    "tasks",
    "agent",
    "evolution",
)


def _digest(names: tuple[str, ...]) -> str:
    here = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for name in names:
        path = here / name
        for file in sorted(path.glob("*.py")) if path.is_dir() else [path]:
            if file.is_file():
                digest.update(file.name.encode() + file.read_bytes())
    return digest.hexdigest()[:12]


def code_digest() -> str:
    """A hash of what runs in coevo's science sources (comments, docstrings and formatting
    aside): results made by other code are recomputed."""
    global _code_digest
    if _code_digest is None:
        from coevo.digest import source_digest

        memo = Path(cache_root()) / "digest-trees.json"
        _code_digest = source_digest(Path(__file__).resolve().parent, _SCIENCE_SOURCES, memo)
    return _code_digest


_code_digest: str | None = None


def cache_root() -> str:
    """coevo's user-writable cache folder (numba's compiled kernels, generated kernel modules), so
    that cached kernels work with a read-only site-packages."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    for root in (os.path.join(base, "coevo"), os.path.join(tempfile.gettempdir(), "coevo-cache")):
        try:
            os.makedirs(root, exist_ok=True)
            if os.access(root, os.W_OK):
                return root
        except OSError:
            continue
    return tempfile.gettempdir()


def _numba_cache_dir() -> str:
    folder = os.path.join(cache_root(), f"numba-{__version__}-{_digest(_KERNEL_SOURCES)}")
    os.makedirs(folder, exist_ok=True)
    return folder


def __getattr__(name: str):
    """``coevo.load(DIR)``: imported on first use, so that ``import coevo`` stays cheap (no
    pandas, no pyarrow)."""
    if name == "load":
        from coevo.analysis.load import load

        return load
    raise AttributeError(f"module 'coevo' has no attribute {name!r}")


if not os.environ.get("NUMBA_CACHE_DIR"):
    os.environ["NUMBA_CACHE_DIR"] = _numba_cache_dir()
    if "numba" in sys.modules:  # numba read its settings already: make it read them again
        from numba.core import config as _numba_config

        _numba_config.reload_config()
