"""``coevo plot`` and ``coevo report`` end to end, on a mixed tree of tiny real runs: several
cases, variants, one-run groups and a failed folder; --where, --by, --run, bad input."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from coevo.cli import app
from coevo.results import write_json

runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


@pytest.fixture(scope="module")
def mixed(tmp_path_factory, small_overrides) -> Path:
    """The four cases x 3 seeds; evolve_learn and hand_learn also with the exact search (3 seeds);
    hand_learn with 5 candidates and hand_fixed with dt = 0.01, one run each (5 candidates would
    be hand_fixed's default run: a fixed structure ignores the search); a failed run folder."""
    out = tmp_path_factory.mktemp("mixed") / "outputs"
    small = list(small_overrides)
    for args in (
        ["sweep", "seeds=0-2"],
        ["sweep", "case=evolve_learn,hand_learn", "seeds=0-2", "structure.search=exact"],
        ["run", "case=hand_learn", "seed=0", "structure.candidates=5"],
        ["run", "case=hand_fixed", "seed=1", "simulator.dt=0.01"],
    ):
        extra = ["-j", "1"] if args[0] == "sweep" else []
        r = invoke(*args, *small, "--out", out, "-q", *extra)
        assert r.exit_code == 0, r.output
    failed = out / "evolve_fixed" / "seed=9"
    failed.mkdir(parents=True)
    write_json(failed / "failed.json", {"status": "failed", "error": "RuntimeError: boom"})
    return out


@pytest.fixture(scope="module")
def plotted(mixed: Path):
    r = invoke("plot", mixed)
    assert r.exit_code == 0, r.output
    return r


def test_plot_writes_figures_and_tables(mixed: Path, plotted) -> None:
    figures = mixed / "figures"
    names = ("fig3_fitness", "final_fitness", "fig4_trajectory", "structures", "mutation_rates")
    for name in names:
        assert (figures / f"{name}.png").read_bytes()[:4] == b"\x89PNG"
        assert (figures / f"{name}.svg").stat().st_size > 0
    summary = pd.read_csv(figures / "summary.csv", keep_default_na=False)
    assert len(summary) == 8
    labels = dict(
        zip(summary["case"] + "/" + summary["variant_label"], summary["seeds"], strict=True)
    )
    assert labels == {
        "evolve_learn/defaults": 3,
        "evolve_learn/structure.search=exact": 3,
        "evolve_fixed/defaults": 3,
        "hand_learn/defaults": 3,
        "hand_learn/structure.search=exact": 3,
        "hand_learn/structure.candidates=5": 1,
        "hand_fixed/defaults": 3,
        "hand_fixed/simulator.dt=0.01": 1,
    }  # the SMALL keys, common to every run, are named in no label
    one = summary[summary["seeds"] == 1]
    assert (one["final_ci_low"] == "").all() and (one["note"] != "").all()
    c = pd.read_csv(figures / "comparisons.csv", keep_default_na=False)
    assert set(c["family"]) == {"cases", "variants"}
    for row in c.itertuples(index=False):  # only within a family: the cases of one variant
        # (whose folders differ in keys a hand case ignores: ga.population), or one case's variants
        assert (row.case_a != row.case_b) == (row.family == "cases")
        if row.n_a == 1 or row.n_b == 1:
            assert row.test == "" and row.p == "" and "one run" in row.note
    cases = c[(c["family"] == "cases") & (c["test"] != "")]
    assert (cases["test"] == "wilcoxon").all()  # the cases of a variant share their seeds


def test_plot_terminal_is_compact(plotted) -> None:
    out = plotted.stdout
    assert "lifting: 20 runs in 8 groups (4 cases x 4 variants)" in out
    assert "(a) defaults" in out and "(1 run)" in out
    assert "variants of 3) hand_learn:" in out and "(1 run: no test)" in out
    assert "20 runs used, 1 skipped" in out
    assert len(out.splitlines()) < 40
    err = plotted.stderr.strip().splitlines()
    assert err == [line for line in err if line.startswith("warning: skipped")]
    assert len(err) == 1 and "seed=9: failed (RuntimeError: boom)" in err[0]


def test_no_python_warning_leaks(mixed: Path, tmp_path: Path) -> None:
    env = {**os.environ, "PYTHONWARNINGS": "always"}
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "coevo.cli",
            "plot",
            str(mixed),
            "--out",
            str(tmp_path / "f"),
            "--dpi",
            "40",
        ],
        capture_output=True,
        text=True,
        env=env,
    )
    assert done.returncode == 0, done.stderr
    assert "Warning" not in done.stderr and "Traceback" not in done.stderr
    assert [line[:16] for line in done.stderr.splitlines()] == ["warning: skipped"]


def test_where_selects_runs(mixed: Path, tmp_path: Path) -> None:
    r = invoke(
        "plot", mixed, "-w", "structure.search=exact", "--out", tmp_path / "a", "--dpi", "30"
    )
    assert r.exit_code == 0, r.output
    summary = pd.read_csv(tmp_path / "a" / "summary.csv")
    assert sorted(summary["case"]) == ["evolve_learn", "hand_learn"] and len(summary) == 2
    r = invoke(
        "plot",
        mixed,
        "-w",
        "case=hand_learn",
        "-w",
        "structure.search=exact",
        "--out",
        tmp_path / "b",
        "--dpi",
        "30",
    )
    assert r.exit_code == 0, r.output
    assert pd.read_csv(tmp_path / "b" / "summary.csv")["seeds"].tolist() == [3]


def test_by_a_config_key(mixed: Path, tmp_path: Path) -> None:
    r = invoke("plot", mixed, "--by", "structure.search", "--out", tmp_path, "--dpi", "30")
    assert r.exit_code == 0, r.output
    assert (tmp_path / "fig3_fitness.png").exists()


def test_run_option_chooses_fig4(mixed: Path, tmp_path: Path) -> None:
    run = next((mixed / "hand_fixed").rglob("seed=1"))
    r = invoke("plot", mixed, "--run", run, "--out", tmp_path / "f", "--dpi", "40")
    assert r.exit_code == 0, r.output
    svg = (tmp_path / "f" / "fig4_trajectory.svg").read_text()
    assert "4) hand-designed beh. &amp; str." in svg and "seed 1" in svg


@pytest.mark.parametrize(
    "args, message",
    [
        (["--where", "nope=1"], "--where: unknown key 'nope'"),
        (
            ["--where", "structure.search=exakt"],
            "matches no run (structure.search here: exact, stochastic)",
        ),
        (["--where", "structure.search"], "--where takes KEY=VALUE"),
        (
            ["--by", "structure.serch"],
            "--by: unknown key 'structure.serch'; did you mean structure.search?",
        ),
        (["--run", "/nonexistent/run"], "--run /nonexistent/run does not exist"),
    ],
)
def test_bad_input_is_one_line_and_writes_nothing(mixed: Path, tmp_path: Path, args, message):
    out = tmp_path / "figures"
    done = subprocess.run(  # a real process: no traceback
        [sys.executable, "-m", "coevo.cli", "plot", str(mixed), "--out", str(out), *args],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr and message in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr
    r = invoke("report", mixed, "--out", out / "r.html", *args)
    assert r.exit_code == 2 and message in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_report_end_to_end(mixed: Path, plotted, tmp_path: Path) -> None:
    from test_report import read_summary, shown_columns, summary_cells

    from coevo.analysis.report_tables import number

    path = tmp_path / "page.html"
    r = invoke("report", mixed, "--out", path, "--dpi", "40")
    assert r.exit_code == 0, r.output
    assert f"report: {path}" in r.stdout
    html = path.read_text()
    summary = read_summary(mixed / "figures" / "summary.csv")
    cells = summary_cells(html)
    columns = shown_columns(summary)
    assert len(cells) == len(summary)
    for row, (_, expected) in zip(cells, summary.iterrows(), strict=True):
        assert row == [number(expected[c], c) for c in columns]
    assert "coevo sweep seeds=0-2 simulator.steps=20 ga.generations=3" in html  # 4 cases, SMALL
    assert "structure.candidates=5" in html


def test_cli_imports_nothing_heavy() -> None:
    code = (
        "import sys\nimport coevo.cli\n"
        "heavy = [m for m in ('pandas', 'matplotlib', 'pyarrow', 'scipy', 'jinja2') "
        "if m in sys.modules]\nprint(heavy)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.stdout.strip() == "[]", done.stderr
    for command in ("plot", "report"):
        done = subprocess.run(
            [sys.executable, "-m", "coevo.cli", command, "--help"], capture_output=True, text=True
        )
        assert done.returncode == 0 and "--where" in done.stdout


def test_bench_times_plot_and_report_as_whole_processes(tmp_path: Path) -> None:
    """coevo bench --plot-tree DIR: both commands run (fresh processes) on the tree, which is
    left as it was (they write into a temporary folder); the two targets are 3 s."""
    from synthetic_runs import make_tree

    from coevo import bench

    tree = make_tree(tmp_path / "tree")
    before = sorted(p.relative_to(tree) for p in tree.rglob("*"))
    plot_s, report_s, runs = bench.plot_times(1, tree)
    assert runs == 8 and plot_s > 0 and report_s > 0
    assert sorted(p.relative_to(tree) for p in tree.rglob("*")) == before
    assert bench.TARGETS["plot_process"] == bench.TARGETS["report_process"] == (3.0, False)
    with pytest.raises(bench.BenchError, match="coevo plot"):
        bench.plot_times(1, tmp_path / "missing")
