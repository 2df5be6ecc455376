"""coevo: hybrid behaviour co-evolution and structure learning (Farahmand, Nili Ahmadabadi, Lucas,
Araabi), with the paper's multi-robot object-lifting task, as a configurable experiment tool."""

from __future__ import annotations

import hashlib
import os
import sys
import tempfile
from pathlib import Path

__version__ = "0.1.0"

# Modules whose numba kernels are cached. Numba keys a cached kernel on its own file only, so a
# kernel calling into an edited helper in another module would load stale code: the cache folder
# is named after a hash of all of them instead.
_KERNEL_SOURCES = ("lifetime.py", "tasks/lifting.py", "agent/structure.py", "agent/subsumption.py")


def _numba_cache_dir() -> str:
    """A user-writable numba cache folder, so cached kernels work with a read-only site-packages."""
    here = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for name in _KERNEL_SOURCES:
        path = here / name
        if path.is_file():
            digest.update(path.read_bytes())
    tag = f"numba-{__version__}-{digest.hexdigest()[:12]}"
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    for root in (os.path.join(base, "coevo"), os.path.join(tempfile.gettempdir(), "coevo-cache")):
        folder = os.path.join(root, tag)
        try:
            os.makedirs(folder, exist_ok=True)
            if os.access(folder, os.W_OK):
                return folder
        except OSError:
            continue
    return os.path.join(tempfile.gettempdir(), tag)


if not os.environ.get("NUMBA_CACHE_DIR"):
    os.environ["NUMBA_CACHE_DIR"] = _numba_cache_dir()
    if "numba" in sys.modules:  # numba read its settings already: make it read them again
        from numba.core import config as _numba_config

        _numba_config.reload_config()
