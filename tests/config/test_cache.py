"""The composition cache (coevo.config.composition) is keyed on the whole installation: a cached
composition equals a fresh one, and any edit of coevo's sources, of conf/ or of a task package
makes the next command compose (and expand) again."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from coevo import identity
from coevo.config import compose, compose_many, composition

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def cache_on(tmp_path, monkeypatch):
    monkeypatch.setenv("COEVO_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("COEVO_COMPOSE_CACHE")  # the suite runs with it off
    return tmp_path / "cache" / "compose"


def test_cached_compositions_equal_fresh_ones(cache_on, monkeypatch):
    lists = [
        ["case=hand_learn", "ga.trials=7"],
        ["case=evolve_fixed", "simulator=navigation", "seed=4"],
        ["structure.order=[Stop,SlowDown,HurryUp,DontGoFast,PushMore]", "case=evolve_fixed"],
    ]
    first = compose_many(lists)  # composed by Hydra, then kept
    assert len(list(cache_on.glob("*.json"))) == len(lists)
    monkeypatch.setattr("hydra.compose", None)  # a second call must not need Hydra
    assert compose_many(lists) == first
    monkeypatch.setenv("COEVO_COMPOSE_CACHE", "0")  # off: composed again (and Hydra is gone)
    with pytest.raises(TypeError):
        compose_many(lists)


def test_an_interpolation_is_never_kept(cache_on):
    compose(["ga.trials=${ga.episodes}"])
    assert composition._cache_path(["ga.trials=${ga.episodes}"]) is None
    assert not list(cache_on.glob("*.json"))


def _dry_run(package: Path, cache: Path) -> str:
    env = {k: v for k, v in os.environ.items() if k not in ("COEVO_COMPOSE_CACHE", "PYTHONPATH")}
    env.update(PYTHONPATH=str(package), COEVO_CACHE_DIR=str(cache))
    done = subprocess.run(
        [sys.executable, "-m", "coevo.cli", "sweep", "seeds=0-2", "case=hand_fixed", "--dry-run",
         "--out", "out"],
        env=env, capture_output=True, text=True, cwd=cache.parent,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_an_edited_source_is_never_answered_from_the_cache(tmp_path):
    """Editing desugar_seeds (``hi + 1`` -> ``hi + 2``) shows in the next dry run."""
    copy = tmp_path / "src"
    shutil.copytree(ROOT / "coevo", copy / "coevo", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "conf", copy / "conf")
    cache = tmp_path / "cache"
    assert "0-2" in _dry_run(copy, cache) and "3 absent" in _dry_run(copy, cache)  # cached
    expand = copy / "coevo" / "sweeps" / "grid.py"
    text = expand.read_text()
    assert "hi + 1" in text
    expand.write_text(text.replace("hi + 1", "hi + 2"))
    assert "0-3" in _dry_run(copy, cache)  # not the cached expansion of the old code
    (copy / "conf" / "ga" / "paper.yaml").write_text("trials: 90\n")  # a conf file, too
    assert "ga.trials=90" in _dry_run(copy, cache)


def test_a_task_package_is_part_of_the_key(tmp_path, monkeypatch):
    from coevo import tasks

    folder = tmp_path / "task"
    folder.mkdir()
    (folder / "a.py").write_text("X = 1\n")
    monkeypatch.setattr(tasks, "source_folders", lambda: [folder])
    identity.installation_digest.cache_clear()
    before = identity.installation_digest()
    (folder / "a.py").write_text("X = 2\n")
    identity.installation_digest.cache_clear()
    assert identity.installation_digest() != before
    identity.installation_digest.cache_clear()


def test_coevo_cache_counts_and_clears_coevo_s_code_in_numba_cache_dir(tmp_path, monkeypatch):
    """NUMBA_CACHE_DIR elsewhere: coevo cache counts, and clear removes, the folders numba keeps
    for coevo's sources there, and nothing else of that folder."""
    from numba.core.caching import UserProvidedCacheLocator
    from typer.testing import CliRunner

    import coevo.evolution.pools
    from coevo.cli import app

    numba_dir = tmp_path / "numba"
    monkeypatch.setenv("COEVO_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(numba_dir))
    ours = numba_dir / UserProvidedCacheLocator.get_suitable_cache_subpath(
        coevo.evolution.pools.__file__
    )
    theirs = numba_dir / "theirs_0123"
    for folder in (ours, theirs):
        folder.mkdir(parents=True)
        (folder / "pools.breed-10.py311.1.nbc").write_bytes(bytes(2**20))
    r = CliRunner().invoke(app, ["cache"])
    assert r.exit_code == 0, r.output
    assert (
        f"(of which 1 files, 1.0 MiB of compiled code in NUMBA_CACHE_DIR={numba_dir})" in r.stdout
    )
    r = CliRunner().invoke(app, ["cache", "clear"])
    assert r.exit_code == 0 and "1.0 MiB" in r.stdout
    assert not ours.exists() and theirs.is_dir()
