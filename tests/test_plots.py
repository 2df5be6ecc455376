"""coevo.plots on a tiny synthetic results tree: what is drawn equals the Parquet numbers, the
summary and the pairwise tests equal a hand computation, bad input fails in one line."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from scipy import stats

from coevo import plots
from coevo.results import write_json

G = 8  # generations of every synthetic run
OFF = 6  # ga.mutation_off_after: generations 7 and 8 are bred without mutation
HAND = "Stop>SlowDown>HurryUp>DontGoFast>PushMore"
SWAP = "SlowDown>Stop>HurryUp>DontGoFast>PushMore"  # Stop and SlowDown exchanged
REVERSED = "PushMore>DontGoFast>HurryUp>SlowDown>Stop"
KINDS = {
    "evolve_learn": ("evolved", "learned"),
    "evolve_fixed": ("evolved", "fixed"),
    "hand_learn": ("hand", "learned"),
    "hand_fixed": ("hand", "fixed"),
}

# Generation mean fitness (eq 13) per case and seed, chosen so the summary is easy by hand.
MEANS = {
    "evolve_learn": {
        0: [-0.5, 0.0, 0.2, 0.3, 0.3, 0.4, 0.4, 0.4],
        1: [-0.3, 0.2, 0.4, 0.5, 0.5, 0.6, 0.6, 0.5],
        2: [-0.4, 0.1, 0.3, 0.4, 0.4, 0.5, 0.5, 0.6],
    },
    "hand_learn": {0: [0.8] * G, 1: [0.7] * G},
    "hand_fixed": {0: [1.0] * G, 1: [1.1] * G, 2: [0.9] * G},
}


def _means(case: str, seed: int) -> list[float]:
    """A seed outside MEANS (the corrupt run) gets seed 0's numbers."""
    return MEANS[case].get(seed, MEANS[case][0])


def _best(case: str, seed: int) -> list[float]:
    """Best trial of each generation: mean + 0.5, except one standout (evolve_learn seed 1,
    generation 3: 1.5)."""
    best = [m + 0.5 for m in _means(case, seed)]
    if (case, seed) == ("evolve_learn", 1):
        best[2] = 1.5
    return best


def _rates(case: str, seed: int) -> tuple[list[float], list[float]]:
    if KINDS[case][0] == "hand":
        return [float("nan")] * G, [float("nan")] * G
    hard = [0.2, 0.2, 0.2, 0.19, 0.18 - 0.01 * seed, 0.17, 0.0, 0.0]
    soft = [0.5, 0.5, 0.48, 0.46, 0.44, 0.42 + 0.01 * seed, 0.0, 0.0]
    return hard, soft


def _trajectory(case: str, seed: int) -> pd.DataFrame:
    steps = np.arange(5)
    rows = []
    ctrl = {
        0: ["none", "HurryUp", "PushMore", "Stop", "Stop"],
        1: ["none", "SlowDown", "SlowDown", "DontGoFast", "Stop"],
        2: ["none", "PushMore", "PushMore", "PushMore", "none"],
    }
    for k in steps:
        for r in range(3):
            rows.append(
                {
                    "case": case,
                    "seed": seed,
                    "step": k,
                    "robot": r,
                    "z": 2.0 + 0.1 * r + 0.2 * k + 0.01 * seed,
                    "v": int(k),
                    "tilt": 10.0 - 2 * k,
                    "layer": 0,
                    "controlling": ctrl[r][k],
                    "reward": 0.1,
                }
            )
    return pd.DataFrame(rows)


def _trials(case: str, seed: int) -> pd.DataFrame:
    """Two trials a generation. Final generation: every robot has the hand structure except robot
    0 of trial 1 (SWAP); trial 1 is the champion. Earlier generations: all REVERSED (must be
    ignored by the structure heatmap)."""
    rows = []
    for g in range(1, G + 1):
        for t in range(2):
            final = g == G
            rows.append(
                {
                    "case": case,
                    "seed": seed,
                    "generation": g,
                    "trial": t,
                    "fitness": 0.1 * t,
                    "structure_r0": (SWAP if t == 1 else HAND) if final else REVERSED,
                    "structure_r1": HAND if final else REVERSED,
                    "structure_r2": HAND if final else REVERSED,
                    "episode_reward": [0.0, 0.1],
                }
            )
    return pd.DataFrame(rows)


def make_run(root: Path, case: str, seed: int, search: str = "stochastic") -> Path:
    """A complete run folder with the tables coevo writes (the columns plots reads, and more)."""
    path = root / case / (f"structure.search={search}" if search != "stochastic" else "")
    path = path / f"seed={seed}"
    path.mkdir(parents=True)
    kind, mode = KINDS[case]
    config = {
        "seed": seed,
        "case": case,
        "simulator": {"name": "lifting", "z_goal": 3.0, "tau0": 5.0, "z_init": [2.0, 3.0]},
        "behaviours": {"kind": kind},
        "structure": {"mode": mode, "search": search, "order": HAND.split(">")},
        "ga": {"generations": G, "mutation_off_after": OFF, "trials": 2},
    }
    (path / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    (path / "overrides.yaml").write_text(yaml.safe_dump([f"case={case}", f"seed={seed}"]))
    hard, soft = _rates(case, seed)
    means = _means(case, seed)
    gens = pd.DataFrame(
        {
            "case": case,
            "seed": seed,
            "generation": np.arange(1, G + 1),
            "fitness_mean": means,
            "fitness_std": 0.1,
            "fitness_best": _best(case, seed),
            "fitness_min": -1.0,
            "fitness_median": means,
            "p_hard": hard,
            "p_soft": soft,
            "structure_mode": HAND,
            "structure_share": 0.5,
            "seconds": 0.01,
            "robot_steps_per_s": 1e6,
        }
    )
    gens.to_parquet(path / "generations.parquet", index=False)
    _trials(case, seed).to_parquet(path / "trials.parquet", index=False)
    _trajectory(case, seed).to_parquet(path / "trajectory.parquet", index=False)
    write_json(path / "champion.json", {"case": case, "seed": seed})
    write_json(
        path / "manifest.json",
        {
            "status": "complete",
            "case": case,
            "seed": seed,
            "config_hash": f"{case}-{seed}",
            "final_fitness_mean": means[-1],
        },
    )
    return path


def make_tree(root: Path) -> Path:
    for case, seeds in MEANS.items():
        for seed in seeds:
            make_run(root, case, seed)
    return root


@pytest.fixture(scope="module")
def tree(tmp_path_factory) -> Path:
    """The synthetic sweep, plus one corrupt, one incomplete and one failed run folder."""
    root = make_tree(tmp_path_factory.mktemp("results"))
    bad = make_run(root, "hand_fixed", 7)
    (bad / "trials.parquet").write_bytes(b"not parquet at all")
    incomplete = root / "evolve_learn" / "seed=8"
    incomplete.mkdir()
    (incomplete / "config.yaml").write_text("seed: 8\ncase: evolve_learn\n")
    failed = root / "evolve_learn" / "seed=9"
    failed.mkdir()
    write_json(failed / "failed.json", {"status": "failed", "error": "RuntimeError: boom\nmore"})
    return root


@pytest.fixture(scope="module")
def results(tree: Path) -> plots.Results:
    return plots.load_results(tree)


@pytest.fixture(scope="module")
def report(tree: Path) -> plots.PlotReport:
    return plots.make_figures(tree)


def _group(results: plots.Results, key: str) -> plots.Group:
    return next(g for g in results.groups if g.key == key)


def _by_gid(artists, gid: str):
    found = [a for a in artists if a.get_gid() == gid]
    assert len(found) == 1, f"{gid}: {[a.get_gid() for a in artists]}"
    return found[0]


def _matrix(case: str, column: str = "fitness_mean") -> np.ndarray:
    if column == "fitness_mean":
        return np.array([MEANS[case][s] for s in sorted(MEANS[case])])
    if column == "fitness_best":
        return np.array([_best(case, s) for s in sorted(MEANS[case])])
    index = 0 if column == "p_hard" else 1
    return np.array([_rates(case, s)[index] for s in sorted(MEANS[case])])


# --------------------------------------------------------------------------- loading


def test_loading_groups_skips_and_warns(results: plots.Results) -> None:
    assert [g.key for g in results.groups] == ["evolve_learn", "hand_learn", "hand_fixed"]
    assert [g.seeds for g in results.groups] == [[0, 1, 2], [0, 1], [0, 1, 2]]
    assert results.runs == 8
    assert results.skipped == 3
    text = "\n".join(results.warnings)
    assert len(results.warnings) == 3
    assert "seed=7: trials.parquet is unreadable" in text
    assert "seed=8: incomplete (no manifest.json)" in text
    assert "seed=9: failed (RuntimeError: boom more)" in text
    assert all("\n" not in w for w in results.warnings)
    assert [g.colour for g in results.groups] == ["C0", "C2", "C3"]  # the paper case's colour


def test_variants_are_told_apart_by_config(tmp_path: Path) -> None:
    make_run(tmp_path, "evolve_learn", 0)
    make_run(tmp_path, "evolve_learn", 1)
    make_run(tmp_path, "evolve_learn", 0, search="exact")
    make_run(tmp_path, "hand_fixed", 0)
    res = plots.load_results(tmp_path)
    assert [(g.key, g.seeds) for g in res.groups] == [
        ("evolve_learn [structure.search=exact]", [0]),
        ("evolve_learn [structure.search=stochastic]", [0, 1]),
        ("hand_fixed [structure.search=stochastic]", [0]),
    ]
    assert res.groups[0].label == "1) beh. evolution & str. learning [structure.search=exact]"


def test_variant_labels_ignore_seed_case_and_the_case_keys() -> None:
    base = {
        "seed": 0,
        "case": "evolve_learn",
        "behaviours": {"kind": "evolved"},
        "structure": {"mode": "learned"},
        "ga": {"p_hard": 0.2},
    }
    other = {
        **base,
        "seed": 5,
        "case": "hand_fixed",
        "behaviours": {"kind": "hand"},
        "structure": {"mode": "fixed"},
    }
    assert plots.variant_labels([base, other]) == ["", ""]
    odd = {**base, "structure": {"mode": "fixed"}, "ga": {"p_hard": 0.3}}  # mode overridden
    assert plots.variant_labels([base, odd]) == [
        "ga.p_hard=0.2",
        "ga.p_hard=0.3, structure.mode=fixed",
    ]


def test_duplicate_runs_in_two_sweeps_count_once(tmp_path: Path) -> None:
    make_run(tmp_path / "a", "hand_fixed", 0)
    make_run(tmp_path / "a", "hand_fixed", 1)
    make_run(tmp_path / "b", "hand_fixed", 0)
    res = plots.load_results(tmp_path)
    assert res.groups[0].seeds == [0, 1] and res.skipped == 1
    assert "duplicate of" in res.warnings[0]


# --------------------------------------------------------------------------- statistics


def test_summary_matches_hand_computation(results: plots.Results) -> None:
    s = plots.summarise(results.groups).set_index("case")
    el = s.loc["evolve_learn"]
    assert el["seeds"] == 3 and el["generations"] == G
    assert el["final_mean"] == pytest.approx(0.5)  # (0.4 + 0.5 + 0.6) / 3
    assert el["final_std"] == pytest.approx(0.1)
    # The percentile bootstrap of 3 values: 1/27 = 3.7 % of resamples are all the minimum, more
    # than the 2.5 % tail, so the interval is exactly [min, max] = [0.4, 0.6].
    assert (el["final_ci_low"], el["final_ci_high"]) == pytest.approx((0.4, 0.6))
    # Last 6 generations per seed: 2.0/6, 3.1/6, 2.7/6; their mean is 7.8/18.
    assert el["last6_mean"] == pytest.approx(7.8 / 18)
    assert el["final_best_mean"] == pytest.approx(1.0)
    assert (el["best_trial"], el["best_seed"], el["best_generation"]) == (1.5, 1, 3)
    # Mean curve -0.4, 0.1, 0.3, 0.4, 0.4, 0.5, 0.5, 0.5: 90 % of the rise of 0.9 is 0.81 above
    # -0.4, first reached at generation 6 (0.9 above; generation 4 is only 0.8 above).
    assert el["gen_to_90"] == 6
    hf = s.loc["hand_fixed"]
    assert hf["final_mean"] == pytest.approx(1.0) and hf["final_std"] == pytest.approx(0.1)
    assert pd.isna(hf["gen_to_90"])  # a flat line has no generation at which it rises to 90 %
    assert hf["last6_mean"] == pytest.approx(1.0)
    hl = s.loc["hand_learn"]
    assert hl["final_mean"] == pytest.approx(0.75) and hl["seeds"] == 2


def test_bootstrap_ci_is_the_documented_percentile_bootstrap() -> None:
    rng = np.random.default_rng(42)
    values = rng.normal(size=(30, 4))
    low, high = plots.bootstrap_ci(values)
    idx = np.random.default_rng(plots.BOOTSTRAP_SEED).integers(0, 30, size=(plots.RESAMPLES, 30))
    means = values[idx].mean(axis=1)
    np.testing.assert_allclose(low, np.quantile(means, 0.025, axis=0))
    np.testing.assert_allclose(high, np.quantile(means, 0.975, axis=0))
    ref = stats.bootstrap((values[:, 0],), np.mean, method="percentile", random_state=1)
    assert low[0] == pytest.approx(ref.confidence_interval.low, abs=0.05)
    assert high[0] == pytest.approx(ref.confidence_interval.high, abs=0.05)
    one = plots.bootstrap_ci(np.array([[1.0, 2.0]]))
    np.testing.assert_allclose(one, [[1.0, 2.0], [1.0, 2.0]])


def test_generation_to_reach_from_a_negative_start() -> None:
    gens = np.arange(1, 6)
    # 90 % of the rise from -1 to -0.1 is 0.81: first reached at -0.18 (generation 3). As a ratio
    # to the final level it would be meaningless: 0.9 * -0.1 = -0.09 lies above the final -0.1.
    assert plots.generation_to_reach(np.array([-1.0, -0.5, -0.18, -0.15, -0.1]), gens) == 3
    assert plots.generation_to_reach(np.array([0.5, 0.4, 0.3, 0.3, 0.2]), gens) is None
    # a rise within the seed-to-seed noise is no rise
    wobble = np.array([0.80, 0.81, 0.80, 0.82, 0.81])
    assert plots.generation_to_reach(wobble, gens, noise=0.03) is None
    assert plots.generation_to_reach(wobble, gens, noise=0.0) == 2


def test_pairwise_comparisons_match_hand_computation(results: plots.Results) -> None:
    c = plots.compare(results.groups)
    assert list(zip(c["a"], c["b"], strict=True)) == [
        ("evolve_learn", "hand_learn"),
        ("evolve_learn", "hand_fixed"),
        ("hand_learn", "hand_fixed"),
    ]
    row = c.iloc[1]  # evolve_learn [0.4, 0.5, 0.6] vs hand_fixed [1.0, 1.1, 0.9]
    assert (row["n_a"], row["n_b"], row["U"]) == (3, 3, 0)
    assert row["diff"] == pytest.approx(-0.5)
    assert row["p_mwu"] == pytest.approx(0.1)  # exact: 2 of the 20 orderings are as extreme
    assert row["a12"] == 0 and row["rank_biserial"] == -1
    assert row["hedges_g"] == pytest.approx(-5 * (1 - 3 / 15))  # d = -0.5 / 0.1, J = 0.8
    welch = stats.ttest_ind([0.4, 0.5, 0.6], [1.0, 1.1, 0.9], equal_var=False)
    assert row["t_welch"] == pytest.approx(-0.5 / np.sqrt(0.02 / 3))
    assert row["p_welch"] == pytest.approx(welch.pvalue)
    np.testing.assert_allclose(c["p_mwu"], [0.2, 0.1, 0.2])  # 1 of 10 orderings, two-sided
    np.testing.assert_allclose(c["p_holm"], [0.4, 0.3, 0.4])  # 3 * 0.1, max(0.3, 2 * 0.2)


def test_holm_keeps_order_and_nan() -> None:
    np.testing.assert_allclose(plots.holm([0.01, np.nan, 0.04, 0.03]), [0.03, np.nan, 0.06, 0.06])


# --------------------------------------------------------------------------- figures


def test_fig3_draws_the_parquet_numbers(results: plots.Results) -> None:
    fig = plots.fig3(results.groups)
    ax = fig.axes[0]
    lines = ax.get_lines()
    gens = np.arange(1, G + 1)
    for case in MEANS:
        mean, best = _matrix(case), _matrix(case, "fitness_best")
        line = _by_gid(lines, f"mean:{case}")
        np.testing.assert_array_equal(line.get_xdata(), gens)
        np.testing.assert_allclose(line.get_ydata(), mean.mean(axis=0))
        dotted = _by_gid(lines, f"best:{case}")
        assert dotted.get_linestyle() == ":" and dotted.get_color() == line.get_color()
        np.testing.assert_allclose(dotted.get_ydata(), best.mean(axis=0))
        band = _by_gid(ax.collections, f"band:{case}")
        verts = band.get_paths()[0].vertices
        low, high = plots.bootstrap_ci(mean)
        for g, lo, hi in zip(gens, low, high, strict=True):
            ys = verts[np.isclose(verts[:, 0], g), 1]
            assert ys.min() == pytest.approx(lo) and ys.max() == pytest.approx(hi)
        assert np.all(low <= mean.mean(axis=0) + 1e-12) and np.all(mean.mean(axis=0) <= high)
    off = _by_gid(lines, f"mutation_off:{OFF}")
    np.testing.assert_allclose(off.get_xdata(), [OFF + 0.5, OFF + 0.5])
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "1) beh. evolution & str. learning (n=3)" in legend
    assert "4) hand-designed beh. & str. (n=3)" in legend
    assert any("95 % bootstrap CI" in t for t in legend)
    assert ax.get_xlabel() == "generation" and "fitness" in ax.get_ylabel()


def test_fig3_std_band(results: plots.Results) -> None:
    ax = plots.fig3(results.groups, band="std").axes[0]
    verts = _by_gid(ax.collections, "band:evolve_learn").get_paths()[0].vertices
    ys = verts[np.isclose(verts[:, 0], G), 1]
    assert (ys.min(), ys.max()) == pytest.approx((0.4, 0.6))  # 0.5 +- 0.1


def test_fig4_draws_the_trajectory(results: plots.Results) -> None:
    traj = _trajectory("evolve_learn", 2)
    fig = plots.fig4(traj, 3.0, 5.0, "title", [HAND, SWAP, HAND])
    ax_z, ax_t, ax_c = fig.axes[:3]
    for r in range(3):
        z = traj[traj["robot"] == r].sort_values("step")["z"].to_numpy()
        np.testing.assert_allclose(_by_gid(ax_z.get_lines(), f"z:{r}").get_ydata(), z)
    np.testing.assert_allclose(_by_gid(ax_z.get_lines(), "z_goal").get_ydata(), [3.0, 3.0])
    tilt = _by_gid(ax_t.get_lines(), "tilt")
    np.testing.assert_allclose(tilt.get_ydata(), 10.0 - 2 * np.arange(5))
    np.testing.assert_allclose(_by_gid(ax_t.get_lines(), "tau0").get_ydata(), [5.0, 5.0])
    image = _by_gid(ax_c.images, "controlling")
    code = {n: i for i, n in enumerate([*plots.HAND_ORDER, "none"])}
    expected = [
        [code[n] for n in row]
        for row in (
            ["none", "HurryUp", "PushMore", "Stop", "Stop"],
            ["none", "SlowDown", "SlowDown", "DontGoFast", "Stop"],
            ["none", "PushMore", "PushMore", "PushMore", "none"],
        )
    ]
    np.testing.assert_array_equal(np.asarray(image.get_array()), expected)
    right = _by_gid(fig.axes, "structures")
    labels = [t.get_text() for t in right.get_yticklabels()]
    assert labels == ["St>SD>HU>DGF>PM", "SD>St>HU>DGF>PM", "St>SD>HU>DGF>PM"]


def test_structures_heatmap_counts_final_generation_robots(results: plots.Results) -> None:
    fig = plots.structures_figure(results.groups)
    panels = {ax.get_gid(): ax for ax in fig.axes if ax.get_gid()}
    assert set(panels) == {"structure:evolve_learn", "structure:hand_learn", "structure:hand"}
    # evolve_learn: 3 seeds x 2 trials x 3 robots = 18 final structures, 3 of them SWAP.
    expected = np.eye(5)
    expected[:2, :2] = [[15 / 18, 3 / 18], [3 / 18, 15 / 18]]
    np.testing.assert_allclose(panels["structure:evolve_learn"].images[0].get_array(), expected)
    np.testing.assert_allclose(panels["structure:hand"].images[0].get_array(), np.eye(5))
    assert [t.get_text() for t in panels["structure:hand"].get_xticklabels()] == list(
        plots.HAND_ORDER
    )
    assert _group(results, "evolve_learn").top_structure() == (HAND, pytest.approx(15 / 18))
    assert "most common (83 %)" in panels["structure:evolve_learn"].get_title()


def test_mutation_rates_only_for_evolving_cases(results: plots.Results) -> None:
    fig = plots.mutation_figure(results.groups)
    for ax, column in zip(fig.axes[:2], ("p_hard", "p_soft"), strict=True):
        gids = {line.get_gid() for line in ax.get_lines()}
        assert gids == {f"{column}:evolve_learn", f"mutation_off:{OFF}"}
        line = _by_gid(ax.get_lines(), f"{column}:evolve_learn")
        np.testing.assert_allclose(line.get_ydata(), _matrix("evolve_learn", column).mean(axis=0))


# --------------------------------------------------------------------------- make_figures


def test_make_figures_writes_every_file(tree: Path, report: plots.PlotReport) -> None:
    out = tree / "figures"
    names = {p.name for p in report.files}
    for stem in plots.FIGURES:
        assert {f"{stem}.png", f"{stem}.svg"} <= names
        assert (out / f"{stem}.png").read_bytes()[:4] == b"\x89PNG"
        assert (out / f"{stem}.svg").read_text().lstrip().startswith("<?xml")
    assert {"summary.csv", "comparisons.csv"} <= names and len(names) == 10
    assert all(p.parent == out and p.exists() for p in report.files)
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no temporary files left
    assert (report.runs, report.skipped, len(report.warnings)) == (8, 3, 3)
    csv = pd.read_csv(out / "summary.csv").set_index("case")
    assert csv.loc["evolve_learn", "final_mean"] == pytest.approx(0.5)
    assert csv.loc["evolve_learn", "gen_to_90"] == 6
    assert list(csv.reset_index().columns) == list(report.summary.columns)
    numeric = report.summary.select_dtypes("number").columns
    np.testing.assert_allclose(csv.reset_index()[numeric], report.summary[numeric].astype(float))
    assert len(pd.read_csv(out / "comparisons.csv")) == 3


def test_make_figures_picks_the_best_seed_for_fig4(tree: Path, results: plots.Results) -> None:
    _, _, title, path = plots._fig4_source(results, None, [])
    assert path.name == "seed=2" and path.parent.name == "evolve_learn"  # final 0.6 is best
    assert "1) beh. evolution & str. learning, seed 2" in title
    assert plots._champion_structures(path) == [SWAP, HAND, HAND]  # trial 1 is the champion


def test_run_option_chooses_fig4(tree: Path, tmp_path: Path) -> None:
    single = tmp_path / "single"
    shutil.copytree(tree / "hand_fixed" / "seed=1", single / "hand_fixed" / "seed=1")
    rep = plots.make_figures(single, out=tmp_path / "out", run=tree / "hand_learn" / "seed=0")
    assert rep.runs == 1 and rep.comparisons.empty and (tmp_path / "out" / "summary.csv").exists()
    assert {p.parent for p in rep.files} == {tmp_path / "out"}
    svg = (tmp_path / "out" / "fig4_trajectory.svg").read_text()  # text kept as text in the SVG
    assert "hand-designed beh. &amp; str. learning, seed 0 (final mean fitness +0.800)" in svg


def test_print_report(report: plots.PlotReport) -> None:
    from rich.console import Console

    console = Console(record=True, width=200)
    plots.print_report(report, console)
    text = console.export_text()
    assert "evolve_learn" in text and "+0.500 [+0.400, +0.600]" in text
    assert "Mann-Whitney" in text and "8 runs used, 3 skipped" in text
    assert "trials.parquet is unreadable" in text


# --------------------------------------------------------------------------- bad input


def _one_line_error(root: Path, **kwargs) -> str:
    with pytest.raises(plots.PlotError) as info:
        plots.make_figures(root, **kwargs)
    message = str(info.value)
    assert "\n" not in message and message
    return message


def test_missing_folder(tmp_path: Path) -> None:
    assert "does not exist" in _one_line_error(tmp_path / "nope")


def test_no_complete_runs(tmp_path: Path) -> None:
    assert "no run folders" in _one_line_error(tmp_path)
    run = tmp_path / "evolve_learn" / "seed=0"
    run.mkdir(parents=True)
    (run / "config.yaml").write_text("seed: 0\n")
    message = _one_line_error(tmp_path)
    assert "no complete runs" in message and "incomplete" in message
    assert not (tmp_path / "figures").exists()


def test_corrupt_parquet_alone_is_an_error(tmp_path: Path) -> None:
    run = make_run(tmp_path, "hand_fixed", 0)
    (run / "generations.parquet").write_bytes(b"PAR1 garbage")
    message = _one_line_error(tmp_path)
    assert "no complete runs" in message and "generations.parquet is unreadable" in message


def test_corrupt_parquet_among_many_is_a_warning(tmp_path: Path) -> None:
    for seed in range(3):
        make_run(tmp_path, "hand_fixed", seed)
    data = (tmp_path / "hand_fixed" / "seed=1" / "generations.parquet").read_bytes()
    (tmp_path / "hand_fixed" / "seed=1" / "generations.parquet").write_bytes(data[:100])
    res = plots.load_results(tmp_path)
    assert res.groups[0].seeds == [0, 2] and res.skipped == 1
    assert len(res.warnings) == 1 and "seed=1: generations.parquet is unreadable" in res.warnings[0]


def test_truncated_run_is_skipped(tmp_path: Path) -> None:
    make_run(tmp_path, "hand_fixed", 0)
    short = make_run(tmp_path, "hand_fixed", 1)
    gens = pd.read_parquet(short / "generations.parquet")
    gens.iloc[:3].to_parquet(short / "generations.parquet", index=False)
    res = plots.load_results(tmp_path)
    assert res.groups[0].seeds == [0]
    assert "has 3 of 8 generations" in res.warnings[0]


def test_bad_run_option(tree: Path, tmp_path: Path) -> None:
    assert "does not exist" in _one_line_error(tree, run=tmp_path / "nope", out=tmp_path / "o")
    message = _one_line_error(tree, run=tree / "evolve_learn" / "seed=9", out=tmp_path / "o")
    assert "not a complete run folder: failed" in message
    message = _one_line_error(tree, run=tree / "hand_fixed" / "seed=7", out=tmp_path / "o")
    assert "trials.parquet is unreadable" in message
    assert not (tmp_path / "o").exists()


def test_out_not_writable(tree: Path, tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert "cannot be created" in _one_line_error(tree, out=blocker / "figures")


def test_fig4_falls_back_when_the_best_trajectory_is_unusable(tmp_path: Path) -> None:
    for seed in range(3):
        make_run(tmp_path, "evolve_learn", seed)
    best = tmp_path / "evolve_learn" / "seed=2"
    pd.DataFrame({"step": [0]}).to_parquet(best / "trajectory.parquet")  # readable, wrong columns
    res = plots.load_results(tmp_path)
    warnings: list[str] = []
    traj, _, title, path = plots._fig4_source(res, None, warnings)
    assert path.name == "seed=1" and "seed 1" in title and len(traj) == 15
    assert len(warnings) == 1 and "seed=2" in warnings[0] and "next best seed" in warnings[0]


def test_runs_of_one_group_with_other_lengths_are_skipped(tmp_path: Path) -> None:
    for seed in range(2):
        make_run(tmp_path, "hand_fixed", seed)
    for seed in range(2):  # configs without ga.generations: only the group can tell
        cfg = tmp_path / "hand_fixed" / f"seed={seed}" / "config.yaml"
        data = yaml.safe_load(cfg.read_text())
        del data["ga"]["generations"]
        cfg.write_text(yaml.safe_dump(data))
    short = tmp_path / "hand_fixed" / "seed=1" / "generations.parquet"
    pd.read_parquet(short).iloc[:5].to_parquet(short, index=False)
    res = plots.load_results(tmp_path)
    assert res.groups[0].seeds == [0] and res.skipped == 1
    assert "5 generations" in res.warnings[0]
