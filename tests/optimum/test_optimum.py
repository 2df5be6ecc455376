"""``coevo optimum``: the best behaviour set of a config, checked against brute force on the
corridor example task (2^6 behaviour sets), the sampled search on lifting, the command line on
both built-in tasks, and :func:`coevo.optimum.find_optimum`."""

from __future__ import annotations

import json
import math
from itertools import product
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import numeric_versions
from typer.testing import CliRunner

from coevo import optimum, tasks
from coevo.agent.behaviours import percept_masks
from coevo.agent.structure import alpha_schedule, permutations, structure_index
from coevo.cli import app
from coevo.config import compose, to_config, to_dict
from coevo.evolution.fitness import trial_fitness
from coevo.lifetime import draw_lifetimes, evaluate, set_threads
from coevo.optimum import sets
from coevo.streams import generation_streams

QUICK = optimum.Procedure(refine=16, refine_trials=32, top=8, select_trials=64, target_se=0.003)


def corridor_config(*extra):
    return to_config(compose(["simulator=corridor", "ga.episodes=4", "ga.fitness_episodes=2",
                              *extra]))  # fmt: skip


def brute_force(cfg, trials: int = 3000) -> dict[tuple, float]:
    """Every behaviour set's mean trial fitness on the same ``trials`` lifetimes."""
    task = tasks.get(cfg.simulator.name)
    sim, st, g = cfg.simulator, cfg.structure, cfg.ga
    states = task.states(sim)
    learned = st.mode == "learned"
    episodes = g.episodes if learned else g.fitness_episodes
    sets = list(product((0, 1), repeat=sum(states)))
    activity = np.zeros((len(sets), task.n, max(states)), dtype=np.uint8)
    for i, bits in enumerate(sets):
        o = 0
        for b, s in enumerate(states):
            activity[i, b, :s] = bits[o : o + s]
            o += s
    masks = percept_masks(activity, task.state_of_percept(sim))
    draws = draw_lifetimes(generation_streams(99, 1), task, sim, trials, episodes, st.candidates)
    fixed = structure_index(task.index(st.order), permutations(task.n))
    out = {}
    for i, bits in enumerate(sets):
        life = evaluate(
            task, sim, np.repeat(masks[i : i + 1], trials, axis=0), draws,
            alpha_schedule(st.alpha0, st.alpha_decay, episodes), learn=learned, fixed=fixed,
        )  # fmt: skip
        out[bits] = float(trial_fitness(life.episode_reward, g.fitness_episodes).mean())
    return out


def flat(tables: dict[str, list[int]]) -> tuple:
    return tuple(v for table in tables.values() for v in table)


@pytest.mark.parametrize("case", ["evolve_fixed", "hand_learn"])
def test_the_corridor_optimum_is_the_brute_force_best(corridor, case):
    cfg = corridor_config(f"case={case}")
    result = optimum.search(cfg, QUICK)
    s = result.summary
    truth = brute_force(cfg)
    best = max(truth.values())
    assert s["exhaustive"] and s["sets_searched"] == s["sets_total"] == 256
    assert s["best_se"] <= 0.003 and s["target_se_met"]
    chosen = truth[flat(s["best_behaviours"])]
    assert chosen >= best - 0.01  # the winner is (one of) the best
    assert abs(s["best_fitness"] - chosen) < 5 * s["best_se"] + 0.01
    hand = tuple(np.asarray(corridor.hand_activity(cfg.simulator)).ravel().tolist())
    assert abs(s["hand_fitness"] - truth[hand]) < 0.02
    assert s["best_minus_hand"] == pytest.approx(s["best_fitness"] - s["hand_fitness"])
    c = result.classes
    assert c["sets"].sum() == 256 and (np.diff(c["fitness"]) < 0).all()
    assert c["phenotypes"].sum() == s["phenotype_classes"]


def test_a_fixed_structure_merges_sets_with_the_same_controller(corridor):
    """With the hand structure [Hold, Back, Forward, Dash], the sets that put the same behaviour
    in control at each of the 4 percepts are one class: counted here by brute force."""
    cfg = corridor_config("case=evolve_fixed")
    ctx = sets.context(cfg)
    reps, counts, n, exhaustive = sets.enumerate_sets(ctx, QUICK, 0, None)
    sop = corridor.state_of_percept(cfg.simulator)
    order = corridor.index(cfg.structure.order)
    controllers = set()
    for bits in product((0, 1), repeat=8):
        act = np.array(bits).reshape(4, 2)
        ctrl = tuple(next((b for b in order if act[b, sop[b, p]]), -1) for p in range(sop.shape[1]))
        controllers.add(ctrl)
    assert len(reps) == len(controllers) and counts.sum() == 256 == n and exhaustive
    learned = sets.enumerate_sets(sets.context(corridor_config()), QUICK, 0, None)
    assert len(learned[0]) == 256  # a learned structure sees the whole mask


def test_the_reported_value_comes_from_fresh_draws(corridor):
    s = optimum.search(corridor_config("case=evolve_fixed"), QUICK).summary
    top = s["runner_ups"][0]
    assert top["behaviours"] == s["best_behaviours"]
    assert s["best_fitness"] != top["select_fitness"]  # not the selecting draws
    assert s["best_trials"] >= 256
    assert s["stage_trials"]["confirm"] == 2 * s["best_trials"]


def test_same_config_same_optimum_any_threads(corridor):
    cfg = corridor_config("case=evolve_learn")
    try:
        set_threads(1)
        one = optimum.search(cfg, QUICK).summary
        set_threads(0)
        two = optimum.search(cfg, QUICK).summary
    finally:
        set_threads(0)
    for key in ("best_fitness", "best_se", "best_behaviours", "hand_fitness", "runner_ups"):
        assert one[key] == two[key]


def test_a_large_space_is_sampled(tmp_path):
    cfg = to_config(compose(["case=evolve_fixed", "simulator.steps=5", "ga.fitness_episodes=1"]))
    proc = optimum.Procedure(
        exhaustive_limit=1000, sample=300, refine=20, refine_trials=8, top=5, select_trials=16,
        target_se=0.01,
    )  # fmt: skip
    result = optimum.search(cfg, proc)
    s = result.summary
    assert not s["exhaustive"] and s["sets_searched"] == 300 and s["sets_total"] == 2**21
    assert result.classes["sets"].sum() == 300
    optimum.write(tmp_path, result)
    table = pd.read_parquet(tmp_path / "optimum.parquet")
    assert list(table.columns) == ["fitness", "sets", "phenotypes", "set"]
    decoded = optimum.decode_set(to_dict(cfg), table["set"].iloc[0])
    assert list(decoded) == list(tasks.get("lifting").behaviours)
    assert [len(v) for v in decoded.values()] == [1, 6, 2, 6, 6]


def invoke(*args):
    return CliRunner().invoke(app, ["optimum", *args])


QUICK_CLI = ["--refine", "16", "--refine-trials", "8", "--top", "4", "--select-trials", "16",
             "--target-se", "0.01", "-q"]  # fmt: skip


@pytest.mark.parametrize(
    "overrides",
    [
        ["case=hand_fixed", "simulator.steps=5", "ga.fitness_episodes=1"],
        ["simulator=navigation", "case=evolve_fixed", "simulator.steps=4", "ga.fitness_episodes=1"],
        ["simulator=navigation", "case=hand_learn", "simulator.steps=4", "ga.episodes=2",
         "ga.fitness_episodes=1"],
    ],
)  # fmt: skip
def test_optimum_from_the_command_line(tmp_path, overrides):
    extra = ["--exhaustive-limit", "4096", "--sample", "200"]
    r = invoke(*overrides, "--out", str(tmp_path), *QUICK_CLI, *extra)
    assert r.exit_code == 0, r.output
    s = json.loads((tmp_path / "optimum.json").read_text())
    for key in ("best_fitness", "best_se", "best_behaviours", "config", "sets_searched",
                "exhaustive", "seed", "stage_trials", "runner_ups", "procedure"):  # fmt: skip
        assert key in s
    assert s["config"] == to_dict(compose(overrides))
    assert s["versions"] == numeric_versions()
    assert math.isfinite(s["best_fitness"]) and s["best_se"] <= 0.01
    assert f"{s['best_fitness']:+.4f}" in r.stdout
    assert pd.read_parquet(tmp_path / "optimum.parquet")["sets"].sum() == s["sets_searched"]
    again = invoke(*overrides, "--out", str(tmp_path), *QUICK_CLI, *extra)
    assert again.exit_code == 0 and "already complete" in again.stdout
    other = invoke("case=hand_fixed", "seed=4", "--out", str(tmp_path), *QUICK_CLI, *extra)
    assert other.exit_code == 2 and "another config" in other.stderr
    older = {**s["config"], "behaviours": {"kind": s["config"]["behaviours"]["kind"]}}
    (tmp_path / "optimum.json").write_text(  # older code, whose schema lacked some keys
        json.dumps({**s, "code_digest": "older", "config": older})
    )
    stale = invoke(*overrides, "--out", str(tmp_path), *QUICK_CLI, *extra)
    assert stale.exit_code == 0 and "made by other coevo code" in stale.stderr
    assert json.loads((tmp_path / "optimum.json").read_text())["best_fitness"] == s["best_fitness"]


@pytest.mark.parametrize(
    "args, message",
    [
        (["--top", "0"], "--top 0 is out of range"),
        (["--top", "9", "--refine", "8"], "--top 9 must be at most --refine 8"),
        (["--target-se", "0"], "--target-se 0.0 is out of range"),
        (["ga.nope=1"], "unknown key 'ga.nope'"),
        (["seed=1,2"], "is a sweep"),
        (["case=elsewhere"], "unknown option 'elsewhere' for case"),
    ],
)
def test_bad_optimum_input_is_one_line_exit_2(tmp_path, args, message):
    r = invoke(*args, "--out", str(tmp_path / "o"))
    assert r.exit_code == 2, r.output
    assert message in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()


def test_optimum_needs_an_out_folder():
    r = invoke("case=hand_fixed")
    assert r.exit_code == 2


# --- find_optimum --------------------------------------------------------------------------------


def fake(folder: Path, overrides, fitness: float, exhaustive=True, se=0.001) -> None:
    folder.mkdir(parents=True)
    data = {"best_fitness": fitness, "best_se": se, "exhaustive": exhaustive,
            "config": to_dict(compose(overrides))}  # fmt: skip
    (folder / "optimum.json").write_text(json.dumps(data))


def test_find_optimum_matches_the_effective_config(tmp_path):
    fake(tmp_path / "a" / "fixed", ["case=hand_fixed"], 1.146)
    fake(tmp_path / "learned", ["case=evolve_learn"], 1.0)
    fake(tmp_path / "b" / "learned-exact", ["case=hand_learn", "structure.search=exact"], 1.05)
    fake(tmp_path / "sampled", ["case=hand_fixed"], 1.2, exhaustive=False)
    fake(tmp_path / ".hidden", ["case=hand_fixed"], 9.0)

    def find(*overrides):
        found = optimum.find_optimum(tmp_path, to_dict(compose(list(overrides))))
        return None if found is None else found["best_fitness"]

    # fixed: the behaviours, the seed, ga.* and the prior do not count; exhaustive first
    assert find("case=evolve_fixed", "seed=3", "ga.episodes=30", "ga.credit=lifetime") == 1.146
    assert find("case=evolve_fixed", "structure.prior=inherited") == 1.146
    assert find("case=evolve_fixed", "structure.order=[PushMore,Stop,SlowDown,HurryUp,"
                "DontGoFast]") is None  # fmt: skip
    assert find("case=evolve_fixed", "simulator.steps=50") is None
    # learned: the search and the lifetime count
    assert find("case=evolve_learn", "ga.population=40") == 1.0
    assert find("case=evolve_learn", "ga.episodes=30") is None
    assert find("case=evolve_learn", "structure.search=exact") == 1.05
    assert find("case=evolve_learn", "structure.candidates=5") is None
    assert find("case=hand_learn", "structure.search=exact", "structure.candidates=5") == 1.05
    assert find("simulator=navigation", "case=hand_fixed") is None
    path = optimum.find_optimum(tmp_path, to_dict(compose(["case=hand_fixed"])))["path"]
    assert path == str(tmp_path / "a" / "fixed" / "optimum.json")


def test_find_optimum_follows_a_symlinked_folder_once(tmp_path):
    """An optimum kept elsewhere and linked into the tree is found; a link back up the tree (a
    loop) is entered once, not forever."""
    from coevo.analysis.plot import _has_optimum

    tree, elsewhere = tmp_path / "tree", tmp_path / "elsewhere"
    (tree / "runs").mkdir(parents=True)
    fake(elsewhere / "fixed", ["case=hand_fixed"], 1.146)
    assert not _has_optimum(tree) and optimum.scan_optima(tree) == []
    (tree / "optima").symlink_to(elsewhere, target_is_directory=True)
    (elsewhere / "fixed" / "loop").symlink_to(tree, target_is_directory=True)
    assert _has_optimum(tree)
    found = optimum.scan_optima(tree)
    assert [d["path"] for d in found] == [str(tree / "optima" / "fixed" / "optimum.json")]
    config = to_dict(compose(["case=evolve_fixed"]))
    assert optimum.find_optimum(tree, config)["best_fitness"] == 1.146


def test_find_optimum_reads_a_runs_config_yaml(tmp_path, small_overrides):
    import yaml

    out = tmp_path / "runs"
    r = CliRunner().invoke(app, ["run", "case=hand_fixed", *small_overrides, "--out", str(out),
                                 "-q"])  # fmt: skip
    assert r.exit_code == 0
    (config_yaml,) = out.rglob("config.yaml")
    config = yaml.safe_load(config_yaml.read_text())
    fake(tmp_path / "opt", ["case=evolve_fixed", "simulator.steps=20"], 0.7)
    assert optimum.find_optimum(tmp_path, config)["best_fitness"] == 0.7
    assert optimum.find_optimum(tmp_path / "runs", config) is None


# --- the optimum in coevo plot --------------------------------------------------------------------


def test_plot_draws_the_optimum_and_the_summary_gives_the_share(tmp_path, small_overrides):
    """A tiny tree: the four cases x 2 seeds, and tiny optima of the fixed and of the learned
    structure (a sample of the sets) beside them. Fig. 3 draws each optimum once per panel, the
    summary gives each case's final fitness as a fraction of its own, and the terminal says it."""
    from synthetic_runs import build_figures

    from coevo.analysis.plot import analyse

    tree = tmp_path / "tree"
    runs = ["sweep", "seeds=0-1", *small_overrides, "--out", str(tree / "runs"), "-j", "1", "-q"]
    r = CliRunner().invoke(app, runs)
    assert r.exit_code == 0, r.output
    extra = [*QUICK_CLI, "--exhaustive-limit", "4096", "--sample", "200"]
    made = {}
    for name, case in (("fixed", "evolve_fixed"), ("learned", "hand_learn")):
        out = tree / "optimum" / name
        r = invoke(f"case={case}", *small_overrides, "--out", str(out), *extra)
        assert r.exit_code == 0, r.output
        made[name] = json.loads((out / "optimum.json").read_text())
    # one of another config: never used
    other = ["case=evolve_fixed", "simulator.steps=10", "ga.fitness_episodes=1"]
    assert invoke(*other, "--out", str(tree / "optimum" / "other"), *extra).exit_code == 0

    r = CliRunner().invoke(app, ["plot", str(tree)])
    assert r.exit_code == 0, r.output
    summary = pd.read_csv(tree / "figures" / "summary.csv").set_index("case")
    for case, name in (("evolve_learn", "learned"), ("evolve_fixed", "fixed"),
                       ("hand_learn", "learned"), ("hand_fixed", "fixed")):  # fmt: skip
        row = summary.loc[case]
        assert row["optimum"] == pytest.approx(made[name]["best_fitness"])
        assert row["optimum_se"] == pytest.approx(made[name]["best_se"])
        assert row["final_of_optimum"] == pytest.approx(row["final_mean"] / row["optimum"])
        assert f"{100 * row['final_of_optimum']:.1f} %" in r.stdout
    assert "share of the optimum of the config" in " ".join(r.stdout.split())

    analysis = analyse(tree)
    assert "optimum" not in " ".join(analysis.warnings)  # its folders are no runs
    (fig3,) = [fig for name, _, fig in build_figures(analysis) if name == "fig3_fitness"]
    (ax,) = [a for a in fig3.axes if a.get_visible()]
    lines = {ln.get_gid(): ln for ln in ax.get_lines() if str(ln.get_gid()).startswith("optimum:")}
    want = {f"optimum:{tree / 'optimum' / n / 'optimum.json'}": made[n] for n in made}
    assert set(lines) == set(want)
    for gid, data in want.items():
        assert set(lines[gid].get_ydata()) == {data["best_fitness"]}
    texts = " ".join(t.get_text() for t in ax.texts)
    assert f"optimum, fixed structure: {made['fixed']['best_fitness']:.3f}" in texts
    assert f"learned structure (stochastic search): {made['learned']['best_fitness']:.3f}" in texts
    assert ax.get_ylim()[1] > max(d["best_fitness"] for d in made.values())  # the ceiling shows
    legend = " ".join(t.get_text() for lg in fig3.legends for t in lg.get_texts())
    assert "the optimum of the config" in legend

    r = CliRunner().invoke(app, ["report", str(tree), "--out", str(tree / "report.html")])
    assert r.exit_code == 0, r.output
    html = (tree / "report.html").read_text()
    assert "<th>optimum</th>" in html and "<th>of the optimum</th>" in html
    for case in ("evolve_learn", "hand_fixed"):  # each group's share, as a percentage
        assert f"{100 * summary.loc[case, 'final_of_optimum']:.1f} %" in html


def test_plot_without_an_optimum_has_no_ceiling(tmp_path, small_overrides):
    from synthetic_runs import build_figures

    from coevo.analysis.plot import analyse

    r = CliRunner().invoke(app, ["run", "case=hand_fixed", *small_overrides, "--out",
                                 str(tmp_path), "-q"])  # fmt: skip
    assert r.exit_code == 0
    analysis = analyse(tmp_path)
    assert analysis.summary["optimum"].isna().all()
    from coevo.analysis.report_tables import SUMMARY_SHOWN, table

    assert "optimum" not in table(analysis.summary, SUMMARY_SHOWN)["keys"]  # no empty column
    assert analysis.summary["final_of_optimum"].isna().all()
    (fig3,) = [fig for name, _, fig in build_figures(analysis) if name == "fig3_fitness"]
    assert not [ln for ax in fig3.axes for ln in ax.get_lines() if "optimum" in str(ln.get_gid())]


def test_an_evolved_structure_has_no_optimum_and_says_so(tmp_path):
    """docs/method.md §9: coevo optimum searches sets for a fixed or a learned structure; with a
    pool of structures it refuses in one line and writes nothing."""
    from typer.testing import CliRunner

    from coevo.cli import app

    r = CliRunner().invoke(app, ["optimum", "case=hand_evolve", "--out", str(tmp_path / "o")])
    assert r.exit_code != 0 and "not case=hand_evolve (structure.mode=evolved)" in r.output
    assert not (tmp_path / "o").exists()
