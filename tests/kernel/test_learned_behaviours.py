"""Behaviours learned in the lifetime (docs/method.md §10): the kernel against the plain reference,
the learning rule against a hand-computed step, and the frozen tables against the masks path."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from coevo import reference, tasks
from coevo.agent.behaviours import ACT, NO_ACTION, activity_to_q, percept_masks
from coevo.agent.structure import alpha_schedule, permutations, structure_index
from coevo.lifetime import draw_lifetimes, evaluate, replay
from coevo.streams import generation_streams

TASKS = ["lifting", "navigation"]


def setup(name: str, trials: int = 3, episodes: int = 4, epsilon: float = 0.2, steps=None):
    task = tasks.get(name)
    sim = task.params()
    if steps is not None:
        sim = dataclasses.replace(sim, steps=steps)
    rng = generation_streams(11, 2)
    draws = draw_lifetimes(rng, task, sim, trials, episodes, 20, behaviour_epsilon=epsilon)
    width = max(task.states(sim))
    q = np.random.default_rng(5).normal(size=(trials, task.robots, task.n, width, 2))
    hand = structure_index(task.index(task.hand_order), permutations(task.n))
    dummy = np.zeros((trials, np.asarray(task.state_of_percept(sim)).shape[1]), np.int64)
    return task, sim, draws, q, hand, dummy


@pytest.mark.parametrize("name", TASKS)
@pytest.mark.parametrize("learn", [False, True])
def test_kernel_equals_reference(name, learn):
    task, sim, draws, q, hand, dummy = setup(name)
    alpha = alpha_schedule(0.1, 0.99, 4)
    kw = dict(learn=learn, fixed=hand, q=q, beta=0.2, behaviour_epsilon=0.2, credit_window=2)
    fast = evaluate(task, sim, dummy, draws, alpha, **kw)
    slow = reference.evaluate(task, sim, None, draws, alpha, **kw)
    assert np.array_equal(fast.episode_reward, slow.episode_reward)
    assert np.array_equal(fast.structures, slow.structures)
    assert np.array_equal(fast.values, slow.values)
    assert np.array_equal(fast.q, slow.q)
    assert np.array_equal(fast.credit_sum, slow.credit_sum)
    assert not np.array_equal(fast.q, q)  # learned: the tables moved
    assert np.array_equal(q, setup(name)[3])  # the caller's tables are not changed in place


@pytest.mark.parametrize("name", TASKS)
def test_one_step_moves_the_controllers_act_value_and_the_passes_above_it(name):
    """One step, no exploration: the layer that controlled moves Q[s, act] towards the reward,
    every layer above it (which passed, and could have controlled) moves Q[s, No-Action], the
    layers below it keep their tables; by hand from the replayed step's controller and reward."""
    task, sim, draws, q, hand, dummy = setup(name, trials=1, episodes=1, epsilon=0.0, steps=1)
    beta = 0.3
    life = evaluate(task, sim, dummy, draws, np.zeros(1), learn=False, fixed=hand, q=q, beta=beta)
    rec = replay(task, sim, dummy[0], [hand] * task.robots, draws.world, q=q[0])
    sop = np.asarray(task.state_of_percept(sim))
    perm = permutations(task.n)[hand]
    expected = q.copy()
    moved = 0
    for i in range(task.robots):
        ctrl, r = rec["ctrl"][1, i], rec["reward"][1, i]
        x = _percept(task, sim, draws, i)
        for layer in range(task.n if ctrl < 0 else ctrl + 1):
            b = perm[layer]
            col = ACT if layer == ctrl else NO_ACTION
            cell = expected[0, i, b, sop[b, x]]
            cell[col] = cell[col] + beta * (r - cell[col])
            moved += 1
    assert moved > 0
    assert np.array_equal(life.q, expected)


def _percept(task, sim, draws, i):
    """Robot i's joint percept at step 0 of trial 0, episode 0, from the kernel module."""
    from coevo.lifetime import kernel_module, kernel_params

    module = kernel_module(task)
    p = kernel_params(task, sim)
    state = module.new_state(1)
    module.reset(state, draws.world, 0, 0, p)
    percept = np.zeros((task.robots, 1), np.int64)
    module.perceive(state, draws.world, 0, 0, p, percept)
    return int(percept[i, 0])


@pytest.mark.parametrize("name", TASKS)
def test_frozen_hand_tables_are_the_hand_design(name):
    """With the hand design's tables, no learning and no exploration, the learned-behaviour path
    lives the very lifetimes of the hand-designed behaviours (the percept masks)."""
    task, sim, draws, _, hand, _ = setup(name, epsilon=0.0)
    states = task.states(sim)
    activity = np.asarray(task.hand_activity(sim), np.uint8)
    q = np.zeros((3, task.robots, task.n, max(states), 2))
    q[...] = activity_to_q(activity)[None, None]
    alpha = alpha_schedule(0.1, 0.99, 4)
    masks = np.repeat(percept_masks(activity[None], task.state_of_percept(sim)), 3, axis=0)
    for learn in (False, True):
        plain = evaluate(task, sim, masks, draws, alpha, learn=learn, fixed=hand)
        frozen = evaluate(task, sim, masks * 0, draws, alpha, learn=learn, fixed=hand, q=q)
        assert np.array_equal(plain.episode_reward, frozen.episode_reward)
        assert np.array_equal(plain.values, frozen.values)
        assert np.array_equal(frozen.q, q)
