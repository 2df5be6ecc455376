"""The held-out comparison (docs/campaigns.md, "Claims"): the claims table pairs runs by seed,
adjusts within each family, and the command writes it from real runs on the evaluation seeds."""

from __future__ import annotations

from html import escape

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from coevo.analysis import claims_stats
from coevo.campaigns import compare, spec
from coevo.cli.commands import app

runner = CliRunner()


def synthetic(c, shift: dict[str, float], seeds=range(200, 212)) -> pd.DataFrame:
    """Scores of every method of ``c``: a common per-seed draw plus the method's shift."""
    base = np.random.default_rng(1).normal(size=len(seeds))
    rows = []
    for setting in spec.SETTINGS:
        for method in c.methods:
            for seed, b in zip(seeds, base, strict=True):
                v = b + shift.get(method, 0.0)
                rows.append({"task": "lifting", "setting": setting, "method": method,
                             "seed": seed, "final_mean": v, "auc": v / 2, "best_so_far": v + 1,
                             "overrides": f"case={method}"})  # fmt: skip
    return pd.DataFrame(rows)


def test_claims_pair_by_seed_and_adjust_within_a_family():
    c = spec.load(["campaign=smoke"])
    scores = synthetic(c, {"evolve_learn": -0.5, "hand_fixed": 0.3})
    table = compare.claims(c, scores)
    assert list(table.columns) == compare.CLAIM_COLUMNS
    # 2 methods against 1 reference, 3 statistics, 2 settings
    assert len(table) == 2 * 3 * 2
    row = table[(table.method_a == "evolve_learn") & (table.statistic == "final_mean")].iloc[0]
    assert row.estimate == pytest.approx(-0.5)  # the common draw cancels: paired by seed
    assert row.verdict == "a < b" and row.n == 12 and row.n_ties == 0
    for _, family in table.groupby("family"):
        assert list(family.p_holm) == pytest.approx(list(claims_stats.holm(family.p)))
    shuffled = compare.claims(c, scores.sample(frac=1.0, random_state=3))
    pd.testing.assert_frame_equal(shuffled, table)


def test_level_is_said_only_inside_the_margin():
    c = spec.load(["campaign=smoke", "margin=0.05"])
    table = compare.claims(c, synthetic(c, {"hand_fixed": 0.0, "evolve_learn": 0.2}))
    same = table[table.method_a == "hand_fixed"]
    assert set(same.verdict) == {"level"}  # identical scores: a zero CI inside +-0.05
    apart = table[table.method_a == "evolve_learn"]
    assert "level" not in set(apart.verdict)


def test_compare_writes_the_claims_of_real_runs_and_resumes(tmp_path):
    args = ["compare", "campaign=smoke", "--out", str(tmp_path), "--jobs", "1", "-q"]
    first = runner.invoke(app, args)
    assert first.exit_code == 0, first.output
    here = tmp_path / "smoke"
    table = pd.read_csv(here / compare.CLAIMS)
    assert set(table.method_b) == {"evolve_fixed"}
    assert set(table.seeds) == {"200-205"} and set(table.n) == {6}
    scores = pd.read_csv(here / compare.SCORES)
    assert set(scores.seed) == set(range(200, 206))
    assert (here / compare.CLAIMS_TEX).read_text().startswith("\\begin{tabular}")
    summary = pd.read_csv(here / compare.SUMMARY)
    assert set(summary.statistic) == {"final_mean", "best_so_far", "auc"}
    assert set(summary.seeds) == {6}
    figures = sorted(p.name for p in (here / "figures").glob("*.png"))
    assert figures == [
        f"{s}_curves_{k}.png" for s in ("default", "tuned") for k in ("best", "mean")
    ]
    manifests = sorted(p.stat().st_mtime_ns for p in (here / compare.RUNS).rglob("manifest.json"))
    assert len(manifests) == 3 * 6  # untuned: the tuned setting reuses the declared runs
    cost = pd.read_csv(here / "cost.csv")
    assert list(cost.part) == ["evaluation"] and list(cost.runs) == [18]
    assert list(cost.robot_steps) == [18 * 3 * 6 * 4 * 3 * 20]  # runs x generations x budget
    again = runner.invoke(app, args)
    assert again.exit_code == 0
    assert sorted(p.stat().st_mtime_ns for p in (here / "runs").rglob("manifest.json")) == manifests
    pd.testing.assert_frame_equal(pd.read_csv(here / compare.CLAIMS), table)
    assert "claims" in again.output and "claims.csv" in again.output
    report = runner.invoke(app, ["report", str(here)])
    assert report.exit_code == 0, report.output
    html = (here / "report.html").read_text()
    assert 'id="claims"' in html
    assert sum(html.count(f">{escape(v)}<") for v in set(table.verdict)) == len(table)


def test_a_bad_campaign_is_one_line_and_exit_2(tmp_path):
    got = runner.invoke(app, ["compare", "campaign=smoke", "evaluation_seeds=100-103",
                              "--out", str(tmp_path)])  # fmt: skip
    assert got.exit_code == 2
    assert "overlap" in got.output and "Traceback" not in got.output
    assert not (tmp_path / "smoke").exists()
