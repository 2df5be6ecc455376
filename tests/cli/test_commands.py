"""``coevo run`` as a user runs it: folders, tables, resume, and one-line errors for bad input."""

from __future__ import annotations

import io
import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml
from conftest import TINY
from typer.testing import CliRunner

from coevo.cli import app

runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, list(args))


@pytest.fixture
def out(tmp_path) -> Path:
    return tmp_path / "results"


def test_run_writes_a_complete_folder(out, small_overrides):
    r = invoke("run", "case=hand_learn", "seed=2", *small_overrides, "--out", str(out))
    assert r.exit_code == 0, r.output
    # ga.population cannot matter in a hand case: it is folded out of the folder's name
    counted = sorted(o for o in small_overrides if not o.startswith("ga.population"))
    folder = out / "hand_learn" / ",".join(counted) / "seed=2"
    assert f"results: {folder}" in r.stdout
    assert "note: ga.population=4 is ignored: case hand_learn runs the hand-designed" in r.output
    assert {p.name for p in folder.iterdir() if p.name.startswith(".")} == set()
    assert {p.name for p in folder.parent.iterdir() if p.name.startswith(".")} == {".seed=2.lock"}
    names = {p.name for p in folder.iterdir() if not p.name.startswith(".")}
    assert names == {
        "config.yaml",
        "overrides.yaml",
        "generations.parquet",
        "trials.parquet",
        "trajectory.parquet",
        "champion.json",
        "manifest.json",
    }
    manifest = json.loads((folder / "manifest.json").read_text())
    assert manifest["status"] == "complete" and manifest["seed"] == 2
    assert yaml.safe_load((folder / "config.yaml").read_text())["ga"]["trials"] == 8
    assert yaml.safe_load((folder / "overrides.yaml").read_text())[0] == "case=hand_learn"
    g = pd.read_parquet(folder / "generations.parquet")
    for col in (
        "case",
        "seed",
        "generation",
        "fitness_mean",
        "fitness_std",
        "fitness_best",
        "fitness_min",
        "p_hard",
        "p_soft",
        "robot_steps_per_s",
        "structure_mode",
    ):
        assert col in g
    assert g["generation"].tolist() == [1, 2, 3]
    t = pd.read_parquet(folder / "trials.parquet")
    assert len(t) == 3 * 8 and {"ind_Stop", "fitness", "structure_r2"} <= set(t)
    tr = pd.read_parquet(folder / "trajectory.parquet")
    assert {"step", "robot", "z", "v", "tilt", "controlling"} <= set(tr)
    manifest_hash = manifest["config_hash"]
    for frame in (g, t, tr):
        assert (frame["case"] == "hand_learn").all() and (frame["seed"] == 2).all()
        assert (frame["variant"] == folder.parent.name).all()
        assert (frame["config_hash"] == manifest_hash).all()
    champion = json.loads((folder / "champion.json").read_text())
    assert len(champion["structures"]) == 3


def test_rerun_skips_and_force_redoes(out, small_overrides):
    args = ("run", "case=hand_fixed", *small_overrides, "--out", str(out), "-q")
    assert invoke(*args).exit_code == 0
    (folder,) = out.glob("hand_fixed/*/seed=0")
    before = (folder / "trials.parquet").read_bytes()
    r = invoke(*args)
    assert r.exit_code == 0 and "already complete" in r.stdout
    r = invoke(*args, "--force")
    assert r.exit_code == 0 and "already complete" not in r.stdout
    assert pd.read_parquet(folder / "trials.parquet").equals(pd.read_parquet(io.BytesIO(before)))


def test_restating_a_default_is_the_same_run(out, small_overrides):
    args = ("run", "case=hand_fixed", *small_overrides, "--out", str(out), "-q")
    assert invoke(*args).exit_code == 0
    r = invoke(*args, "ga.p_hard=0.2", "structure.search=stochastic")  # both the defaults
    assert r.exit_code == 0 and "already complete" in r.stdout
    assert len(list(out.rglob("manifest.json"))) == 1


def test_a_folder_holding_another_config_is_not_reused(out, small_overrides):
    args = ("run", "case=hand_fixed", *small_overrides, "--out", str(out), "-q")
    assert invoke(*args).exit_code == 0
    (folder,) = out.glob("hand_fixed/*/seed=0")
    manifest = json.loads((folder / "manifest.json").read_text())
    manifest["config_hash"] = "0" * 16  # as if written by another config
    (folder / "manifest.json").write_text(json.dumps(manifest))
    r = invoke(*args)
    assert r.exit_code == 2 and "holds the results of another config" in r.stderr
    assert invoke(*args, "--force").exit_code == 0


def test_cfg_prints_the_composed_config_and_writes_nothing(out):
    r = invoke("run", "case=hand_learn", "ga.generations=7", "--cfg", "--out", str(out))
    assert r.exit_code == 0
    printed = yaml.safe_load(r.stdout)
    assert printed["case"] == "hand_learn" and printed["ga"]["generations"] == 7
    assert not out.exists()


def test_help_shows_examples_and_groups():
    r = invoke("run", "--help")
    assert "coevo run case=evolve_learn" in r.stdout
    assert "case: evolve_learn, evolve_fixed, hand_learn, hand_fixed" in r.stdout  # paper order


@pytest.mark.parametrize(
    "args, message",
    [
        (["case=nope"], "choose one of: evolve_evolve, evolve_fixed, evolve_learn, hand_evolve"),
        (["ga.foo=1"], "unknown key 'ga.foo'"),
        (["ga.generations=abc"], "ga.generations"),
        (["ga.p_soft=1.2"], "ga.p_soft=1.2 is out of range"),
        (["ga.elites=20"], "ga.elites=20"),
        (["ga.fitness_episodes=21"], "ga.fitness_episodes=21"),
        (["ga.population=0"], "ga.population=0"),
        (["case=evolve_learn,hand_fixed"], "is a sweep; this command takes one value per key"),
        (["seed=range(0,3)"], "is a sweep"),
        (["seeds=0-3"], "seeds= is a sweep axis"),
        (["ga.generations=="], "ga.generations"),
        (["structure.search=EXACT"], "expected one of [stochastic, exact]"),
        (["ga.sampling=foo"], "expected one of [random, balanced]"),
        (["simulator.z_init=[3,2]"], "must be [low, high] with low <= high"),
        (["case=learn_fixed", "behaviours.discount=-0.5"], "behaviours.discount=-0.5 is out of"),
        (["behaviours.rule=sarsa"], "expected one of [bandit, q_learning]"),
        (["behaviours.tables=fleet"], "expected one of [robot, team]"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_writes_nothing(out, args, message):
    r = invoke("run", *args, "--out", str(out))
    assert r.exit_code == 2
    assert message in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_unwritable_out_is_refused(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    r = invoke("run", "ga.generations=1", "--out", str(blocker / "results"))
    assert r.exit_code == 2 and "cannot be written" in r.stderr
    assert blocker.read_text() == "not a folder"


@pytest.mark.parametrize(
    "args, message",
    [
        (["run", "ga.trials=abc"], "ga.trials"),
        (["run", "--threads", "-1"], "Invalid value for '--threads'"),
        (["run", "--bogus"], "No such option: --bogus"),
        (["sweep", "--jobs", "x"], "Invalid value for '--jobs'"),
        (["nocommand"], "No such command 'nocommand'"),
        (["plot"], "outputs does not exist"),  # DIR defaults to outputs/, as run's --out
        (["sweep", "--seeds", "0-4"], "set as an override: seeds=0-4 (see "),
        (["run", "--ga.generations=3"], "set as an override: ga.generations=3"),
        (["sweep", "seeds=range(0,3,0)"], "range() arg 3 must not be zero"),
        (["sweep", "seeds=0", "--backend", "dask", "--scheduler", "garbage"], "cannot reach"),
    ],
)
def test_real_process_bad_input_is_one_line_without_traceback(tmp_path, args, message):
    out = tmp_path / "o"
    done = subprocess.run(
        [sys.executable, "-m", "coevo.cli", *args, "--out", str(out)]
        if args[0] in ("run", "sweep")
        else [sys.executable, "-m", "coevo.cli", *args],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr and message in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert not out.exists()


def test_an_override_typed_as_an_option_is_told_how_to_type_it(capsys):
    """Not click's nearest option (--threads for --seeds): the override itself."""
    from coevo.cli import main

    assert main(["sweep", "--seeds", "0-4", "--dry-run"]) == 2
    said = capsys.readouterr().err
    assert "seeds=0-4" in said and "--threads" not in said
    assert main(["run", "--bogus"]) == 2  # not a config key: click's message
    assert "No such option: --bogus" in capsys.readouterr().err


def test_plot_report_and_verify_read_outputs_by_default(tmp_path, monkeypatch):
    """run and sweep write to outputs/ by default; plot, report and verify read it by default."""
    monkeypatch.chdir(tmp_path)
    assert invoke("run", "case=hand_fixed", *TINY, "-q").exit_code == 0
    r = invoke("plot")
    assert r.exit_code == 0, r.output
    assert "1 runs used" in r.stdout and (tmp_path / "outputs" / "figures").is_dir()
    assert invoke("verify").exit_code == 0
    r = invoke("report")
    assert r.exit_code == 0 and (tmp_path / "outputs" / "report.html").is_file()


def test_plot_after_a_real_sweep_writes_every_figure(tmp_path, small_overrides):
    out = tmp_path / "sweep"
    r = invoke("sweep", "seeds=0-1", *small_overrides, "--out", str(out), "-j", "1", "-q")
    assert r.exit_code == 0, r.output
    r = invoke("plot", str(out))
    assert r.exit_code == 0, r.output
    figures = out / "figures"
    for name in ("fig3_fitness", "fig4_trajectory", "structures", "mutation_rates"):
        assert (figures / f"{name}.png").stat().st_size > 0
        assert (figures / f"{name}.svg").stat().st_size > 0
    summary = pd.read_csv(figures / "summary.csv")
    assert sorted(summary["case"]) == ["evolve_fixed", "evolve_learn", "hand_fixed", "hand_learn"]
    assert (summary["seeds"] == 2).all()
    assert "8 runs used, 0 skipped" in r.stdout


@pytest.mark.parametrize("make", ["missing", "empty"])
def test_plot_bad_folder_exits_2(tmp_path, make):
    root = tmp_path / "results"
    if make == "empty":
        root.mkdir()
    r = invoke("plot", str(root))
    assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1
    assert not (root / "figures").exists()


def test_the_progress_bar_counts_the_summary_s_throughput():
    """robot-steps so far over the wall time since the run's clock started: the kernel's compile
    (30 s here) before the first generation does not count, the time between generations does."""
    from coevo.cli.run import Throughput

    rate = Throughput()
    row = {"seconds": 1.0, "robot_steps_per_s": 10e6}
    assert rate.add(row, now=31.0) == 10.0  # started at 30: compiled from 0 to 30
    assert rate.add(row, now=32.5) == 20e6 / 2.5 / 1e6  # 0.5 s between the two generations
