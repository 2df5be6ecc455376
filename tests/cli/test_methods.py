"""``ga.method`` end to end (docs/method.md §8): ``coevo run`` of each method on both tasks, and a
sweep over the methods that ``coevo.load``, ``coevo plot`` and ``coevo report`` read, with the
method as a variant like any swept key."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import TINY
from typer.testing import CliRunner

import coevo
from coevo.cli import app

runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


@pytest.mark.parametrize("task", ["lifting", "navigation"])
@pytest.mark.parametrize("method", ["joint", "random"])
def test_run_each_method_on_both_tasks(tmp_path, task, method):
    out = tmp_path / "out"
    r = invoke("run", f"simulator={task}", f"ga.method={method}", *TINY, "--out", out, "-q")
    assert r.exit_code == 0, r.output
    (manifest,) = out.rglob("manifest.json")
    runs = coevo.load(out).runs
    assert runs["variant"].iloc[0]  # long: cut and hashed, so the method is read from its column
    assert runs["ga.method"].tolist() == [method] and runs["task"].tolist() == [task]
    g = pd.read_parquet(manifest.parent / "generations.parquet")
    assert len(g) == 2 and np.isfinite(g.fitness_mean).all()
    assert g.p_hard.isna().all() == (method == "random")


def test_bad_method_is_one_line(tmp_path):
    r = invoke("run", "ga.method=foo", "--out", tmp_path / "o")
    assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "ga.method: Invalid value 'foo', expected one of [esp, joint, random]" in r.stderr
    assert not (tmp_path / "o").exists()


def test_a_sweep_over_the_methods_is_loaded_plotted_and_reported(tmp_path):
    out = tmp_path / "sweep"
    args = ["case=evolve_learn,hand_fixed", "seeds=0-1", "ga.method=esp,joint,random", *TINY]
    r = invoke("sweep", *args, "--out", out, "-j", "1", "-q")
    assert r.exit_code == 0, r.output
    runs = coevo.load(out).runs
    assert len(runs) == 8  # hand_fixed ignores the method: 3 x 2 runs fold into 2
    evolving = runs[runs.case == "evolve_learn"]
    assert sorted(set(evolving["ga.method"])) == ["esp", "joint", "random"]
    variants = {m: set(v) for m, v in evolving.groupby("ga.method")["variant"]}
    assert all(len(v) == 1 for v in variants.values()) and len(set.union(*variants.values())) == 3
    assert all(f"ga.method={m}" in next(iter(variants[m])) for m in ("joint", "random"))
    assert not (runs[runs.case == "hand_fixed"]["ga.method"] != "esp").any()
    r = invoke("plot", out)
    assert r.exit_code == 0, r.output
    summary = pd.read_csv(out / "figures" / "summary.csv")
    labels = set(summary.variant_label)
    assert {"ga.method=joint", "ga.method=random"} <= labels
    r = invoke("report", out, "--out", tmp_path / "page.html", "--dpi", "40")
    assert r.exit_code == 0, r.output
    html = (tmp_path / "page.html").read_text()
    assert "ga.method=joint" in html and "ga.method=random" in html


def test_learned_behaviours_are_loaded_plotted_and_reported(tmp_path):
    """behaviours=learned (docs/method.md §10) through the whole chain, with its best-so-far."""
    out = tmp_path / "sweep"
    args = ["case=learn_fixed,learn_learn,hand_fixed", "seeds=0-1", "ga.assess=2", *TINY]
    r = invoke("sweep", *args, "--out", out, "-j", "1", "-q")
    assert r.exit_code == 0, r.output
    results = coevo.load(out)
    assert sorted(set(results.runs.case)) == ["hand_fixed", "learn_fixed", "learn_learn"]
    assert results.generations.best_so_far.notna().all()
    r = invoke("plot", out)
    assert r.exit_code == 0, r.output
    summary = pd.read_csv(out / "figures" / "summary.csv")
    assert {"learn_fixed", "learn_learn"} <= set(summary.case)
    assert any(out.glob("figures/best_so_far*.png"))
    r = invoke("report", out, "--out", tmp_path / "page.html", "--dpi", "40")
    assert r.exit_code == 0, r.output
    html = (tmp_path / "page.html").read_text()
    assert "learn_fixed" in html and "learn_learn" in html


def test_random_search_has_no_mutation_rate_line(tmp_path):
    from coevo.analysis.fig_mutation import mutation_figure
    from coevo.analysis.groups import make_groups
    from coevo.analysis.load import load

    out = tmp_path / "sweep"
    args = ["case=evolve_learn", "seeds=0", "ga.method=esp,random", *TINY]
    r = invoke("sweep", *args, "--out", out, "-j", "1", "-q")
    assert r.exit_code == 0, r.output
    groups = make_groups(load(Path(out)), [])
    assert [g.breeds for g in groups] == [True, False]
    gids = {line.get_gid() for line in mutation_figure(groups).axes[0].get_lines()}
    assert gids == {f"p_hard:{groups[0].key}"}
