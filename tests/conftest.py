"""Shared fixtures: small configs, and one compiled kernel for the whole session (numba caches it
on disk, so later processes and CLI subprocesses load it instead of compiling)."""

from __future__ import annotations

import importlib
import os
import sys
from pathlib import Path

# The suite composes thousands of configs (the property tests): none goes into the user's
# composition cache. tests/config/test_cache.py turns it on where it tests it.
os.environ["COEVO_COMPOSE_CACHE"] = "0"

import numpy as np
import pytest

from coevo import tasks
from coevo.config import compose, to_config

SMALL = [
    "ga.generations=3",
    "ga.trials=8",
    "ga.population=4",
    "ga.episodes=4",
    "ga.fitness_episodes=2",
    "simulator.steps=20",
]


# still smaller, for end-to-end commands (sweeps of several runs, subprocesses)
TINY = [
    "ga.generations=2",
    "ga.trials=6",
    "ga.population=4",
    "ga.episodes=3",
    "ga.fitness_episodes=2",
    "simulator.steps=15",
]


def numeric_versions() -> dict[str, str]:
    """What a manifest's ``versions`` must be here, read from the modules themselves (not from the
    package metadata that coevo reads): Python and the packages that shape a run's numbers."""
    import platform

    import llvmlite
    import numba
    import pandas
    import pyarrow
    import scipy

    modules = {"numpy": np, "numba": numba, "llvmlite": llvmlite, "scipy": scipy,
               "pandas": pandas, "pyarrow": pyarrow}  # fmt: skip
    return {"python": platform.python_version(), **{k: m.__version__ for k, m in modules.items()}}


@pytest.fixture(scope="session")
def small_overrides() -> list[str]:
    return list(SMALL)


def small_config(case: str = "evolve_learn", *extra: str):
    """A tiny, fast, valid config of ``case``."""
    return to_config(compose([f"case={case}", *SMALL, *extra]))


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


CORRIDOR = Path(__file__).resolve().parents[1] / "examples" / "corridor"


@pytest.fixture(scope="module")
def corridor():
    """The worked example task of docs/adding-a-task.md, registered for the module's tests
    (tests/tasks/test_contract.py has its own, installed through an entry point)."""
    sys.path.insert(0, str(CORRIDOR))
    importlib.invalidate_caches()
    task = tasks.register(importlib.import_module("coevo_corridor").TASK)
    yield task
    tasks._registered.pop("corridor", None)
    sys.path.remove(str(CORRIDOR))
