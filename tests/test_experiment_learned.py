"""Learned behaviours in a run (docs/method.md §10): nothing evolves, and trial t of every
generation is the same team living on, its robots' behaviour and structure tables carried over."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import small_config

from coevo import tasks
from coevo.agent.structure import alpha_schedule, permutations, structure_index
from coevo.evolution.fitness import trial_fitness
from coevo.experiment import run
from coevo.lifetime import draw_lifetimes, evaluate
from coevo.streams import generation_streams


@pytest.mark.parametrize("case", ["learn_fixed", "learn_learn"])
def test_a_team_lives_on_from_one_generation_to_the_next(case):
    cfg = small_config(case, "ga.assess=2", "behaviours.epsilon_decay=0.5")
    result = run(cfg)
    g, st, sim = cfg.ga, cfg.structure, cfg.simulator
    task = tasks.get(sim.name)
    width = max(task.states(sim))
    learn = case == "learn_learn"
    hand = structure_index(task.index(task.hand_order), permutations(task.n))
    alpha = alpha_schedule(st.alpha0, st.alpha_decay, g.generations * g.episodes)
    P = np.asarray(task.state_of_percept(sim)).shape[1]
    q = np.zeros((g.trials, task.robots, task.n, width, 2))
    values = None
    for m in range(1, g.generations + 1):  # the loop by hand: one long lifetime a team
        draws = draw_lifetimes(
            generation_streams(cfg.seed, m), task, sim, g.trials, g.episodes, st.candidates,
            learn=learn, exact=False, epsilon=st.epsilon,
            behaviour_epsilon=0.1 * 0.5 ** (m - 1),
        )  # fmt: skip
        life = evaluate(
            task, sim, np.zeros((g.trials, P), np.int64), draws,
            alpha[(m - 1) * g.episodes : m * g.episodes], learn=learn, fixed=hand,
            epsilon=st.epsilon, prior=values if learn else None, q=q,
            beta=cfg.behaviours.alpha, behaviour_epsilon=0.1 * 0.5 ** (m - 1),
        )  # fmt: skip
        q, values = life.q, life.values
        fitness = trial_fitness(life.episode_reward, g.fitness_episodes)
        assert np.array_equal(result.trials[result.trials.generation == m].fitness, fitness)
    assert (result.trials.filter(like="ind_") == -1).all().all()  # nothing was drawn
    assert result.generations.p_hard.isna().all()  # nothing was bred
    assert np.isfinite(result.generations.best_so_far).all()
    best = result.champion["trial"]
    first = task.behaviours[0]
    robots = result.champion["behaviours"][first]["q"]
    assert np.array_equal(robots, q[best, :, 0, : task.states(sim)[0]])  # one table a robot


def test_learned_behaviours_are_not_the_default_run():
    a, b = run(small_config("learn_fixed")), run(small_config("hand_fixed"))
    assert not np.array_equal(a.trials.fitness, b.trials.fitness)
