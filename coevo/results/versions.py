"""The versions of what shapes a run's numbers, recorded in every run's manifest and in
``optimum.json`` (docs/results.md): Python and the numeric packages."""

from __future__ import annotations

import functools

# the packages whose versions can change a run's numbers: the kernel's compiler (numba, llvmlite),
# the arrays and draws (numpy), the statistics (scipy, pandas) and the tables (pyarrow)
NUMERIC_PACKAGES = ("numpy", "numba", "llvmlite", "scipy", "pandas", "pyarrow")


@functools.cache
def environment() -> dict[str, str]:
    """``{"python": "3.11.7", "numpy": "2.4.6", ...}``: the interpreter's version and each of
    ``NUMERIC_PACKAGES``' installed version (``"absent"`` for one not installed)."""
    import platform
    from importlib.metadata import PackageNotFoundError, version

    found = {"python": platform.python_version()}
    for name in NUMERIC_PACKAGES:
        try:
            found[name] = version(name)
        except PackageNotFoundError:
            found[name] = "absent"
    return found
