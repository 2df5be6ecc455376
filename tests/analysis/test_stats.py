"""coevo.analysis.stats and the labels of coevo.analysis.groups, against hand computation: the
summary of a synthetic tree, bootstrap intervals, Holm, the Wilcoxon signed-rank test on known
examples, which pairs are compared (families), paired or not, and what one-run and identical
groups get."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sp
from synthetic_runs import G, make_run, make_tree

from coevo.analysis import stats
from coevo.analysis.groups import Group, common_changes, facets, labels, make_groups
from coevo.analysis.load import load


@pytest.fixture(scope="module")
def groups(tmp_path_factory) -> list[Group]:
    root = make_tree(tmp_path_factory.mktemp("results"))
    warnings: list[str] = []
    found = make_groups(load(root), warnings)
    assert warnings == []
    return found


def group(
    case: str,
    variant: str,
    seeds,
    final,
    flat: dict | None = None,
    defaults: dict | None = None,
) -> Group:
    """A group of hand-made numbers: two generations, the second one's mean fitness ``final``."""
    final = np.asarray(final, dtype=float)
    values = {
        "fitness_mean": np.column_stack([final - 1, final]),
        "fitness_best": np.column_stack([final, final + 0.5]),
        "p_hard": np.zeros((len(final), 2)),
        "p_soft": np.zeros((len(final), 2)),
    }
    runs = pd.DataFrame(
        {
            "seed": list(seeds),
            "path": [f"/r/{case}/{variant}/seed={s}" for s in seeds],
            "config_hash": [f"{case}{variant}{s}" for s in seeds],
            "code_digest": "d",
            "coevo_version": "0.1.0",
        }
    )
    config = {"case": case, "behaviours": {"kind": "evolved"}, "structure": {"mode": "learned"}}
    g = Group("lifting", case, variant, runs, config, defaults, np.array([1, 2]), values)
    g.flat = dict(flat or {})
    # The keys the case uses; without any, a stand-in for the variant, so that families of
    # cases follow the variants.
    g.relevant = dict(g.flat) if flat else {"variant": variant}
    return g


# --------------------------------------------------------------------------- summary


def test_summary_matches_hand_computation(groups: list[Group]) -> None:
    s = stats.summarise(groups).set_index("case")
    assert list(stats.summarise(groups).columns) == stats.SUMMARY_COLUMNS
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
    assert (el["task"], el["seed_list"], el["same_as"], el["note"]) == ("lifting", "0-2", "", "")
    assert el["code_digest"] == "synthetic" and el["variant_label"] == ""
    hf = s.loc["hand_fixed"]
    assert hf["final_mean"] == pytest.approx(1.0) and hf["final_std"] == pytest.approx(0.1)
    assert pd.isna(hf["gen_to_90"])  # a flat line has no generation at which it rises to 90 %
    hl = s.loc["hand_learn"]
    assert hl["final_mean"] == pytest.approx(0.75) and hl["seeds"] == 2


def test_one_run_has_no_interval_and_says_so() -> None:
    s = stats.summarise([group("hand_fixed", "", [3], [0.9])]).iloc[0]
    assert s["final_mean"] == pytest.approx(0.9)
    assert math.isnan(s["final_ci_low"]) and math.isnan(s["final_ci_high"])
    assert math.isnan(s["final_std"]) and s["note"] == stats.ONE_RUN


def test_bootstrap_ci_is_the_documented_percentile_bootstrap() -> None:
    rng = np.random.default_rng(42)
    values = rng.normal(size=(30, 4))
    low, high = stats.bootstrap_ci(values)
    idx = np.random.default_rng(stats.BOOTSTRAP_SEED).integers(0, 30, size=(stats.RESAMPLES, 30))
    means = values[idx].mean(axis=1)
    np.testing.assert_allclose(low, np.quantile(means, 0.025, axis=0))
    np.testing.assert_allclose(high, np.quantile(means, 0.975, axis=0))
    ref = sp.bootstrap((values[:, 0],), np.mean, method="percentile", random_state=1)
    assert low[0] == pytest.approx(ref.confidence_interval.low, abs=0.05)
    assert high[0] == pytest.approx(ref.confidence_interval.high, abs=0.05)
    one_low, one_high = stats.bootstrap_ci(np.array([[1.0, 2.0]]))
    assert np.isnan(one_low).all() and np.isnan(one_high).all() and one_low.shape == (2,)


def test_bootstrap_ci_in_blocks_is_the_whole_computation_to_the_bit() -> None:
    """Large groups are resampled a block at a time: the same numbers as one array."""
    rng = np.random.default_rng(7)
    for shape in [(750, 40), (30, 40), (5,), (400,)]:
        values = rng.normal(size=shape)
        n = shape[0]
        idx = np.random.default_rng(stats.BOOTSTRAP_SEED).integers(0, n, size=(stats.RESAMPLES, n))
        means = values[idx].mean(axis=1)
        low, high = np.quantile(means, [(1 - 0.95) / 2, (1 + 0.95) / 2], axis=0)
        got = stats.bootstrap_ci(values)
        assert np.array_equal(got[0], low) and np.array_equal(got[1], high), shape


def test_generation_to_reach_from_a_negative_start() -> None:
    gens = np.arange(1, 6)
    # 90 % of the rise from -1 to -0.1 is 0.81: first reached at -0.18 (generation 3).
    assert stats.generation_to_reach(np.array([-1.0, -0.5, -0.18, -0.15, -0.1]), gens) == 3
    assert stats.generation_to_reach(np.array([0.5, 0.4, 0.3, 0.3, 0.2]), gens) is None
    wobble = np.array([0.80, 0.81, 0.80, 0.82, 0.81])
    assert stats.generation_to_reach(wobble, gens, noise=0.03) is None
    assert stats.generation_to_reach(wobble, gens, noise=0.0) == 2


def test_seed_list() -> None:
    assert stats.seed_list([5, 0, 1, 2, 7, 8]) == "0-2,5,7-8"
    assert stats.seed_list([3]) == "3"


# --------------------------------------------------------------------------- tests


def test_holm_keeps_order_and_nan() -> None:
    np.testing.assert_allclose(stats.holm([0.01, np.nan, 0.04, 0.03]), [0.03, np.nan, 0.06, 0.06])


def test_wilcoxon_on_known_examples() -> None:
    # d = 1..6, all positive: W+ = 21, the most extreme of 2^6 sign patterns; two-sided exact
    # p = 2 / 64.
    r = stats.wilcoxon(np.arange(1.0, 7.0))
    assert (r["n_pairs"], r["W"], r["rank_biserial_paired"]) == (6, 21.0, 1.0)
    assert r["p_wilcoxon"] == pytest.approx(2 / 64)
    # d = -1, 2..6: W+ = 20, W- = 1; P(W- <= 1) = 2/64 (W- = 0 or 1), two-sided 4/64.
    r = stats.wilcoxon(np.array([-1.0, 2, 3, 4, 5, 6]))
    assert (r["W"], r["p_wilcoxon"]) == (20.0, pytest.approx(4 / 64))
    assert r["rank_biserial_paired"] == pytest.approx(19 / 21)
    # zeros are dropped: d = 0, 0, 1, 2, 3 is the test of 1, 2, 3 (p = 2/8)
    r = stats.wilcoxon(np.array([0.0, 0, 1, 2, 3]))
    assert (r["n_pairs"], r["W"], r["p_wilcoxon"]) == (3, 6.0, pytest.approx(0.25))
    assert math.isnan(stats.wilcoxon(np.zeros(4))["p_wilcoxon"])


def test_families_pairs_and_holm_within_each() -> None:
    base = np.array([0.1, 0.4, 0.2, 0.6, 0.3, 0.5])
    seeds = range(6)
    groups = [
        group("evolve_learn", "", seeds, base + np.arange(1, 7)),  # d = 1..6 against hand_fixed
        group("evolve_learn", "v", seeds, base + np.array([-1, 2, 3, 4, 5, 6])),
        group("hand_learn", "", [0], [0.3]),  # one run
        group("hand_fixed", "", seeds, base),
        group("hand_fixed", "v", range(1, 6), base[1:] + 0.01),  # other seeds: unpaired
    ]
    c = stats.compare(groups)
    assert list(c.columns) == stats.COMPARISON_COLUMNS
    pairs = list(zip(c["family"], c["within"], c["a"], c["b"], strict=True))
    assert pairs == [
        ("cases", "", "evolve_learn", "hand_learn"),
        ("cases", "", "evolve_learn", "hand_fixed"),
        ("cases", "", "hand_learn", "hand_fixed"),
        ("cases", "v", "evolve_learn [v]", "hand_fixed [v]"),
        ("variants", "evolve_learn", "evolve_learn", "evolve_learn [v]"),
        ("variants", "hand_fixed", "hand_fixed", "hand_fixed [v]"),
    ]  # never evolve_learn vs hand_fixed [v]: they differ in both case and variant
    rows = c.set_index(["a", "b"])
    one = rows.loc[("evolve_learn", "hand_learn")]
    assert one["note"] == "one run in b: no test" and one["test"] == ""
    assert math.isnan(one["p"]) and math.isnan(one["U"]) and math.isnan(one["p_holm"])
    paired = rows.loc[("evolve_learn", "hand_fixed")]
    assert paired["paired"] and paired["test"] == "wilcoxon" and paired["n_pairs"] == 6
    assert paired["W"] == 21 and paired["p"] == pytest.approx(2 / 64)
    assert paired["p_holm"] == pytest.approx(2 / 64)  # the only test of its family
    assert paired["U"] == 36 and paired["a12"] == 1  # the unpaired columns are still there
    unpaired = rows.loc[("evolve_learn [v]", "hand_fixed [v]")]
    assert not unpaired["paired"] and unpaired["test"] == "mannwhitney"
    assert unpaired["p"] == unpaired["p_mwu"] and math.isnan(unpaired["W"])
    variants = rows.loc[("evolve_learn", "evolve_learn [v]")]
    # d = (1..6) - (-1, 2..6) = 2, 0, 0, 0, 0, 0: one non-zero pair
    assert variants["test"] == "wilcoxon" and variants["n_pairs"] == 1 and variants["p"] == 1.0


def test_holm_covers_only_the_family() -> None:
    seeds = range(8)
    rng = np.random.default_rng(3)
    groups = [
        group(case, "", seeds, rng.normal(size=8) + shift)
        for case, shift in (("evolve_learn", 0), ("evolve_fixed", 1), ("hand_learn", 2))
    ]
    groups.append(group("evolve_learn", "v", seeds, rng.normal(size=8) + 3))
    c = stats.compare(groups)
    cases = c[c["family"] == "cases"]
    np.testing.assert_allclose(cases["p_holm"], stats.holm(cases["p"]))
    assert len(cases) == 3  # three pairs among three cases, the variant family apart
    var = c[c["family"] == "variants"].iloc[0]
    assert var["p_holm"] == var["p"]


def test_few_seeds_set_a_floor_under_p() -> None:
    """With n pairs the smallest two-sided Wilcoxon p is 2/2^n: 5 seeds all one way give 0.0625,
    never below 0.05, and comparisons.csv says so (p_floor, note); 6 seeds can (2/64)."""
    for n, floor in ((5, 2 / 32), (6, 2 / 64)):
        seeds = range(n)
        base = np.linspace(0.1, 0.5, n)
        c = stats.compare(
            [group("evolve_learn", "", seeds, base + 1), group("hand_fixed", "", seeds, base)]
        )
        row = c.iloc[0]
        assert row["test"] == "wilcoxon" and row["p"] == pytest.approx(floor)
        assert row["p_floor"] == pytest.approx(floor)
        assert row["note"].startswith("too few seeds") == (n == 5)
    assert stats.smallest_p("wilcoxon", 5, 5, 5) == 2 / 32
    assert stats.smallest_p("mannwhitney", 0, 4, 4) == pytest.approx(0.013124, abs=1e-6)
    assert stats.smallest_p("mannwhitney", 0, 9, 9) == pytest.approx(2 / 48620)
    assert math.isnan(stats.smallest_p("", 0, 1, 5))


def test_the_floor_of_groups_of_a_thousand_seeds_is_tiny_not_an_overflow() -> None:
    """2 / 2^n and 2 / C(n_a + n_b, n_a) beyond the largest float: near 0, not OverflowError."""
    assert stats.smallest_p("wilcoxon", 1050, 1050, 1050) == math.ldexp(1.0, -1049)
    assert 0.0 < stats.smallest_p("mannwhitney", 0, 520, 520) == 2 / math.comb(1040, 520)
    assert stats.smallest_p("mannwhitney", 0, 800, 700) == 0.0


def test_the_floor_of_a_family_is_holm_over_its_smallest() -> None:
    """Four cases of 5 seeds: 6 tests, each at least 0.0625, so p_holm at least 6 x 0.0625."""
    seeds = range(5)
    base = np.linspace(0.1, 0.5, 5)
    cases = ("evolve_learn", "evolve_fixed", "hand_learn", "hand_fixed")
    c = stats.compare([group(k, "", seeds, base + i) for i, k in enumerate(cases)])
    assert len(c) == 6
    np.testing.assert_allclose(c["p_floor"], 0.375)
    np.testing.assert_allclose(c["p_holm"], 0.375)  # every seed one way: p_holm at its floor
    assert (c["p_floor"] <= c["p_holm"]).all()


def test_identical_groups_are_not_tested() -> None:
    seeds = range(5)
    a = group("hand_fixed", "", seeds, [1.0, 1.1, 0.9, 1.2, 1.0])
    b = group("hand_fixed", "x", seeds, [1.0, 1.1, 0.9, 1.2, 1.0])
    from coevo.analysis.groups import mark_identical

    mark_identical([a, b])
    assert b.same_as == "hand_fixed" and a.same_as is None
    row = stats.compare([a, b]).iloc[0]
    assert row["note"] == "same numbers seed by seed: no test" and math.isnan(row["p"])


# --------------------------------------------------------------------------- labels


def test_labels_name_only_keys_that_vary_and_not_their_defaults() -> None:
    defaults = {"structure": {"search": "stochastic", "candidates": 20}, "ga": {"generations": 40}}
    flat = {"structure.search": "stochastic", "structure.candidates": 20, "ga.generations": 10}
    a = group("evolve_learn", "", [0], [1], flat, defaults)
    b = group("evolve_learn", "e", [0], [1], {**flat, "structure.search": "exact"}, defaults)
    c = group("evolve_learn", "c", [0], [1], {**flat, "structure.candidates": 60}, defaults)
    named = labels([a, b, c])
    assert named == {
        "evolve_learn": "defaults",
        "evolve_learn [e]": "structure.search=exact",
        "evolve_learn [c]": "structure.candidates=60",
    }  # ga.generations=10 is the same everywhere: never in a label
    assert common_changes([a, b, c]) == ["ga.generations=10"]
    assert labels([a]) == {"evolve_learn": ""}
    # without known defaults, every varying key is named with its value
    x = group("evolve_learn", "", [0], [1], flat)
    y = group("evolve_learn", "e", [0], [1], {**flat, "structure.search": "exact"})
    assert labels([x, y])["evolve_learn"] == "structure.search=stochastic"


def test_facets_split_by_variant_case_or_key() -> None:
    flat = {"structure.search": "stochastic", "structure.candidates": 20}
    defaults = {"structure": {"search": "stochastic", "candidates": 20}}
    gs = []
    for case in ("evolve_learn", "hand_learn"):
        for variant, change in (
            ("", {}),
            ("e", {"structure.search": "exact"}),
            ("c", {"structure.candidates": 60}),
        ):
            gs.append(group(case, variant, [0, 1], [1, 2], {**flat, **change}, defaults))
    from coevo.analysis.groups import label_groups

    label_groups(gs)
    by_variant = facets(gs, "variant")
    assert [p.title for p in by_variant] == [
        "defaults",
        "structure.search=exact",
        "structure.candidates=60",
    ]
    assert all({g.case for g in p.groups} == {"evolve_learn", "hand_learn"} for p in by_variant)
    assert {s for p in by_variant for s in p.styles.values()} == {0}  # colour tells them apart
    by_case = facets(gs, "case")
    assert [len(p.groups) for p in by_case] == [3, 3]
    assert by_case[0].styles == {"evolve_learn": 0, "evolve_learn [e]": 1, "evolve_learn [c]": 2}
    by_key = facets(gs, "structure.search")
    assert [p.title for p in by_key] == ["structure.search=exact", "structure.search=stochastic"]
    assert [len(p.groups) for p in by_key] == [2, 4]
    assert set(by_key[1].lines.values()) == {"defaults", "structure.candidates=60"}


def test_tree_groups_are_labelled_among_themselves(tmp_path: Path) -> None:
    make_tree(tmp_path)
    make_run(tmp_path, "hand_learn", 0, {"structure.search": "exact"})
    found = make_groups(load(tmp_path), [])
    assert [(g.key.split(" ")[0], g.label) for g in found] == [
        ("evolve_learn", "defaults"),
        ("hand_learn", "defaults"),
        ("hand_learn", "structure.search=exact"),
        ("hand_fixed", "defaults"),
    ]
    assert common_changes(found) == [
        "ga.generations=8",
        "ga.fitness_episodes=3",
        "ga.mutation_off_after=6",
    ]
