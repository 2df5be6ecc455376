"""The best-so-far incumbent (``ga.incumbent``, docs/method.md §9): ``best_trial`` chooses it from
the trials the search ran in its budget and values it on fresh trials only when it changes;
``assessed_outside_budget`` (the default) chooses it by fresh trials, with today's numbers."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from conftest import small_config

from coevo import tasks
from coevo.experiment import GENERATION_COLUMNS, run

TINY = ["ga.trials=6", "ga.assess=3"]  # with conftest's SMALL: 3 generations, 4 episodes
TIMING = ["seconds", "robot_steps_per_s"]
CASES = [
    ("evolve_learn", []),
    ("evolve_fixed", []),  # generations 1 and 2 tie on the best trial fitness
    ("hand_evolve", []),
    ("learn_learn", []),
    ("evolve_evolve", ["simulator=navigation"]),
]
IDS = [f"{case}{'-' + extra[0] if extra else ''}" for case, extra in CASES]


def runs(case, extra):
    """The run under best_trial and under the default rule, and its config."""
    cfg = small_config(case, *TINY, *extra, "ga.incumbent=best_trial")
    return cfg, run(cfg), run(small_config(case, *TINY, *extra))


@pytest.mark.parametrize("case, extra", CASES, ids=IDS)
def test_best_trial_chooses_the_best_trial_seen_in_the_budget(case, extra):
    cfg, r, _ = runs(case, extra)
    t = r.trials.sort_values(["generation", "trial"], kind="stable").reset_index(drop=True)
    g = r.generations
    fitness = t.fitness.to_numpy()
    # the incumbent after generation m: the first maximum of the trials up to m (ties: the
    # earlier generation, then the lower trial index)
    per_generation = t.groupby("generation").fitness.max().to_numpy()
    running = np.maximum.accumulate(per_generation)
    new = per_generation > np.concatenate([[-np.inf], running[:-1]])
    best = t.iloc[int(np.argmax(fitness))]
    record = r.champion["best_so_far"]
    assert record["chosen_by"] == "best_trial" and "assessed" not in record
    assert (record["generation"], record["trial"]) == (best.generation, best.trial)
    assert record["fitness"] == best.fitness == fitness.max()
    assert record["generation"] == 1 + int(np.flatnonzero(new)[-1])
    task = tasks.get(cfg.simulator.name)
    names = [">".join(row) for row in record["structures"]]
    assert names == [best[f"structure_r{i}"] for i in range(task.robots)]
    assert record["individuals"] == [int(best[f"ind_{b}"]) for b in task.behaviours]
    # valued only where the in-budget best improved: nothing fresh is simulated elsewhere
    steps = cfg.ga.assess * cfg.ga.episodes * task.robots * cfg.simulator.steps
    assert (g.assess_robot_steps == np.where(new, steps, 0)).all()
    assert g.assessed[~new].isna().all() and (g.assessed[new] == g.best_so_far[new]).all()
    assert (np.diff(g.best_so_far)[~new[1:]] == 0).all()
    assert record["best_so_far"] == g.best_so_far.iloc[-1]
    if case == "evolve_fixed":  # the tie: the later generation does not take over
        assert per_generation[0] == per_generation[1] and not new[1]


@pytest.mark.parametrize("case, extra", CASES, ids=IDS)
def test_best_trial_values_on_the_assess_stream_and_leaves_the_search_alone(case, extra):
    """The new incumbent's value takes the first draws of the generation's ``assess`` stream, the
    draws that give the default rule's ``assessed`` of the same set; the search is the same."""
    _, r, default = runs(case, extra)
    g, d = r.generations, default.generations
    pd.testing.assert_frame_equal(g[GENERATION_COLUMNS].drop(columns=TIMING),
                                  d[GENERATION_COLUMNS].drop(columns=TIMING))  # fmt: skip
    pd.testing.assert_frame_equal(r.trials, default.trials)
    new = g.assessed.notna()
    assert new.iloc[0] and (g.best_so_far[new] == d.assessed[new]).all()


# The default rule's numbers, made by the code before ga.incumbent existed (commit ccc4059) with
# small_config(case, *TINY): assessed, best_so_far, assess_robot_steps and the champion's incumbent.
TODAY = {
    "evolve_learn": (
        [0.344170110942901, 0.44233290781005347, 0.36003492278865207],
        [0.09524110655205498, 0.2858367776095676, 0.2858367776095676],
        [1440, 1440, 720], (2, 1),
    ),
    "hand_evolve": (
        [1.0488923331651232, 1.1069768446268868, 0.20750344427623432],
        [0.8646569552192368, 1.0840364033905663, 1.0840364033905663],
        [1440, 1440, 720], (2, 1),
    ),
    "learn_fixed": (
        [0.3411145553873454, 0.6391299954409438, 0.4755589998317899],
        [0.23799595512731916, 1.3040398407217098, 1.3040398407217098],
        [1440, 1440, 720], (2, 5),
    ),
    "evolve_fixed": (
        [0.04167011094290098, 0.4007966621076105, 0.04167011094290098],
        [-0.08055211127932123, 0.2861145553873454, 0.2861145553873454],
        [1440, 1440, 720], (2, 1),
    ),
}  # fmt: skip


@pytest.mark.parametrize("case", sorted(TODAY))
def test_the_default_rule_gives_todays_numbers(case):
    assessed, best_so_far, steps, (generation, trial) = TODAY[case]
    r = run(small_config(case, *TINY))
    assert r.generations.assessed.tolist() == assessed
    assert r.generations.best_so_far.tolist() == best_so_far
    assert r.generations.assess_robot_steps.tolist() == steps
    record = r.champion["best_so_far"]
    assert record["chosen_by"] == "assessed_outside_budget" and "fitness" not in record
    assert (record["generation"], record["trial"]) == (generation, trial)
    assert (record["assessed"], record["best_so_far"]) == (assessed[1], best_so_far[1])
    explicit = run(small_config(case, *TINY, "ga.incumbent=assessed_outside_budget"))
    assert explicit.generations.best_so_far.tolist() == best_so_far


def test_without_assess_the_rule_changes_nothing():
    a = run(small_config("evolve_learn", "ga.incumbent=best_trial"))
    b = run(small_config("evolve_learn"))
    assert "assessed" not in a.generations and "best_so_far" not in a.champion
    pd.testing.assert_frame_equal(a.generations.drop(columns=TIMING),
                                  b.generations.drop(columns=TIMING))  # fmt: skip
    assert math.isfinite(a.champion["fitness"]) and a.champion == b.champion
