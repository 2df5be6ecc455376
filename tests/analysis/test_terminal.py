"""What ``coevo plot`` prints: per task a table of variants x cases and one line per family,
worked out by hand on a synthetic tree; warnings one line each, at most ten."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from rich.console import Console
from synthetic_runs import make_run, make_tree

from coevo.analysis.plot import make_figures
from coevo.analysis.terminal import family_lines, legend, matrix, print_report


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    root = make_tree(tmp_path_factory.mktemp("results"))
    for seed in (0, 1):  # 0.1 above the defaults on both seeds
        make_run(root, "hand_learn", seed, {"structure.search": "exact"}, shift=0.1)
    for seed in (0, 1, 2):  # a key hand_fixed uses, yet the same numbers seed by seed
        make_run(root, "hand_fixed", seed, {"simulator.dt": 0.01})
    return make_figures(root, out=Path(root) / "figures", dpi=30)


def test_matrix_by_hand(report) -> None:
    m = matrix(report.analysis.summary, "lifting")
    assert m["columns"] == ["variant", "1) evolve_learn", "3) hand_learn", "4) hand_fixed"]
    # bootstrap of [0.8, 0.7]: resampled means 0.7, 0.75, 0.8 with 1/4, 1/2, 1/4
    assert m["rows"] == [
        [
            "(a) defaults",
            "0.500 [0.400, 0.600]",
            "0.750 [0.700, 0.800] n=2",
            "1.000 [0.900, 1.100]",
        ],
        ["(b) simulator.dt=0.01", "", "", "= (a)"],
        ["(c) structure.search=exact", "", "0.850 [0.800, 0.900] n=2", ""],
    ]
    assert m["caption"].startswith("n = 3 seeds per cell unless shown")


def test_family_lines_by_hand(report) -> None:
    # cases of (a): evolve_learn vs hand_learn, other seeds: Mann-Whitney p = 2/10; vs
    # hand_fixed, the same seeds: Wilcoxon on d = -0.6, -0.6, -0.3, p = 2/8; hand_learn vs
    # hand_fixed: p = 2/10. Holm over the three: 0.6 each. hand_learn (c) vs (a): d = 0.1, 0.1,
    # p = 2/4 (its family's only test).
    # Every pair is below 6 seeds: each shows its floor, the smallest p_holm its seeds allow
    # (Mann-Whitney of 2 and 3 seeds: exact 2/10, 0.0956 with every sample tied; x 3 for Holm).
    assert family_lines(report.analysis.summary, report.analysis.comparisons, "lifting") == [
        "cases of (a): 4) hand_fixed 1.000 ~ 3) hand_learn 0.750 (p 0.600, floor 0.287) ~ "
        "1) evolve_learn 0.500 (p 0.600, floor 0.287)",
        # hand_fixed ignores the search: the control of (c) too (seeds 0-1 vs 0-2: Mann-Whitney)
        "cases of (c): 4) hand_fixed 1.000 ~ 3) hand_learn 0.850 (p 0.236, floor 0.096)",
        "variants of 3) hand_learn: (c) 0.850 ~ (a) 0.750 (p 0.500, floor 0.500)",
        "variants of 4) hand_fixed: (a) 1.000 = (b)",
    ]


def test_legend_says_what_the_marks_mean_and_why_no_pair_can_differ(report) -> None:
    lines = legend(report.analysis.summary, report.analysis.comparisons, "lifting")
    assert lines[0] == "'=': the same numbers seed by seed (one experiment twice): no test"
    assert lines[1].startswith("'floor': the smallest p_holm a pair can get with its seeds")
    assert lines[2] == (
        "cases of (a): no pair (of 3) can reach p < 0.05: the paired Wilcoxon test's smallest "
        "two-sided p with 3 pairs is 2/2^3 = 0.25; the Mann-Whitney test's smallest with 3 and 2 "
        "seeds is 0.0956, and Holm over 3 tests multiplies the smallest by 3 "
        "(7 paired seeds or more give every test a chance)"
    )
    assert [line.split(":")[0] for line in lines[3:]] == [
        "cases of (c)",
        "variants of 3) hand_learn",
    ]


def test_a_single_run_is_explained_under_the_table(tmp_path: Path) -> None:
    """'?' (a group of one run: no test) gets its legend line under the table."""
    root = make_tree(tmp_path / "results")
    make_run(root, "hand_learn", 0, {"structure.search": "exact"})
    report = make_figures(root, out=tmp_path / "figures", dpi=30)
    console = Console(record=True, width=200)
    print_report(report, console)
    text = console.export_text()
    assert " ? " in text
    assert "'?': a group of a single run: no spread, so no test" in text


def test_print_report(report) -> None:
    console = Console(record=True, width=120)
    print_report(report, console)
    text = console.export_text()
    assert text.startswith("lifting: 13 runs in 5 groups (3 cases x 3 variants)\n")
    assert text.splitlines()[1] == (
        "all runs: ga.generations=8, ga.fitness_episodes=3, ga.mutation_off_after=6"
    )
    assert "Holm-adjusted p < 0.05 within the family" in text
    assert "13 runs used, 0 skipped; 12 files in" in text
    assert len(text.splitlines()) < 25


def test_warnings_one_line_each_at_most_ten(report) -> None:
    warnings = [f"skipped /r/{i}: failed" for i in range(12)]
    many = dataclasses.replace(
        report, analysis=dataclasses.replace(report.analysis, warnings=warnings)
    )
    out, err = Console(record=True, width=200), Console(record=True, width=200)
    print_report(many, out, warn=err)
    lines = err.export_text().splitlines()
    assert lines[:10] == [f"warning: skipped /r/{i}: failed" for i in range(10)]
    assert lines[10:] == ["warning: ... and 2 more"]
    assert "warning" not in out.export_text()


def test_a_paired_test_says_how_many_pairs_it_used(tmp_path: Path) -> None:
    """Seeds at which both groups end equal are dropped by the Wilcoxon test: the line says
    ``2 of 3 pairs`` and the legend says why (comparisons.csv has ``n_pairs`` too)."""
    root = tmp_path / "results"
    for seed in (0, 1, 2):
        make_run(root, "hand_fixed", seed)
        make_run(root, "hand_fixed", seed, {"simulator.dt": 0.01}, shift=0.1 if seed < 2 else 0)
    report = make_figures(root, out=tmp_path / "figures", dpi=30)
    summary, comparisons = report.analysis.summary, report.analysis.comparisons
    assert family_lines(summary, comparisons, "lifting") == [
        "variants of 4) hand_fixed: (b) 1.067 ~ (a) 1.000 (p 0.500, floor 0.500, 2 of 3 pairs)"
    ]
    assert comparisons["n_pairs"].tolist() == [2]
    assert (
        "'k of n pairs': the paired Wilcoxon test drops the seeds at which both groups end equal "
        "(ties) and ranks the other k"
    ) in legend(summary, comparisons, "lifting")


def test_every_question_mark_has_its_legend(report) -> None:
    """'?' stands for a pair with no test: one run, or equal at every seed; each gets a line."""
    summary, comparisons = report.analysis.summary, report.analysis.comparisons.copy()
    row = comparisons.index[comparisons["family"] == "variants"][0]
    comparisons.loc[row, ["test", "note"]] = ["", "equal at every seed: no test"]
    lines = family_lines(summary, comparisons, "lifting")
    assert any(" ? " in line and "(equal at every seed: no test)" in line for line in lines)
    assert legend(summary, comparisons, "lifting")[0].startswith("'?': equal at every seed")
