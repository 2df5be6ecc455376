"""The best-so-far figure (``ga.assess``, docs/method.md §9): drawn by coevo plot and shown by
coevo report for the runs that re-evaluated their best sets, from their generations tables."""

from __future__ import annotations

from typer.testing import CliRunner

import coevo
from coevo.cli import app

TINY = ["ga.generations=3", "ga.trials=6", "ga.population=4", "ga.episodes=3",
        "ga.fitness_episodes=2", "simulator.steps=15"]  # fmt: skip


def test_plot_and_report_show_the_best_so_far(tmp_path):
    from coevo.analysis.plot import make_figures
    from coevo.analysis.report import write_report

    runner = CliRunner()
    args = ["sweep", "case=evolve_evolve,hand_fixed", "seeds=0-1", "ga.assess=0,2", *TINY]
    assert runner.invoke(app, [*args, "--out", str(tmp_path), "-q"]).exit_code == 0
    made = make_figures(tmp_path, dpi=30)
    names = {p.name for p in made.files}
    assert {"best_so_far.png", "best_so_far.svg"} <= names
    from synthetic_runs import build_figures

    from coevo.analysis.plot import analyse

    (fig,) = [f for stem, _, f in build_figures(analyse(tmp_path)) if stem == "best_so_far"]
    gids = [str(line.get_gid()) for line in fig.axes[0].get_lines()]
    g = coevo.load(tmp_path).generations
    on = g[g.variant.str.contains("ga.assess=2")]
    assert set(on.case) == {"evolve_evolve", "hand_fixed"} and on.best_so_far.notna().all()
    # a line each for the two groups with ga.assess=2, none for those without
    assert sorted(gid.split(":")[0] for gid in gids) == ["assessed"] * 2 + ["best_so_far"] * 2
    for _, run in on.groupby("config_hash"):
        run = run.sort_values("generation")
        assert run.best_so_far.notna().all() and run.best_so_far.iloc[0] != run.assessed.iloc[0]
    html = write_report(tmp_path).read_text()
    assert 'id="best_so_far"' in html or "best_so_far" in html
    assert "Best so far (ga.assess" in html  # its caption


def test_the_in_budget_incumbent_draws_no_dotted_line(tmp_path):
    """ga.incumbent=best_trial re-evaluates a set only when the incumbent changes (``assessed``
    NaN elsewhere): its best-so-far is drawn, no dotted line of each generation's set."""
    from synthetic_runs import build_figures

    from coevo.analysis.plot import analyse

    args = ["sweep", "case=hand_fixed", "seeds=0-1", "ga.assess=2", "ga.incumbent=best_trial"]
    r = CliRunner().invoke(app, [*args, *TINY, "--out", str(tmp_path), "-q"])
    assert r.exit_code == 0, r.output
    assert coevo.load(tmp_path).generations.assessed.isna().any()
    (fig,) = [f for stem, _, f in build_figures(analyse(tmp_path)) if stem == "best_so_far"]
    gids = [str(line.get_gid()).split(":")[0] for line in fig.axes[0].get_lines()]
    assert gids == ["best_so_far"] and len(fig.legends[0].get_texts()) == 1
