"""The generic kernel against the plain reference, on the same draws: identical numbers, for every
built-in task (and the suite's tiny task, see test_contract.py)."""

from __future__ import annotations

import numpy as np
import pytest

from coevo import reference, tasks
from coevo.agent.behaviours import greedy_activity, percept_masks, stack_activity
from coevo.agent.structure import alpha_schedule, permutations, structure_index
from coevo.lifetime import draw_lifetimes, evaluate, replay, set_threads, trace_names
from coevo.streams import generation_streams
from coevo.tasks.lifting import LiftingConf

TASKS = ["lifting", "navigation"]


def batch(name: str, kind: str, trials: int = 3, episodes: int = 6, sim=None, seed: int = 7):
    """(task, sim, activity, draws) of a small batch: random evolved sets or the hand set."""
    task = tasks.get(name)
    sim = sim or task.params()
    rng = generation_streams(seed, 1)
    states = task.states(sim)
    if kind == "hand":
        activity = np.repeat(task.hand_activity(sim)[None], trials, axis=0)
    else:
        tables = [rng["init"].normal(size=(trials, n, 2)) for n in states]
        activity = stack_activity([greedy_activity(q) for q in tables], max(states))
    return task, sim, activity, draw_lifetimes(rng, task, sim, trials, episodes, 20)


def hand_structure(task) -> int:
    return structure_index(task.index(task.hand_order), permutations(task.n))


def both(task, sim, activity, draws, alpha, **kw):
    masks = percept_masks(activity, task.state_of_percept(sim))
    fast = evaluate(task, sim, masks, draws, alpha, **kw)
    slow = reference.evaluate(task, sim, activity, draws, alpha, **kw)
    return fast, slow


def assert_same(fast, slow):
    assert np.array_equal(fast.episode_reward, slow.episode_reward)
    assert np.array_equal(fast.structures, slow.structures)
    assert np.array_equal(fast.values, slow.values)
    assert np.array_equal(fast.credit_sum, slow.credit_sum)
    assert np.array_equal(fast.credit_steps, slow.credit_steps)


CASES = [("evolved", True), ("evolved", False), ("hand", True), ("hand", False)]


@pytest.mark.parametrize("name", TASKS)
@pytest.mark.parametrize("kind, learn", CASES)
@pytest.mark.parametrize("search", ["stochastic", "exact", "epsilon"])
def test_kernel_equals_reference(name, kind, learn, search):
    task, sim, activity, draws = batch(name, kind)
    alpha = alpha_schedule(0.1, 0.99, draws.tie_u.shape[1])
    hand = hand_structure(task)
    kw = dict(
        learn=learn,
        fixed=hand,
        exact=search == "exact",
        epsilon=0.3 if search == "epsilon" else 0.0,
        credit_window=2,
    )
    fast, slow = both(task, sim, activity, draws, alpha, **kw)
    assert_same(fast, slow)
    assert fast.credit_steps.sum() > 0
    if not learn:
        assert (fast.structures == hand).all() and not fast.values.any()


@pytest.mark.parametrize("name", TASKS)
def test_kernel_equals_reference_from_a_prior(name):
    """Robots that start from given V tables (structure.prior) learn from there, identically."""
    task, sim, activity, draws = batch(name, "evolved", trials=4)
    alpha = alpha_schedule(0.1, 0.99, draws.tie_u.shape[1])
    prior = np.random.default_rng(3).normal(size=(4, task.robots, task.n, task.n))
    fast, slow = both(task, sim, activity, draws, alpha, learn=True, prior=prior)
    assert_same(fast, slow)
    plain = evaluate(
        task, sim, percept_masks(activity, task.state_of_percept(sim)), draws, alpha, learn=True
    )
    assert not np.array_equal(plain.structures, fast.structures)  # the prior is used


@pytest.mark.parametrize("side", [2.0, 3.0, 0.7])  # a power of two (x / side is x * 1/side) or not
def test_kernel_equals_reference_with_other_task_constants(side):
    sim = LiftingConf(
        side=side, dt=0.01, z_goal=2.6, z_init=[1.5, 2.8], v_max=3, dv=2, tau0=8.0, steps=30
    )
    task, sim, activity, draws = batch("lifting", "evolved", trials=4, episodes=5, sim=sim)
    alpha = alpha_schedule(0.3, 0.9, 5)
    for exact in (False, True):
        assert_same(*both(task, sim, activity, draws, alpha, learn=True, exact=exact))


@pytest.mark.parametrize("name", TASKS)
def test_kernel_results_do_not_depend_on_threads_or_blocks(name):
    task, sim, activity, draws = batch(name, "evolved", trials=37, episodes=4)
    alpha = alpha_schedule(0.1, 0.99, 4)
    masks = percept_masks(activity, task.state_of_percept(sim))
    runs = []
    try:
        for threads, block in ((1, 64), (0, 64), (1, 5), (0, 1)):
            set_threads(threads)
            life = evaluate(
                task, sim, masks, draws, alpha, learn=True, credit_window=2, block=block
            )
            runs.append(life)
    finally:
        set_threads(0)
    for other in runs[1:]:
        assert_same(runs[0], other)


@pytest.mark.parametrize("name", TASKS)
def test_trials_are_independent_of_their_batch(name):
    task, sim, activity, draws = batch(name, "evolved", trials=6)
    alpha = alpha_schedule(0.1, 0.99, 6)
    sop = task.state_of_percept(sim)
    whole = evaluate(task, sim, percept_masks(activity, sop), draws, alpha, learn=True)
    part = evaluate(
        task, sim, percept_masks(activity[[4, 1]], sop), draws.subset([4, 1]), alpha, learn=True
    )
    assert np.array_equal(part.episode_reward, whole.episode_reward[[4, 1]])


@pytest.mark.parametrize("name", TASKS)
def test_replay_is_the_same_episode_as_evaluation(name):
    task, sim, activity, draws = batch(name, "evolved", trials=2, episodes=1)
    masks = percept_masks(activity, task.state_of_percept(sim))
    hand = hand_structure(task)
    life = evaluate(task, sim, masks, draws, np.zeros(1), learn=False, fixed=hand)
    world = tuple(a[1:2] for a in draws.world)
    rec = replay(task, sim, masks[1], [hand] * task.robots, world)
    assert rec["episode_reward"] == life.episode_reward[1, 0]
    assert rec["trace"].shape == (sim.steps + 1, task.robots, len(trace_names(task)))
    assert rec["reward"][1:].mean(axis=1).mean() == pytest.approx(rec["episode_reward"])
    assert (rec["ctrl"][0] == -1).all() and (rec["ctrl"] < task.n).all()


def test_lifting_replay_moves_z_by_v_dt():
    task, sim, activity, draws = batch("lifting", "evolved", trials=2, episodes=1)
    masks = percept_masks(activity, task.state_of_percept(sim))
    world = tuple(a[1:2] for a in draws.world)
    rec = replay(task, sim, masks[1], [hand_structure(task)] * 3, world)
    z, v = rec["trace"][:, :, 0], rec["trace"][:, :, 1]
    assert np.array_equal(z[0], draws.world[0][1, 0])
    assert np.allclose(np.diff(z, axis=0), v[1:] * sim.dt)


def test_hand_design_lifts_the_object_level_to_the_goal():
    """A sanity check of the task itself: Table 2 behaviours in the hand structure work."""
    task, sim = tasks.get("lifting"), LiftingConf()
    mask = percept_masks(task.hand_activity(sim)[None], task.state_of_percept(sim))[0]
    world = (np.array([[[2.0, 2.9, 2.4]]]),)
    rec = replay(task, sim, mask, [hand_structure(task)] * 3, world)
    z, v, slope = (rec["trace"][:, :, j] for j in range(3))
    assert np.abs(z[-1] - sim.z_goal).max() < 0.05
    assert np.degrees(np.arctan(slope[-1, 0])) < sim.tau0
    assert v.max() <= sim.v_max


@pytest.mark.parametrize("name", TASKS)
@pytest.mark.parametrize(
    "learn, exact, epsilon", [(False, False, 0.0), (True, True, 0.0), (True, False, 0.0)]
)
def test_draws_a_lifetime_cannot_use_are_skipped_and_change_nothing(name, learn, exact, epsilon):
    task = tasks.get(name)
    sim = task.params()
    alpha = alpha_schedule(0.1, 0.99, 3)
    activity = np.repeat(task.hand_activity(sim)[None], 4, axis=0)
    masks = percept_masks(activity, task.state_of_percept(sim))
    full = draw_lifetimes(generation_streams(3, 1), task, sim, 4, 3, 20)
    lean = draw_lifetimes(
        generation_streams(3, 1), task, sim, 4, 3, 20, learn=learn, exact=exact, epsilon=epsilon
    )
    assert all(np.array_equal(a, b) for a, b in zip(full.world, lean.world, strict=True))
    assert lean.candidates.size == (full.candidates.size if learn and not exact else 0)
    kw = dict(learn=learn, exact=exact, epsilon=epsilon, fixed=hand_structure(task))
    assert_same(
        evaluate(task, sim, masks, full, alpha, **kw), evaluate(task, sim, masks, lean, alpha, **kw)
    )
