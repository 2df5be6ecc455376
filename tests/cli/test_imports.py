"""What a command loads: a run needs no pandas (its tables are written from their columns) and,
once its config is in the composition cache, no OmegaConf; ``coevo --help`` needs no task and no
config; ``--cfg`` and ``--dry-run`` need no numpy, composed by Hydra or read from the cache; the
console script's exit codes and its output to a full disk."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest


def test_a_run_imports_no_pandas_and_a_cached_one_no_omegaconf(tmp_path: Path, small_overrides):
    code = (
        "import atexit, sys\nfrom coevo.cli import entry\n"
        "heavy = ('pandas', 'omegaconf', 'hydra')\n"
        "atexit.register(lambda: print([m for m in heavy if m in sys.modules]))\n"
        f"sys.argv = ['coevo', 'run', 'case=evolve_learn', *{list(small_overrides)!r}, "
        f"'--out', {str(tmp_path / 'out')!r}, '-q', '--force']\n"
        "entry()\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "COEVO_COMPOSE_CACHE"}  # the cache on
    env["COEVO_CACHE_DIR"] = str(tmp_path / "cache")
    seen = []
    for _ in range(2):  # composed by Hydra and kept, then read from the cache
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
        assert done.returncode == 0, done.stderr
        seen.append(done.stdout.strip().splitlines()[-1])
    assert seen == ["['omegaconf', 'hydra']", "[]"], seen
    assert list(tmp_path.rglob("manifest.json"))


def loaded(args: list[str], modules: tuple[str, ...], env: dict) -> list[str]:
    """Which of ``modules`` the command line has imported by the end of ``coevo ARGS``."""
    code = (
        "import atexit, sys\nfrom coevo.cli import entry\n"
        f"atexit.register(lambda: print([m for m in {modules!r} if m in sys.modules]))\n"
        f"sys.argv = ['coevo', *{args!r}]\nentry()\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr
    return eval(done.stdout.strip().splitlines()[-1])


def test_help_loads_no_task_and_no_config(tmp_path: Path):
    """The config groups of ``run --help`` are found when that help is shown, not on every start
    (the task registry reads the installed packages' entry points: importlib.metadata)."""
    env = {**os.environ, "COEVO_CACHE_DIR": str(tmp_path / "cache")}
    heavy = ("coevo.tasks", "coevo.config.schema", "importlib.metadata", "numpy", "pydantic")
    assert loaded(["--help"], heavy, env) == []
    assert loaded(["--version"], heavy, env) == []


@pytest.mark.parametrize("cached", [False, True])
def test_cfg_and_dry_run_load_no_numpy(tmp_path: Path, cached: bool):
    """A task's description (coevo/tasks/*/__init__.py) imports numpy only where it builds its
    tables, and a job imports its tables' writer only when it runs: printing a config or planning
    a sweep needs neither, whether Hydra composes it or the composition cache has it."""
    env = {k: v for k, v in os.environ.items() if k != "COEVO_COMPOSE_CACHE"}
    env["COEVO_CACHE_DIR"] = str(tmp_path / "cache")
    if not cached:
        env["COEVO_COMPOSE_CACHE"] = "0"
    heavy = ("numpy", "numba", "coevo.results.tables")
    sweep = ["sweep", "seeds=0-2", "simulator=navigation,lifting", "--dry-run",
             "--out", str(tmp_path / "out")]  # fmt: skip
    for _ in range(2 if cached else 1):  # composed and kept, then read from the cache
        assert loaded(["run", "--cfg"], heavy, env) == []
        assert loaded(["run", "simulator=navigation", "--cfg"], heavy, env) == []
        assert loaded(sweep, heavy, env) == []


def test_a_task_is_looked_up_without_numpy():
    code = (
        "import sys\nfrom coevo import tasks\n"
        "[tasks.get(n).params() for n in tasks.names()]\nprint('numpy' in sys.modules)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0 and done.stdout.strip() == "False", done.stderr


def test_the_console_script_freezes_what_is_left_before_the_teardown(tmp_path: Path):
    code = (
        "import atexit, gc, sys\nfrom coevo.cli import entry\n"
        "atexit.register(lambda: print(gc.get_freeze_count() > 0))\n"
        "sys.argv = ['coevo', '--version']\nentry()\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0 and done.stdout.split() == ["coevo", done.stdout.split()[1],
                                                            "True"], done  # fmt: skip


def test_the_console_script_exits_with_the_commands_code(tmp_path: Path) -> None:
    sweep = [
        "sweep", "seeds=0-1", "ga.generations=1", "ga.trials=4", "ga.population=4",
        "ga.episodes=2", "ga.fitness_episodes=1", "simulator.steps=5", "--jobs", "2", "-q",
        "--out", str(tmp_path),
    ]  # fmt: skip
    done = subprocess.run([sys.executable, "-m", "coevo.cli", *sweep], capture_output=True)
    assert done.returncode == 0, done.stderr
    bad = subprocess.run(
        [sys.executable, "-m", "coevo.cli", "run", "case=nope"], capture_output=True, text=True
    )
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1, bad.stderr


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs Linux's /dev/full")
def test_output_to_a_full_disk_is_one_line_not_a_traceback() -> None:
    for args in (["--version"], ["run", "case=hand_fixed", "--cfg"]):
        with open("/dev/full", "w") as full:
            done = subprocess.run(
                [sys.executable, "-m", "coevo.cli", *args], stdout=full, stderr=subprocess.PIPE,
                text=True,
            )  # fmt: skip
        assert done.returncode == 1, done.stderr
        assert done.stderr.strip().splitlines() == ["error: cannot go on: No space left on device"]
