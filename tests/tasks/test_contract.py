"""The task contract: every task passes the same conformance check; a task in another installed
package (the worked example ``examples/corridor``) registers through the ``coevo.tasks`` entry point
and runs the four cases through the same run/sweep path, in process and from the CLI."""

from __future__ import annotations

import importlib
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import SMALL

from coevo import tasks
from coevo.config import ConfigError, compose, to_config
from coevo.tasks.check import check_task
from coevo.tasks.contract import conformance

ROOT = Path(__file__).resolve().parents[2]
CORRIDOR = ROOT / "examples" / "corridor"
CASES = ("evolve_learn", "evolve_fixed", "hand_learn", "hand_fixed")


def install_entry_point(site: Path) -> None:
    """What ``pip install examples/corridor`` leaves for importlib.metadata: a dist-info with the
    package's entry points (the package itself is found on CORRIDOR)."""
    info = site / "coevo_corridor-0.1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: coevo-corridor\nVersion: 0.1.0\n")
    (info / "entry_points.txt").write_text("[coevo.tasks]\ncorridor = coevo_corridor:TASK\n")


@pytest.fixture(scope="module")
def corridor(tmp_path_factory):
    site = tmp_path_factory.mktemp("site")
    install_entry_point(site)
    sys.path[:0] = [str(site), str(CORRIDOR)]
    importlib.invalidate_caches()
    yield site
    sys.path.remove(str(site))
    sys.path.remove(str(CORRIDOR))
    tasks._registered.pop("corridor", None)


@pytest.mark.parametrize("name", sorted(tasks.BUILTIN))
def test_builtin_tasks_conform(name):
    assert check_task(tasks.get(name)) == []


def test_tasks_check_says_what_it_is_doing():
    """``coevo tasks NAME --check`` may compile a kernel: it says what it checks first."""
    from typer.testing import CliRunner

    from coevo.cli import app

    r = CliRunner().invoke(app, ["tasks", "navigation", "--check"])
    assert r.exit_code == 0, r.output
    first = r.stderr.splitlines()[0]
    assert first.startswith("checking navigation: its description and modules, then its kernel")


def test_the_entry_point_task_is_found_and_conforms(corridor):
    assert "corridor" in tasks.names()
    task = tasks.get("corridor")
    assert task.params.__module__ == "coevo_corridor"
    assert check_task(task) == []


def test_conformance_catches_a_broken_description():
    from dataclasses import replace

    lifting = tasks.get("lifting")
    assert conformance(replace(lifting, hand_order=lifting.hand_order[:-1]))
    shown = replace(lifting.presentation, actions=("only one",))
    assert conformance(replace(lifting, presentation=shown))
    bad_map = replace(lifting, state_of_percept=lambda p: np.full((5, 72), 9))
    assert any("outside" in p for p in conformance(bad_map))
    with pytest.raises(tasks.TaskError, match="hand_order"):
        tasks.register(replace(lifting, name="broken", hand_order=()))


def test_conformance_checks_the_pieces_of_q_learning():
    """Own rewards one row a behaviour and one column a reward term, 0/1 applicability of the
    activity tables' shape, the terms written by the kernel and the reference (§10)."""
    from dataclasses import replace

    lifting = tasks.get("lifting")
    wide = replace(lifting, own_reward=lambda p: np.ones((5, 4)))
    assert conformance(wide) == ["own_reward must be a finite array of shape (5, 5)"]
    alone = replace(lifting, reward_terms=())
    assert conformance(alone) == ["reward_terms and own_reward go together: give both or neither"]
    bad = replace(lifting, applicable=lambda p: np.full((5, 6), 2))
    assert conformance(bad) == ["applicable must be a 0/1 array of shape (5, 6)"]
    assert conformance(replace(lifting, own_reward=None, reward_terms=(), applicable=None)) == []
    nothing = replace(lifting, kernel="coevo.tasks.lifting.figure")
    assert "coevo.tasks.lifting.figure has no step_terms(), which reward_terms needs" in (
        check_task(nothing, trials=1, episodes=1)
    )


def test_an_unknown_task_is_one_line():
    with pytest.raises(ConfigError, match="unknown option 'nowhere' for simulator"):
        compose(["simulator=nowhere"])
    with pytest.raises(tasks.TaskError, match=r"simulator\.name=nowhere is unknown"):
        tasks.get("nowhere")


@pytest.mark.parametrize("case", CASES)
def test_the_entry_point_task_runs_the_four_cases(corridor, case):
    from coevo.experiment import run

    cfg = to_config(compose(["simulator=corridor", f"case={case}", *SMALL]))
    assert cfg.simulator.length == 12
    assert cfg.structure.order == ["Hold", "Back", "Forward", "Dash"]
    result = run(cfg)
    assert len(result.generations) == 3
    assert {"ind_Dash", "ind_Forward", "ind_Back", "ind_Hold"} <= set(result.trials)
    assert set(result.trajectory["controlling"]) <= {"Dash", "Forward", "Back", "Hold", "none"}
    if case == "hand_fixed":  # the hand design walks to the goal and holds: reward 1 a step there
        assert (result.trajectory.groupby("robot")["reward"].last() == 1.0).all()
        assert "Dash" not in set(result.trajectory["controlling"])  # below Forward, it never acts


def test_the_entry_point_task_from_the_command_line(corridor, tmp_path):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(corridor), str(CORRIDOR)]))
    cmd = [sys.executable, "-m", "coevo.cli", "run", "simulator=corridor", "case=hand_learn"]
    done = subprocess.run(
        [*cmd, *SMALL, "--out", str(tmp_path), "-q"], env=env, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    (manifest,) = (tmp_path / "hand_learn").glob("simulator=corridor,*/seed=0/manifest.json")
    assert "simulator.steps" not in manifest.parent.parent.name  # named against its own defaults
    bad = subprocess.run(
        [*cmd, "simulator.length=2", "--out", str(tmp_path)],
        env=env,
        capture_output=True,
        text=True,
    )
    assert bad.returncode == 2 and "simulator.length=2 is out of range" in bad.stderr
    assert "Traceback" not in bad.stderr
