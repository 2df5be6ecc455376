"""A campaign's declaration: every shipped campaign loads, and the rules that make its claims
held out are enforced before anything runs (docs/campaigns.md)."""

from __future__ import annotations

import pytest

from coevo.campaigns import spec
from coevo.errors import ConfigError


@pytest.mark.parametrize("name", spec.names())
def test_every_shipped_campaign_loads_and_is_disjoint(name):
    c = spec.load([f"campaign={name}"])
    tuning = set(spec.seed_range(c.tuning.seeds, "tuning.seeds"))
    evaluation = set(spec.seed_range(c.evaluation_seeds, "evaluation_seeds"))
    assert not tuning & evaluation
    assert set(c.against) <= set(c.methods)


def test_overlapping_tuning_and_evaluation_seeds_are_refused():
    with pytest.raises(ConfigError, match=r"overlap .*101.*make them disjoint"):
        spec.load(["campaign=smoke", "evaluation_seeds=101-110"])
    spec.load(["campaign=smoke", "evaluation_seeds=102-110"])  # touching, not overlapping


def test_seed_ranges_read_as_the_sweep_reads_them():
    assert spec.seed_range("3-5", "x") == [3, 4, 5]
    assert spec.seed_range("7,2,9", "x") == [7, 2, 9]
    for bad in ("5-3", "1,1", "a-b", ""):
        with pytest.raises(ConfigError, match="A-B"):
            spec.seed_range(bad, "x")


@pytest.mark.parametrize(
    ("words", "says"),
    [
        ([], "name one campaign"),
        (["campaign=nope"], "unknown campaign 'nope'"),
        (["campaign=smoke", "bogus=1"], "'bogus' is unknown; a campaign's keys: name"),
        (["campaign=smoke", "statistics=[median]"], "unknown statistic 'median'"),
        (["campaign=smoke", "against=[nobody]"], "against names 'nobody'"),
        (["campaign=smoke", "margin=0"], "margin must be > 0"),
        (["campaign=smoke", "tuning.trials=0"], "tuning.trials must be >= 1"),
        (["campaign=smoke", "evaluation_seeds=7"], "at least 2 seeds"),
        (["campaign=smoke", "budget=['seed=3']"], "seeds and tasks are the campaign's own"),
        (["campaign=smoke", "hydra.run.dir=x"], "hydra settings have no effect"),
    ],
)
def test_bad_campaigns_are_one_line_errors(words, says):
    with pytest.raises(ConfigError, match=says) as info:
        spec.load(words)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(
    ("spec_", "says"),
    [
        ({"low": 1.0, "high": 0.5}, "low < high"),
        ({"low": 0.0, "high": 1.0, "log": True}, "low must be > 0"),
        ({"choices": ["a"]}, "at least two choices"),
        ({"low": 0.1}, "needs {low, high"),
    ],
)
def test_search_ranges_are_checked(spec_, says):
    with pytest.raises(ConfigError, match=says):
        spec.space("ga.p_hard", spec_, "here")


def test_a_range_reads_as_its_space():
    s = spec.space("structure.candidates", {"low": 5, "high": 60, "int": True}, "here")
    assert (s.low, s.high, s.integer, s.log, s.choices) == (5.0, 60.0, True, False, None)
    assert spec.space("k", {"choices": ["a", "b"]}, "here").choices == ("a", "b")


def test_a_methods_overrides_come_after_the_task_and_the_budget():
    c = spec.load(["campaign=smoke"])
    words = spec.run_overrides(c, "evolve_learn", "lifting", ["ga.p_crossover=0.6"])
    assert words[0] == "simulator=lifting"
    assert words[1 : 1 + len(c.budget)] == c.budget
    assert words[-2:] == ["case=evolve_learn", "ga.p_crossover=0.6"]


@pytest.mark.parametrize("name", ["alternatives", "beyond"])
def test_a_campaigns_ceiling_is_the_settled_one(name):
    """docs/optimum.md: one ceiling a task, used by every page; the campaign's is the table's."""
    import csv
    from pathlib import Path

    data = Path(__file__).resolve().parents[2] / "docs" / "data"
    c = spec.load([f"campaign={name}"])
    for task in c.tasks:
        (row,) = csv.DictReader((data / f"ceiling_{task}.csv").open())
        assert c.ceiling[task] == float(row["value"])
