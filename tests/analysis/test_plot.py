"""coevo.analysis.plot: what ``coevo plot`` writes, which champion Fig. 4 shows, trees of several
tasks, tasks without a trajectory figure, and bad input (one line, nothing written)."""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from synthetic_runs import add_damage, build_figures, make_run, make_tree

from coevo import tasks
from coevo.analysis import AnalysisError
from coevo.analysis.plot import FIGURES, _champions, analyse, make_figures
from coevo.tasks.contract import Presentation


@pytest.fixture(scope="module")
def tree(tmp_path_factory) -> Path:
    root = make_tree(tmp_path_factory.mktemp("results"))
    add_damage(root)
    return root


@pytest.fixture(scope="module")
def report(tree: Path):
    return make_figures(tree, dpi=30)


def test_make_figures_writes_every_file(tree: Path, report) -> None:
    out = tree / "figures"
    names = {p.name for p in report.files}
    for stem in FIGURES:
        assert {f"{stem}.png", f"{stem}.svg"} <= names
        assert (out / f"{stem}.png").read_bytes()[:4] == b"\x89PNG"
        assert (out / f"{stem}.svg").read_text().lstrip().startswith("<?xml")
    assert {"summary.csv", "comparisons.csv"} <= names and len(names) == 12
    assert all(p.parent == out and p.exists() for p in report.files)
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no temporary files left
    analysis = report.analysis
    assert (analysis.runs, analysis.skipped, len(analysis.warnings)) == (8, 3, 3)
    csv = pd.read_csv(out / "summary.csv").set_index("case")
    assert csv.loc["evolve_learn", "final_mean"] == pytest.approx(0.5)
    assert csv.loc["evolve_learn", "gen_to_90"] == 6
    assert list(csv.reset_index().columns) == list(analysis.summary.columns)
    numeric = analysis.summary.select_dtypes("number").columns
    np.testing.assert_allclose(csv.reset_index()[numeric], analysis.summary[numeric].astype(float))
    assert len(pd.read_csv(out / "comparisons.csv")) == 3


def test_fig4_shows_the_best_seed_of_the_first_case(tree: Path) -> None:
    analysis = analyse(tree)
    first = _champions(analysis, "lifting")[0]
    assert first.path.name == "seed=2" and first.path.parent.parent.name == "evolve_learn"
    assert "1) beh. evolution & str. learning, seed 2 (final mean fitness +0.600)" in first.title


def test_run_option_chooses_fig4(tree: Path, tmp_path: Path) -> None:
    single = tmp_path / "single"
    source = next((tree / "hand_fixed").rglob("seed=1"))
    shutil.copytree(source, single / "hand_fixed" / "seed=1")
    run = next((tree / "hand_learn").rglob("seed=0"))
    rep = make_figures(single, out=tmp_path / "out", run=run, dpi=30)
    assert rep.analysis.runs == 1 and rep.analysis.comparisons.empty
    assert (tmp_path / "out" / "summary.csv").exists()
    assert {p.parent for p in rep.files} == {tmp_path / "out"}
    svg = (tmp_path / "out" / "fig4_trajectory.svg").read_text()  # text kept as text in the SVG
    assert "hand-designed beh. &amp; str. learning" in svg
    assert "seed 0 (final mean fitness +0.800)" in svg
    assert "SD&gt;St&gt;HU&gt;DGF&gt;PM" in svg  # robot 0's structure, from champion.json


def test_fig4_falls_back_when_the_best_trajectory_is_unusable(tmp_path: Path) -> None:
    for seed in range(3):
        make_run(tmp_path, "evolve_learn", seed)
    best = next(tmp_path.rglob("seed=2"))
    pd.DataFrame({"step": [0]}).to_parquet(best / "trajectory.parquet")  # readable, wrong columns
    analysis = analyse(tmp_path)
    figures = build_figures(analysis)
    assert "fig4_trajectory" in [name for name, _, _ in figures]
    assert len(analysis.warnings) == 1
    assert "seed=2" in analysis.warnings[0] and "next best seed" in analysis.warnings[0]
    fig4 = next(fig for name, _, fig in figures if name == "fig4_trajectory")
    assert "seed 1" in fig4._suptitle.get_text()


def test_a_task_without_a_trajectory_figure_gets_none(tree: Path, monkeypatch) -> None:
    lifting = tasks.get("lifting")
    shown = dataclasses.replace(lifting.presentation, figure=None)
    plain = dataclasses.replace(lifting, presentation=shown)
    monkeypatch.setattr(tasks, "get", lambda name: plain)
    names = [name for name, _, _ in build_figures(analyse(tree))]
    assert "fig4_trajectory" not in names and "fig3_fitness" in names


def test_tasks_are_never_drawn_or_compared_together(tmp_path: Path) -> None:
    make_tree(tmp_path)
    for seed in range(2):
        path = make_run(tmp_path / "other", "hand_fixed", seed)
        config = yaml.safe_load((path / "config.yaml").read_text())
        config["simulator"]["name"] = "othertask"
        (path / "config.yaml").write_text(yaml.safe_dump(config))
        manifest = path / "manifest.json"
        manifest.write_text(manifest.read_text().replace('"config_hash": "', '"config_hash": "o'))
    rep = make_figures(tmp_path, dpi=30)
    names = {p.name for p in rep.files}
    assert {"fig3_fitness_lifting.png", "fig3_fitness_othertask.png"} <= names
    assert "fig4_trajectory_lifting.png" in names and "fig4_trajectory_othertask.png" not in names
    assert any("othertask" in w for w in rep.analysis.warnings)  # not installed: no Fig. 4
    assert set(rep.analysis.summary["task"]) == {"lifting", "othertask"}
    for row in rep.analysis.comparisons.itertuples(index=False):
        assert row.task == "lifting"  # othertask has one group: nothing to compare it with


def _other_task(root: Path, seeds=range(2)) -> None:
    for seed in seeds:
        path = make_run(root / "other", "hand_fixed", seed)
        config = yaml.safe_load((path / "config.yaml").read_text())
        config["simulator"]["name"] = "othertask"
        (path / "config.yaml").write_text(yaml.safe_dump(config))
        manifest = path / "manifest.json"
        manifest.write_text(manifest.read_text().replace('"config_hash": "', '"config_hash": "o'))


def test_a_second_task_removes_the_figures_of_the_first_plot(tmp_path: Path) -> None:
    """A tree of one task gets fig3_fitness.png ...; once it holds two, plot writes
    fig3_fitness_<task>.png ... and removes the unsuffixed figures it wrote before, and only
    those: the count printed is the files present, and a user's files stay."""
    make_tree(tmp_path)
    out = tmp_path / "figures"
    first = make_figures(tmp_path, out=out, dpi=30)
    assert len(first.files) == 12 and first.removed == []
    mine = ["notes.png", "fig3_fitness_draft.png", "structures.pdf", "fig3_fitness.png.bak"]
    for name in mine:
        (out / name).write_text("the user's")
    _other_task(tmp_path)
    second = make_figures(tmp_path, out=out, dpi=30)
    present = {p.name for p in out.iterdir()} - set(mine)
    assert present == {p.name for p in second.files}
    assert sorted(p.name for p in second.removed) == sorted(
        p.name for p in first.files if not p.name.endswith(".csv")
    )
    assert all((out / name).read_text() == "the user's" for name in mine)
    # and back to one task: the suffixed figures of the second plot go
    shutil.rmtree(tmp_path / "other")
    third = make_figures(tmp_path, out=out, dpi=30)
    assert {p.name for p in out.iterdir()} - set(mine) == {p.name for p in third.files}
    assert {p.name for p in third.removed} == {
        p.name for p in second.files if not p.name.endswith(".csv")
    }


def test_structures_that_do_not_fit_the_task_are_a_warning(tree: Path, monkeypatch) -> None:
    other = dataclasses.replace(
        tasks.get("lifting"),
        behaviours=("A", "B"),
        hand_order=("A", "B"),
        presentation=Presentation(),
    )
    monkeypatch.setattr(tasks, "get", lambda name: other)
    analysis = analyse(tree)
    monkeypatch.setattr("coevo.analysis.plot.trajectory_figure", lambda *a: None)
    names = [name for name, _, _ in build_figures(analysis)]
    assert "structures" not in names
    assert any(w.startswith("structures:") for w in analysis.warnings)


# --------------------------------------------------------------------------- bad input


def _one_line_error(root: Path, **kwargs) -> str:
    with pytest.raises(AnalysisError) as info:
        make_figures(root, **kwargs)
    message = str(info.value)
    assert "\n" not in message and message
    return message


def test_bad_run_option(tree: Path, tmp_path: Path) -> None:
    out = tmp_path / "o"
    assert "does not exist" in _one_line_error(tree, run=tmp_path / "nope", out=out)
    message = _one_line_error(tree, run=tree / "evolve_learn" / "seed=9", out=out)
    assert "not a complete run folder: failed" in message
    bad = next((tree / "hand_fixed").rglob("seed=7"))
    assert "trials.parquet is unreadable" in _one_line_error(tree, run=bad, out=out)
    assert not out.exists()


def test_out_not_writable(tree: Path, tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert "cannot be created" in _one_line_error(tree, out=blocker / "figures")


def test_no_complete_runs(tmp_path: Path) -> None:
    assert "no run folders" in _one_line_error(tmp_path)
    run = tmp_path / "evolve_learn" / "seed=0"
    run.mkdir(parents=True)
    (run / "config.yaml").write_text("seed: 0\n")
    message = _one_line_error(tmp_path)
    assert "no complete runs" in message and "incomplete" in message
    assert not (tmp_path / "figures").exists()


def test_an_optimum_is_looked_for_as_coevo_optimum_does(tmp_path: Path) -> None:
    """coevo.optimum (numba) is imported only for a tree that holds an optimum.json; a hidden
    folder's does not count, as for scan_optima."""
    from coevo import optimum
    from coevo.analysis.plot import OPTIMUM_JSON, _has_optimum

    assert OPTIMUM_JSON == optimum.JSON_NAME
    (tmp_path / "a" / "seed=0").mkdir(parents=True)
    assert not _has_optimum(tmp_path)
    (tmp_path / ".old").mkdir()
    (tmp_path / ".old" / OPTIMUM_JSON).write_text("{}")
    assert not _has_optimum(tmp_path) and optimum.scan_optima(tmp_path) == []
    (tmp_path / "a" / "opt").mkdir()
    (tmp_path / "a" / "opt" / OPTIMUM_JSON).write_text("{}")
    assert _has_optimum(tmp_path)


def test_analyse_imports_neither_scipy_stats_nor_numba(tmp_path: Path) -> None:
    """On a tree without an optimum, with groups of more than 8 seeds (the paper's 30) and no
    ties (scipy.stats is imported only for small samples or ties, see coevo.analysis.pvalues)."""
    import subprocess
    import sys

    for seed in range(10):
        make_run(tmp_path, "evolve_learn", seed, shift=0.01 * seed)
        make_run(tmp_path, "hand_fixed", seed, shift=-0.003 * seed)
    code = (
        "import sys\n"
        "from coevo.analysis.plot import analyse\n"
        f"a = analyse({str(tmp_path)!r})\n"
        "assert len(a.comparisons) == 1 and a.comparisons['test'][0] == 'wilcoxon'\n"
        "print(sorted(m for m in ('scipy.stats', 'numba', 'omegaconf') if m in sys.modules))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.stdout.strip() == "[]", done.stderr


def test_figures_drawn_in_parallel_are_the_same_bytes(tree: Path, tmp_path: Path) -> None:
    """Two forked workers draw and save the figures: the same files, byte for byte, and the
    same warnings in the same order, as one process alone."""
    one = make_figures(tree, out=tmp_path / "one", dpi=30, jobs=1)
    two = make_figures(tree, out=tmp_path / "two", dpi=30, jobs=2)
    assert [p.name for p in one.files] == [p.name for p in two.files]
    for a, b in zip(one.files, two.files, strict=True):
        assert a.read_bytes() == b.read_bytes(), a.name
    assert one.analysis.warnings == two.analysis.warnings


def test_in_parallel_keeps_the_order_and_raises_what_a_job_raises() -> None:
    import os

    from coevo.analysis import draw

    def boom():
        raise ValueError("job 2")

    jobs = [lambda i=i: (i, os.getpid()) for i in range(5)]
    done = draw.in_parallel(jobs, 2)
    assert [i for i, _ in done] == list(range(5))
    if "fork" in __import__("multiprocessing").get_all_start_methods():
        assert os.getpid() not in {pid for _, pid in done}  # drawn in the workers
    assert [pid for _, pid in draw.in_parallel(jobs, 1)] == [os.getpid()] * 5
    with pytest.raises(ValueError, match="job 2"):
        draw.in_parallel([*jobs[:2], boom], 2)


def test_in_background_returns_the_value_and_raises_what_the_function_raises(
    tmp_path: Path,
) -> None:
    import os

    from coevo.analysis import draw
    from coevo.analysis.plot import analyse_warming

    forks = draw.can_fork()
    pid = draw.in_background(os.getpid)()
    assert (pid != os.getpid()) == forks
    assert draw.in_background(os.getpid, fork=False)() == os.getpid()
    wait = draw.in_background(int, "not a number")
    with pytest.raises(ValueError, match="not a number"):
        wait()
    with pytest.raises(AnalysisError, match="does not exist"):  # a CoevoError comes back whole
        analyse_warming(tmp_path / "missing", jobs=2)


def test_the_stale_figure_names_include_the_optional_figures() -> None:
    from coevo.analysis.outdir import figure_names

    names = figure_names(["lifting", "navigation"])
    assert {"best_so_far.png", "best_so_far_navigation.svg", "fig3_fitness_lifting.png"} <= names
    assert "summary.csv" not in names  # tables are rewritten, never removed as stale
