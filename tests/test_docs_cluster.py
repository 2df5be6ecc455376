"""docs/cluster.md as a user types it: its Python scripts parse, and each ``coevo sweep`` command
it shows is one the command line accepts (planned with ``--dry-run``; no scheduler is reached)."""

from __future__ import annotations

import ast
import re
import shlex
from pathlib import Path

from typer.testing import CliRunner

from coevo.cli import app

PAGE = (Path(__file__).resolve().parents[1] / "docs" / "cluster.md").read_text()


def blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", PAGE, re.S)


def test_the_scripts_parse_and_use_the_dask_jobqueue_clusters():
    scripts = blocks("python")
    assert len(scripts) == 2
    for script in scripts:
        ast.parse(script)
    assert "SLURMCluster(" in scripts[0] and "scheduler_address" in scripts[0]
    assert "PBSCluster(" in scripts[1]


def test_every_sweep_command_shown_is_accepted(tmp_path, monkeypatch):
    lines = [line.split("#")[0].strip() for block in blocks("bash") for line in block.splitlines()]
    sweeps = [line for line in lines if line.startswith(".venv/bin/coevo sweep")]
    assert len(sweeps) == 2
    monkeypatch.chdir(tmp_path)
    for line in sweeps:
        line = line.replace('"$(cat scheduler.txt)"', "tcp://127.0.0.1:1")
        args = shlex.split(line)[1:]
        args[args.index("--out") + 1] = str(tmp_path / "outputs")
        assert args[args.index("--backend") + 1] == "dask" and "--scheduler" in args
        result = CliRunner().invoke(app, [*args, "--dry-run"])
        assert result.exit_code == 0, f"{line}: {result.output}"
        assert "120 runs" in result.output
