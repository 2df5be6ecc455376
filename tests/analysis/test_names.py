"""One name for a group everywhere (issue 26; docs/figures.md, "How runs are grouped"): the
sweep's table, coevo.load's frames, the terminal, the figures, the report and the CSVs."""

from __future__ import annotations

import re
from pathlib import Path

import pandas as pd
from conftest import TINY
from typer.testing import CliRunner

import coevo
from coevo.cli import app

runner = CliRunner()
NAMES = {("hand_learn", "defaults"), ("hand_learn", "structure.search=exact"),
         ("hand_fixed", "defaults")}  # fmt: skip


def invoke(*args):
    r = runner.invoke(app, [str(a) for a in args])
    assert r.exit_code == 0, r.output
    return r


def rows(text: str) -> list[list[str]]:
    """The cells of a rich table's body rows."""
    return [[c.strip() for c in line.split("│")[1:-1]] for line in text.splitlines()
            if line.startswith("│")]  # fmt: skip


def test_a_group_has_one_name_everywhere(tmp_path: Path) -> None:
    """A navigation sweep of two searches: each group is named by what tells it apart from the
    other groups of its task (``defaults``, ``structure.search=exact``), never by its folder's
    ``simulator=navigation,...``, in all seven places."""
    out = tmp_path / "o"
    axes = ["simulator=navigation", "case=hand_learn,hand_fixed", "seeds=0-1"]
    axes += ["structure.search=stochastic,exact", *TINY]
    sweep = invoke("sweep", *axes, "--out", out, "-j", "1", "-t", "1")
    assert {(r[0], r[1]) for r in rows(sweep.stdout)} == NAMES
    results = coevo.load(out)
    assert set(zip(results.runs["case"], results.runs["label"], strict=True)) == NAMES
    gens = results.generations
    assert set(zip(gens["case"], gens["label"], strict=True)) == NAMES
    assert all(v.startswith("simulator=navigation") for v in results.runs["variant"])  # folders

    plot = invoke("plot", out)
    table = {r[0] for r in rows(plot.stdout) if r[0]}
    assert table == {"(a) defaults", "(b) structure.search=exact"}
    assert "simulator=navigation" not in plot.stdout
    figures = out / "figures"
    summary = pd.read_csv(figures / "summary.csv", keep_default_na=False)
    assert set(zip(summary["case"], summary["variant_label"], strict=True)) == NAMES
    pairs = pd.read_csv(figures / "comparisons.csv", keep_default_na=False)
    a, b = ("case_a", "label_a"), ("case_b", "label_b")
    named = {*pairs[list(a)].itertuples(index=False), *pairs[list(b)].itertuples(index=False)}
    named = {tuple(pair) for pair in named}
    assert named == NAMES
    drawn = set(re.findall(r">([^<>]*)</text>", (figures / "final_fitness.svg").read_text()))
    assert {"defaults", "structure.search=exact"} <= drawn
    legend = set(re.findall(r">([^<>]*)</text>", (figures / "fig3_fitness.svg").read_text()))
    assert {"defaults", "structure.search=exact"} <= legend  # the panels' titles

    page = tmp_path / "report.html"
    invoke("report", out, "-o", page)
    html = page.read_text()
    for case, label in NAMES:
        head = {"hand_learn": "3) hand-designed beh. &amp; str. learning",
                "hand_fixed": "4) hand-designed beh. &amp; str."}[case]  # fmt: skip
        assert f"<h3>{head} [{label}]</h3>" in html
    assert "(b) structure.search=exact" in html
