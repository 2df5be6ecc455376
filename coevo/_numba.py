"""numba, loaded without its BLAS probe.

The first compiled call makes numba load its array functions, which probe for a BLAS by importing
``scipy.linalg.cython_blas``: 0.2 s of scipy imports in every process that runs a kernel. No
coevo kernel uses BLAS (no ``np.dot``, ``@`` or ``np.linalg`` in compiled code), so :func:`load`
lets the probe fail fast, and leaves ``scipy.linalg`` importable for everyone else afterwards.
When scipy.linalg is loaded already (a process that analyses too), nothing changes."""

from __future__ import annotations

import sys


def load() -> None:
    """Load numba's array functions with the BLAS probe failing (idempotent)."""
    if "numba.np.arraymath" in sys.modules or "scipy.linalg" in sys.modules:
        return
    sys.modules["scipy.linalg"] = None  # type: ignore[assignment]  # the probe's import fails
    try:
        import numba.np.arraymath  # noqa: F401
    finally:
        if sys.modules.get("scipy.linalg", False) is None:
            del sys.modules["scipy.linalg"]


load()
