"""The numbers do not depend on the machine: a representative set of pins (tests/test_pins.py) in a
fresh process where NumPy may not take its AVX-512 code paths and numba compiles for a generic
x86-64 CPU (its own cache folder), so that every machine also tests what a machine without
AVX-512 computes."""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
# the task constants (tilt thresholds, the trajectory's tilt), the exact search, and a second task
PINS = ("evolve_learn-constants", "evolve_learn-exact", "navigation-evolve_learn")


def avx512_targets() -> list[str]:
    """NumPy's dispatch targets that need AVX-512 (their names change between NumPy versions),
    from NumPy's public introspection."""
    from numpy.lib.introspect import opt_func_info

    names = set()
    for signatures in opt_func_info().values():
        for target in signatures.values():
            names.update(target["available"].split())
    return sorted(n for n in names if n == "X86_V4" or n.startswith("AVX512"))


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="x86-64 only")
def test_pins_hold_without_avx512_and_for_a_generic_cpu(tmp_path):
    env = {
        **os.environ,
        "NPY_DISABLE_CPU_FEATURES": " ".join(avx512_targets()),
        "NUMBA_CPU_NAME": "generic",
        "NUMBA_CACHE_DIR": str(tmp_path / "numba-generic"),
    }
    probe = (
        "import json, numba; from numpy.lib.introspect import opt_func_info; "
        "info = opt_func_info(func_name='arctan', signature='float64')['arctan']['dd']; "
        "print(json.dumps([info['current'], numba.config.CPU_NAME]))"
    )
    seen = subprocess.run(
        [sys.executable, "-W", "ignore", "-c", probe], env=env, capture_output=True, text=True
    )
    current, cpu = json.loads(seen.stdout)
    assert "X86_V4" not in current and "AVX512" not in current, current
    assert cpu == "generic"
    tests = [f"{HERE / 'test_pins.py'}::test_numbers_are_pinned[{name}]" for name in PINS]
    done = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *tests],
        env=env, capture_output=True, text=True,
    )  # fmt: skip
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    assert f"{len(PINS)} passed" in done.stdout, done.stdout[-500:]
