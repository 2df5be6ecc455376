"""Evolved structures and the best-so-far in a run (docs/method.md §9): every robot of a trial
runs the trial's structure, drawn from a pool credited by eq (14) and bred across generations;
runs are deterministic; ``ga.assess`` adds its columns only when on, re-evaluates on fresh draws
and changes nothing else."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from conftest import small_config

import coevo.experiment as experiment
from coevo import tasks
from coevo.agent.structure import permutations
from coevo.evolution.structures import random_structures, structure_rows
from coevo.experiment import ASSESS_COLUMNS, GENERATION_COLUMNS, run
from coevo.streams import stream

TIMING = ["seconds", "robot_steps_per_s"]
SETTINGS = [
    ("evolve_evolve", []),
    ("hand_evolve", []),
    ("evolve_evolve", ["simulator=navigation"]),
    ("hand_evolve", ["simulator=navigation"]),
    ("evolve_evolve", ["ga.method=joint"]),
]


def spied(monkeypatch, *extra, case="evolve_evolve"):
    """A run with what the kernel ran and what the structure pool was bred from."""
    lives, bred = [], []
    real_evaluate, real_breed = experiment.evaluate, experiment.breed_structures

    def evaluate(*args, **kwargs):
        out = real_evaluate(*args, **kwargs)
        lives.append((np.array(kwargs["fixed"]), out.structures.copy()))
        return out

    def breed(pool, fitness, rng, *args, **kwargs):
        out = real_breed(pool, fitness, rng, *args, **kwargs)
        bred.append((pool.copy(), np.array(fitness), out.copy()))
        return out

    monkeypatch.setattr(experiment, "evaluate", evaluate)
    monkeypatch.setattr(experiment, "breed_structures", breed)
    cfg = small_config(case, *extra)
    return cfg, run(cfg), lives, bred


@pytest.mark.parametrize("case, extra", SETTINGS, ids=lambda v: v if isinstance(v, str) else "")
def test_every_robot_of_a_trial_runs_the_trials_structure(monkeypatch, case, extra):
    cfg, r, lives, bred = spied(monkeypatch, *extra, case=case)
    task = tasks.get(cfg.simulator.name)
    perms = permutations(task.n)
    pool = random_structures(stream(cfg.seed, "structures"), cfg.ga.population, task.n)
    assert len(lives) == cfg.ga.generations and len(bred) == cfg.ga.generations - 1
    names = np.array([">".join(task.behaviours[b] for b in p) for p in perms])
    for m, (fixed, structures) in enumerate(lives, start=1):
        t = r.trials[r.trials.generation == m]
        if m > 1:
            assert (bred[m - 2][0] == pool).all()  # generation m - 1's pool was bred ...
            pool = bred[m - 2][2]  # ... into generation m's
        want = structure_rows(pool[t.ind_structure.to_numpy()], perms)  # (T,) the trial's
        assert (structures == want[:, None, None]).all()  # every episode, every robot
        assert (fixed == want[:, None]).all()
        for i in range(task.robots):
            assert (t[f"structure_r{i}"].to_numpy() == names[want]).all()
    if "ga.method=joint" in extra:  # the structure is part of the whole set
        assert (r.trials.ind_structure == r.trials[f"ind_{task.behaviours[0]}"]).all()


def test_the_structure_pool_is_credited_by_eq_14_and_changes(monkeypatch):
    cfg, r, _, bred = spied(monkeypatch)
    assert len(bred) == cfg.ga.generations - 1  # bred after every generation but the last
    for m, (pool, got, out) in enumerate(bred, start=1):
        t = r.trials[r.trials.generation == m]
        joined = t.groupby("ind_structure")["fitness"].mean()  # mean of the trials it joined
        want = np.full(cfg.ga.population, joined.min())
        want[joined.index.to_numpy()] = joined.to_numpy()
        assert np.allclose(got, want)
        assert not (out == pool).all()  # breeding changed the pool
        assert (
            out[: cfg.ga.elites] == pool[np.argsort(-got, kind="stable")[: cfg.ga.elites]]
        ).all()


def test_joint_breeds_a_sets_structure_from_the_sets_parents(monkeypatch):
    """ga.method=joint: the structure is part of the whole set. Without crossover and mutation
    every child is a copy of one parent set: its structure is that parent's."""
    sets = []
    real = experiment.breed_sets

    def spy(pools, fitness, rng, *args, **kwargs):
        out = real(pools, fitness, rng, *args, **kwargs)
        sets.append(([p.copy() for p in pools], [p.copy() for p in out]))
        return out

    monkeypatch.setattr(experiment, "breed_sets", spy)
    extra = ("ga.method=joint", "ga.p_crossover=0", "ga.mutation_off_after=0")
    cfg, _, _, bred = spied(monkeypatch, *extra)
    assert len(sets) == len(bred) == cfg.ga.generations - 1
    for (pools, children), (spool, _, structures) in zip(sets, bred, strict=True):
        for j in range(cfg.ga.population):
            parents = [
                k
                for k in range(cfg.ga.population)
                if all((c[j] == p[k]).all() for c, p in zip(children, pools, strict=True))
            ]
            assert parents  # a copy of a parent set (a pool may hold copies of one set) ...
            assert any((structures[j] == spool[k]).all() for k in parents)  # ... and its structure


def test_random_search_draws_fresh_structures_and_breeds_none(monkeypatch):
    _, r, lives, bred = spied(monkeypatch, "ga.method=random")
    assert bred == []
    per_generation = [structures[:, 0, 0] for _, structures in lives]
    assert not all((a == per_generation[0]).all() for a in per_generation[1:])
    assert (r.trials.ind_structure == r.trials.trial).all()


@pytest.mark.parametrize("case", ["evolve_evolve", "hand_evolve"])
def test_a_run_is_deterministic(case):
    a, b = run(small_config(case, "ga.assess=2")), run(small_config(case, "ga.assess=2"))
    pd.testing.assert_frame_equal(a.generations.drop(columns=TIMING),
                                  b.generations.drop(columns=TIMING))  # fmt: skip
    pd.testing.assert_frame_equal(a.trials, b.trials)
    pd.testing.assert_frame_equal(a.trajectory, b.trajectory)
    assert a.champion == b.champion
    c = run(small_config(case, "seed=1"))
    assert not a.trials.fitness.equals(c.trials.fitness)


@pytest.mark.parametrize("case", ["evolve_learn", "hand_fixed", "evolve_evolve"])
def test_assess_off_adds_no_column(case):
    r = run(small_config(case))
    assert list(r.generations.columns) == GENERATION_COLUMNS
    assert "best_so_far" not in r.champion


@pytest.mark.parametrize(
    "case, extra",
    [("evolve_learn", []), ("evolve_fixed", []), ("hand_learn", []), ("hand_evolve", []),
     ("evolve_evolve", ["simulator=navigation"]),
     ("evolve_learn", ["structure.prior=inherited"])],
    ids=lambda v: v if isinstance(v, str) else "",
)  # fmt: skip
def test_assess_adds_its_columns_and_changes_nothing_else(case, extra):
    off = run(small_config(case, *extra))
    on = run(small_config(case, *extra, "ga.assess=3"))
    assert list(on.generations.columns) == GENERATION_COLUMNS + ASSESS_COLUMNS
    pd.testing.assert_frame_equal(on.generations[GENERATION_COLUMNS].drop(columns=TIMING),
                                  off.generations.drop(columns=TIMING))  # fmt: skip
    pd.testing.assert_frame_equal(on.trials, off.trials)
    pd.testing.assert_frame_equal(on.trajectory, off.trajectory)
    g = on.generations
    # the incumbent changes where a generation's assessed mean beats every earlier one ...
    assessed = g.assessed.to_numpy()
    new = assessed > np.concatenate([[-np.inf], np.maximum.accumulate(assessed)[:-1]])
    assert new[0] and (np.diff(g.best_so_far)[~new[1:]] == 0).all()  # ... and only there
    # its value comes from draws of its own, not the lucky ones that chose it
    assert (g.best_so_far[new] != g.assessed[new]).all()
    cfg = small_config(case, *extra)
    steps = 3 * cfg.ga.episodes * tasks.get(cfg.simulator.name).robots * cfg.simulator.steps
    assert (g.assess_robot_steps == np.where(new, 2 * steps, steps)).all()
    best = on.champion["best_so_far"]
    assert best["best_so_far"] == g.best_so_far.iloc[-1]
    assert g.assessed.iloc[best["generation"] - 1] == best["assessed"]


def test_the_assessment_takes_fresh_draws():
    """The hand behaviours with the hand structure: a lifetime depends on its draws alone, so a
    re-evaluation on the best trial's own draws would give its fitness again; one fresh trial
    gives another number in every generation, and the one the assess stream's draws give."""
    cfg = small_config("hand_fixed", "ga.assess=1")
    g = run(cfg).generations
    assert (g.assessed != g.fitness_best).all()
    from coevo.agent.behaviours import (
        greedy_activity,
        hand_q_tables,
        percept_masks,
        stack_activity,
    )
    from coevo.agent.structure import alpha_schedule, structure_index
    from coevo.lifetime import draw_lifetimes, evaluate

    task, sim = tasks.get("lifting"), cfg.simulator
    states = task.states(sim)
    hand = hand_q_tables(task.hand_activity(sim), states)
    activity = stack_activity([greedy_activity(q[None]) for q in hand], max(states))
    masks = percept_masks(activity, task.state_of_percept(sim))
    fixed = structure_index(task.index(cfg.structure.order), permutations(task.n))
    alpha = alpha_schedule(cfg.structure.alpha0, cfg.structure.alpha_decay, cfg.ga.episodes)
    for m in range(1, cfg.ga.generations + 1):
        one = stream(cfg.seed, "assess", m)
        rngs = dict.fromkeys(("world", "search", "ties", "explore"), one)
        draws = draw_lifetimes(rngs, task, sim, 1, cfg.ga.episodes, 20, learn=False)
        life = evaluate(task, sim, masks, draws, alpha, learn=False, fixed=fixed)
        want = life.episode_reward[:, -cfg.ga.fitness_episodes :].mean()
        assert g.assessed.iloc[m - 1] == want
