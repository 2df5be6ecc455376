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
from coevo.streams import generation_streams, stream


def by_hand(cfg) -> list:
    """Every generation's lifetimes of a learned-behaviours run, the loop by hand: one long
    lifetime a team, its q and V carried over."""
    g, st, sim = cfg.ga, cfg.structure, cfg.simulator
    task = tasks.get(sim.name)
    width = max(task.states(sim))
    learn = cfg.structure.mode == "learned"
    hand = structure_index(task.index(task.hand_order), permutations(task.n))
    alpha = alpha_schedule(st.alpha0, st.alpha_decay, g.generations * g.episodes)
    P = np.asarray(task.state_of_percept(sim)).shape[1]
    q = np.zeros((g.trials, task.robots, task.n, width, 2))
    values, lives = None, []
    for m in range(1, g.generations + 1):
        explore = cfg.behaviours.epsilon * cfg.behaviours.epsilon_decay ** (m - 1)
        draws = draw_lifetimes(
            generation_streams(cfg.seed, m), task, sim, g.trials, g.episodes, st.candidates,
            learn=learn, exact=False, epsilon=st.epsilon, behaviour_epsilon=explore,
        )  # fmt: skip
        life = evaluate(
            task, sim, np.zeros((g.trials, P), np.int64), draws,
            alpha[(m - 1) * g.episodes : m * g.episodes], learn=learn, fixed=hand,
            epsilon=st.epsilon, prior=values if learn else None, q=q,
            beta=cfg.behaviours.alpha, behaviour_epsilon=explore,
        )  # fmt: skip
        q, values = life.q, life.values
        lives.append(life)
    return lives


@pytest.mark.parametrize("case", ["learn_fixed", "learn_learn"])
def test_a_team_lives_on_from_one_generation_to_the_next(case):
    cfg = small_config(case, "ga.assess=2", "behaviours.epsilon_decay=0.5")
    result = run(cfg)
    g, sim = cfg.ga, cfg.simulator
    task = tasks.get(sim.name)
    for m, life in enumerate(by_hand(cfg), start=1):
        q = life.q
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


@pytest.mark.parametrize("rule", ["assessed_outside_budget", "best_trial"])
def test_learn_learns_best_so_far_starts_from_the_teams_own_v(rule):
    """learn_learn's assessment (docs/method.md §10): the best team's frozen q, and each robot's
    structure learned on from its own V at the end of the generation (not from V = 0), the same
    V in every fresh trial; the first assessment of a generation is its ``assessed``."""
    cfg = small_config("learn_learn", "ga.assess=3", f"ga.incumbent={rule}")
    g, st, sim = cfg.ga, cfg.structure, cfg.simulator
    task = tasks.get(sim.name)
    assessed = run(cfg).generations.assessed.to_numpy()
    P = np.asarray(task.state_of_percept(sim)).shape[1]
    alpha = alpha_schedule(st.alpha0, st.alpha_decay, g.episodes)
    hand = structure_index(task.index(task.hand_order), permutations(task.n))
    for m, life in enumerate(by_hand(cfg), start=1):
        if np.isnan(assessed[m - 1]):
            continue  # best_trial: nothing assessed where the incumbent did not change
        best = int(np.argmax(trial_fitness(life.episode_reward, g.fitness_episodes)))
        rngs = dict.fromkeys(("world", "search", "ties", "explore"), stream(cfg.seed, "assess", m))
        draws = draw_lifetimes(rngs, task, sim, g.assess, g.episodes, st.candidates, learn=True,
                               exact=False, epsilon=st.epsilon)  # fmt: skip
        fresh = evaluate(
            task, sim, np.zeros((g.assess, P), np.int64), draws, alpha, learn=True, fixed=hand,
            epsilon=st.epsilon, q=np.repeat(life.q[best][None], g.assess, axis=0),
            prior=np.broadcast_to(life.values[best], (g.assess, *life.values.shape[1:])),
        )  # fmt: skip
        assert assessed[m - 1] == trial_fitness(fresh.episode_reward, g.fitness_episodes).mean()
