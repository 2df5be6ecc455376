"""The alternatives of ``ga.method`` in a run (docs/method.md §8): ``esp`` is the default run,
``joint`` draws, credits and breeds whole sets, ``random`` draws fresh sets every generation and
breeds nothing; all run on both tasks, with a learned and a fixed structure."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from conftest import SMALL, small_config

import coevo.experiment as experiment
from coevo import tasks
from coevo.config import compose, config_hash, to_dict
from coevo.experiment import run
from coevo.streams import stream

TIMING = ["seconds", "robot_steps_per_s"]


def members(result) -> np.ndarray:
    return result.trials[[c for c in result.trials if c.startswith("ind_")]].to_numpy()


def test_esp_given_is_the_default_run():
    default = to_dict(compose(["case=evolve_learn", *SMALL]))
    given = to_dict(compose(["case=evolve_learn", *SMALL, "ga.method=esp"]))
    assert given == default and config_hash(given) == config_hash(default)
    a, b = run(small_config()), run(small_config("evolve_learn", "ga.method=esp"))
    pd.testing.assert_frame_equal(
        a.generations.drop(columns=TIMING), b.generations.drop(columns=TIMING)
    )
    pd.testing.assert_frame_equal(a.trials, b.trials)


def test_joint_trials_take_whole_sets_credited_by_eq_14(monkeypatch):
    seen = []
    real = experiment.breed_sets

    def spy(pools, fitness, rng, *args, **kw):
        seen.append(np.array(fitness))
        return real(pools, fitness, rng, *args, **kw)

    monkeypatch.setattr(experiment, "breed_sets", spy)
    r = run(small_config("evolve_learn", "ga.method=joint"))
    ind = members(r)
    assert (ind == ind[:, :1]).all()  # one individual, all its behaviours
    assert len(seen) == 2  # bred after generations 1 and 2 of 3
    for m, got in enumerate(seen, start=1):
        t = r.trials[r.trials.generation == m]
        joined = t.groupby("ind_PushMore")["fitness"].mean()  # mean of the trials it joined
        want = np.full(4, joined.min())
        want[joined.index.to_numpy()] = joined.to_numpy()
        assert np.allclose(got, want)
    assert np.isfinite(r.generations.p_hard).all()


def test_random_draws_fresh_sets_every_generation_and_breeds_nothing(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("random search breeds nothing")

    monkeypatch.setattr(experiment, "breed", refuse)
    monkeypatch.setattr(experiment, "breed_sets", refuse)
    r = run(small_config("evolve_learn", "ga.method=random", "ga.generations=2"))
    assert (members(r) == np.tile(np.arange(8), 2)[:, None]).all()  # trial t takes set t
    assert r.generations.p_hard.isna().all() and r.generations.p_soft.isna().all()
    # the champion's tables are its trial's draw from the last generation's init stream
    task = tasks.get("lifting")
    rng = stream(0, "init", 2)
    cfg = small_config("evolve_learn")
    sets = [rng.normal(0.0, 1.0, (8, s, 2)) for s in task.states(cfg.simulator)]
    best = r.champion["trial"]
    for b, name in enumerate(task.behaviours):
        assert r.champion["behaviours"][name]["q"] == sets[b][best].tolist()
    first = stream(0, "init", 1).normal(0.0, 1.0, (8, 1, 2))  # generation 1: other sets
    assert not np.array_equal(first, sets[0])


@pytest.mark.parametrize("task", ["lifting", "navigation"])
@pytest.mark.parametrize("case", ["evolve_learn", "evolve_fixed"])
@pytest.mark.parametrize("method", ["joint", "random"])
def test_every_method_runs_on_both_tasks_and_structures(task, case, method):
    r = run(small_config(case, f"simulator={task}", f"ga.method={method}"))
    assert len(r.generations) == 3 and np.isfinite(r.generations.fitness_mean).all()
    assert len(r.trials) == 3 * 8 and r.champion["generation"] == 3
    esp = run(small_config(case, f"simulator={task}"))
    if (task, case, method) != ("lifting", "evolve_fixed", "joint"):  # every Stop acts: none moves
        assert not r.trials.fitness.equals(esp.trials.fitness)
