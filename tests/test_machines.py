"""A fresh machine: with an empty cache folder the first sweep compiles the kernel once, says so,
and its runs' seconds exclude the compile; and the numbers do not depend on the machine: a
representative set of pins (tests/test_pins.py) in a fresh process where NumPy may not take its
AVX-512 code paths and numba compiles for a generic x86-64 CPU, so that every machine also tests
what a machine without AVX-512 computes. Both share one fresh cache folder (one compile)."""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import time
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


x86_64 = pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="x86-64 only")
TINY = ["ga.generations=2", "ga.trials=6", "ga.population=4", "ga.episodes=3",
        "ga.fitness_episodes=2", "simulator.steps=15"]  # fmt: skip


@pytest.fixture(scope="module")
def fresh(tmp_path_factory) -> dict[str, str]:
    """The environment of a machine that never ran coevo, without AVX-512, on a generic CPU."""
    cache = tmp_path_factory.mktemp("fresh-cache")
    return {
        **os.environ,
        "COEVO_CACHE_DIR": str(cache),
        "NUMBA_CACHE_DIR": str(cache / "numba"),
        "NPY_DISABLE_CPU_FEATURES": " ".join(avx512_targets()),
        "NUMBA_CPU_NAME": "generic",
    }


def sweep(env: dict[str, str], out: Path, seeds: str) -> tuple[subprocess.CompletedProcess, float]:
    started = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "coevo.cli", "sweep", "case=hand_fixed,hand_learn", f"seeds={seeds}",
         *TINY, "--out", str(out), "--jobs", "2"],
        env=env, capture_output=True, text=True,
    )  # fmt: skip
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    return done, time.perf_counter() - started


@x86_64
def test_a_first_sweep_compiles_once_says_so_and_times_runs_without_it(fresh, tmp_path):
    first, first_wall = sweep(fresh, tmp_path, "0-1")
    said = (first.stdout + first.stderr).count("compiling the lifting kernel once (first use")
    assert said == 1, first.stdout + first.stderr
    seconds = [
        json.loads(m.read_text())["timings"]["seconds"] for m in tmp_path.rglob("manifest.json")
    ]
    assert len(seconds) == 4 and max(seconds) < first_wall / 4, (seconds, first_wall)
    again, again_wall = sweep(fresh, tmp_path, "2-3")  # compiled: loaded, nothing said
    assert "compiling" not in again.stdout + again.stderr
    assert again_wall < first_wall / 2, (again_wall, first_wall)


@x86_64
def test_pins_hold_without_avx512_and_for_a_generic_cpu(fresh):
    env = fresh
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
