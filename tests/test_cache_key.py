"""Numba keys a cached function on its own file only; coevo must never load a stale compiled
kernel after any source the kernel compiles has changed. The numba cache folder is named after a
hash of every module holding cached numba code, and each task's generated kernel module after a
hash of the sources it compiles."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from coevo import tasks
from coevo.lifetime import _kernel_sources

ROOT = Path(__file__).resolve().parents[1]
PROBE = "import os, coevo; print(os.environ['NUMBA_CACHE_DIR'])"


def cache_dir(package_root: Path, tmp: Path) -> str:
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "PYTHONPATH")}
    env.update(PYTHONPATH=str(package_root), XDG_CACHE_HOME=str(tmp / "cache"))
    done = subprocess.run(
        [sys.executable, "-c", PROBE], env=env, cwd=tmp, capture_output=True, text=True, check=True
    )
    return Path(done.stdout.strip()).name


@pytest.mark.parametrize(
    "source",
    ["kernel.py", "agent/structure.py", "agent/subsumption.py", "tasks/navigation_kernel.py"],
)
def test_the_numba_cache_folder_changes_with_every_kernel_source(tmp_path, source):
    copy = tmp_path / "src"
    shutil.copytree(ROOT / "coevo", copy / "coevo", ignore=shutil.ignore_patterns("__pycache__"))
    before = cache_dir(copy, tmp_path)
    with open(copy / "coevo" / source, "a") as f:
        f.write("\nEDITED = 1\n")
    assert cache_dir(copy, tmp_path) != before


def test_a_task_kernel_hashes_the_agent_modules_and_its_own_folder():
    names = {p.relative_to(ROOT / "coevo").as_posix() for p in _kernel_sources(
        tasks.get("navigation").kernel
    )}  # fmt: skip
    assert {"agent/structure.py", "agent/subsumption.py", "tasks/navigation/kernel.py"} <= names
    assert "tasks/navigation/__init__.py" in names  # everything beside the task's kernel module
    assert "tasks/lifting/kernel.py" not in names  # but not another task's


def test_the_generated_kernel_name_follows_its_sources(tmp_path, monkeypatch):
    import coevo.lifetime as lt

    helper = tmp_path / "helper.py"
    helper.write_text("X = 1\n")
    monkeypatch.setattr(lt, "_kernel_sources", lambda module: [helper])
    monkeypatch.setattr(lt, "_kernels", {})
    monkeypatch.setattr(lt, "_kernels_dir", lambda: tmp_path)
    task = tasks.get("lifting")
    first = lt.kernel_for(task).__name__
    monkeypatch.setattr(lt, "_kernels", {})
    helper.write_text("X = 2\n")
    second = lt.kernel_for(task).__name__
    assert first != second and first.startswith("coevo_kernel_lifting_")
    assert {p.stem for p in tmp_path.glob("coevo_kernel_*.py")} == {first, second}
