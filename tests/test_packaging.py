"""The built wheel carries conf/, finds it when installed, caches kernels outside the package."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    pytest.importorskip("hatchling")
    dist = tmp_path_factory.mktemp("dist")
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            str(ROOT),
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(dist),
        ],
        check=True,
    )
    (path,) = dist.glob("coevo-*.whl")
    return path


def test_wheel_contains_the_configs(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    for conf in (ROOT / "conf").rglob("*.yaml"):
        assert f"coevo/conf/{conf.relative_to(ROOT / 'conf').as_posix()}" in names
    assert "coevo/cli/__init__.py" in names and "coevo/kernel/lifetime.tmpl.py" in names
    assert "coevo/analysis/templates/report.html.j2" in names  # coevo report's page


def test_installed_wheel_composes_and_caches_outside_the_package(wheel, tmp_path):
    site = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(site)
    cache = tmp_path / "cache"
    code = (
        "import coevo, coevo.config as c\n"
        "print(c.conf_dir())\n"
        "print(c.compose(['case=hand_fixed'])['case'])\n"
    )
    env = {k: v for k, v in os.environ.items()
           if k not in ("NUMBA_CACHE_DIR", "PYTHONPATH", "COEVO_CACHE_DIR")}  # fmt: skip
    env.update(PYTHONPATH=str(site), XDG_CACHE_HOME=str(cache))
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True,
        check=True,
    )  # fmt: skip
    conf, case = done.stdout.split()
    assert Path(conf) == site / "coevo" / "conf"
    assert case == "hand_fixed"
    compiled = (  # as a command would: the command line points numba at coevo's cache folder
        "from coevo.cli import main\nassert main(['cache']) == 0\n"
        "import numpy as np\nfrom coevo.evolution.pools import Operators, breed\n"
        "breed(np.zeros((3, 2, 2)), np.zeros(3), np.random.default_rng(0),\n"
        "      Operators(1, p_crossover=0.5, p_hard=0.1, p_soft=0.1, soft_scale=0.1,\n"
        "                init_sigma=1.0))\n"
    )
    done = subprocess.run([sys.executable, "-c", compiled], cwd=tmp_path, env=env,
                          capture_output=True, text=True)  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert list((cache / "coevo").rglob("*.nbi")), "numba cache written to coevo's cache folder"
    assert not list(site.rglob("*.nbi")), "nothing written inside the installed package"
