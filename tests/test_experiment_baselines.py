"""The learned-behaviour baselines in a run (docs/method.md §10): behaviours.rule=q_learning and
behaviours.tables=team reach the kernel as the lifetime says, the best-so-far's frozen tables act
only where they apply, and the defaults are today's bandit with one table a robot."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import SMALL, small_config
from typer.testing import CliRunner

from coevo import tasks
from coevo.agent.behaviours import percept_masks
from coevo.agent.structure import alpha_schedule, permutations, structure_index
from coevo.assessment import assess
from coevo.cli import app
from coevo.config.schema import Rule, Tables
from coevo.evolution.fitness import trial_fitness
from coevo.experiment import run
from coevo.lifetime import draw_lifetimes, evaluate, kernel_module, q_learning, replay
from coevo.streams import generation_streams, stream
from coevo.tasks.lifting import HURRY_UP, SLOW_DOWN, STOP


def test_the_defaults_are_the_bandit_with_one_table_a_robot():
    b = small_config("learn_fixed").behaviours
    assert (b.rule, b.tables, b.discount) == (Rule.bandit, Tables.robot, 0.9)
    explicit = small_config("learn_fixed", "behaviours.rule=bandit", "behaviours.tables=robot")
    assert explicit == small_config("learn_fixed")


@pytest.mark.parametrize("case", ["learn_fixed", "learn_learn"])
@pytest.mark.parametrize("name", ["lifting", "navigation"])
def test_a_q_learning_team_lives_on_with_one_table_a_behaviour(case, name):
    """The run against the loop by hand: one table a behaviour for each team, (T, 1, n, W, 2),
    carried from generation to generation, learned by Q-learning with the task's own rewards."""
    extra = ("behaviours.rule=q_learning", "behaviours.tables=team", "behaviours.discount=0.8")
    cfg = small_config(case, f"simulator={name}", "ga.assess=2", *extra)
    result = run(cfg)
    g, st, sim = cfg.ga, cfg.structure, cfg.simulator
    task = tasks.get(name)
    learn = case == "learn_learn"
    hand = structure_index(task.index(task.hand_order), permutations(task.n))
    alpha = alpha_schedule(st.alpha0, st.alpha_decay, g.generations * g.episodes)
    P = np.asarray(task.state_of_percept(sim)).shape[1]
    rule = q_learning(task, sim, 0.8)
    q = np.zeros((g.trials, 1, task.n, max(task.states(sim)), 2))
    values = None
    for m in range(1, g.generations + 1):
        draws = draw_lifetimes(
            generation_streams(cfg.seed, m), task, sim, g.trials, g.episodes, st.candidates,
            learn=learn, exact=False, epsilon=st.epsilon, behaviour_epsilon=0.1,
        )  # fmt: skip
        life = evaluate(
            task, sim, np.zeros((g.trials, P), np.int64), draws,
            alpha[(m - 1) * g.episodes : m * g.episodes], learn=learn, fixed=hand,
            epsilon=st.epsilon, prior=values if learn else None, q=q,
            beta=cfg.behaviours.alpha, behaviour_epsilon=0.1, rule=rule,
        )  # fmt: skip
        q, values = life.q, life.values
        fitness = trial_fitness(life.episode_reward, g.fitness_episodes)
        assert np.array_equal(result.trials[result.trials.generation == m].fitness, fitness)
    best = result.champion["trial"]
    for b, behaviour in enumerate(task.behaviours):
        entry = result.champion["behaviours"][behaviour]
        (table,) = entry["q"]  # the team's one table
        s = task.states(sim)[b]
        assert np.array_equal(table, q[best, 0, b, :s])
        greedy = (q[best, 0, b, :s, 0] >= q[best, 0, b, :s, 1]).astype(int)
        assert entry["activity"] == [(greedy & rule.applicable[b, :s]).tolist()]
    world = kernel_module(task).draw_world(stream(cfg.seed, "replay"), 1, 1, sim)
    rec = replay(task, sim, np.zeros(P, np.int64), life.structures[best, -1], world, q[best], rule)
    assert result.champion["replay"]["episode_reward"] == rec["episode_reward"]  # acting as ran
    assert np.isfinite(result.generations.best_so_far).all()
    default = run(small_config(case, f"simulator={name}", "ga.assess=2"))
    assert not np.array_equal(default.trials.fitness, result.trials.fitness)


def test_the_best_so_far_of_q_learning_acts_only_where_a_behaviour_applies():
    """Frozen tables in which DontGoFast and PushMore act everywhere, the others nowhere, assessed
    under q_learning: the value of the behaviour set whose activity is their applicability (the
    robots climb, capped at v_max); under the bandit DontGoFast holds v = 0 from the start."""
    cfg = small_config("learn_fixed", "ga.assess=3", "behaviours.rule=q_learning")
    task = tasks.get("lifting")
    sim = cfg.simulator
    rule = q_learning(task, sim, 0.9)
    hand = structure_index(task.index(task.hand_order), permutations(task.n))
    structures = [hand] * task.robots
    alpha = alpha_schedule(0.1, 0.99, cfg.ga.episodes)
    acting = np.zeros((task.robots, task.n, max(task.states(sim)), 2))
    acting[..., 0] = 1.0
    acting[:, [STOP, SLOW_DOWN, HURRY_UP]] = [0.0, 1.0]  # they pass: DontGoFast above PushMore
    activity = rule.applicable.copy()
    activity[[STOP, SLOW_DOWN, HURRY_UP]] = 0
    mask = percept_masks(activity[None], task.state_of_percept(sim))[0]
    frozen = assess(cfg, task, mask * 0, structures, alpha, None, stream(0, "assess", 1), acting)
    plain = assess(cfg, task, mask, structures, alpha, None, stream(0, "assess", 1))
    assert frozen == plain
    bandit = small_config("learn_fixed", "ga.assess=3")
    everywhere = assess(bandit, task, mask * 0, structures, alpha, None, stream(0, "assess", 1),
                        acting)  # fmt: skip
    assert everywhere != frozen


def test_the_variants_run_from_the_command_line(tmp_path):
    out = tmp_path / "results"
    args = ["run", "case=learn_learn", "simulator=navigation", "behaviours.rule=q_learning",
            "behaviours.tables=team", *SMALL, "--out", str(out)]  # fmt: skip
    r = CliRunner().invoke(app, args)
    assert r.exit_code == 0, r.output
    (champion,) = out.rglob("champion.json")
    data = json.loads(champion.read_text())
    assert all(len(entry["q"]) == 1 for entry in data["behaviours"].values())
    config = (champion.parent / "config.yaml").read_text()
    assert "rule: q_learning" in config and "tables: team" in config
