"""The batched numba kernel against the plain reference, on the same draws: identical numbers."""

from __future__ import annotations

import numpy as np
import pytest

from coevo import reference
from coevo.agent.behaviours import greedy_activity, percept_masks, stack_activity
from coevo.agent.structure import alpha_schedule, structure_index
from coevo.lifetime import draw_lifetimes, evaluate, replay, set_threads
from coevo.streams import generation_streams
from coevo.tasks.lifting import N_STATES, LiftingParams, hand_activity

HAND = structure_index([2, 4, 3, 1, 0])


def batch(kind: str, trials: int = 3, episodes: int = 6, sim=None, seed: int = 7):
    sim = sim or LiftingParams()
    rng = generation_streams(seed, 1)
    if kind == "hand":
        activity = np.repeat(hand_activity()[None], trials, axis=0)
    else:
        tables = [rng["init"].normal(size=(trials, n, 2)) for n in N_STATES]
        activity = stack_activity([greedy_activity(q) for q in tables])
    return activity, draw_lifetimes(rng, trials, episodes, 20, sim), sim


CASES = [("evolved", True), ("evolved", False), ("hand", True), ("hand", False)]


@pytest.mark.parametrize("kind, learn", CASES)
@pytest.mark.parametrize("search", ["stochastic", "exact", "epsilon"])
def test_kernel_equals_reference(kind, learn, search):
    activity, draws, sim = batch(kind)
    alpha = alpha_schedule(0.1, 0.99, draws.z0.shape[1])
    kw = dict(
        learn=learn,
        fixed=HAND,
        exact=search == "exact",
        epsilon=0.3 if search == "epsilon" else 0.0,
    )
    fast = evaluate(percept_masks(activity), draws, sim, alpha, **kw)
    slow = reference.evaluate(activity, draws, sim, alpha, **kw)
    assert np.array_equal(fast.episode_reward, slow.episode_reward)
    assert np.array_equal(fast.structures, slow.structures)
    assert np.array_equal(fast.values, slow.values)
    if not learn:
        assert (fast.structures == HAND).all() and not fast.values.any()


def test_kernel_equals_reference_with_other_task_constants():
    sim = LiftingParams(
        side=2.0, dt=0.01, z_goal=2.6, z_low=1.5, z_high=2.8, v_max=3, dv=2, tau0=8.0, steps=30
    )
    activity, draws, _ = batch("evolved", trials=4, episodes=5, sim=sim)
    alpha = alpha_schedule(0.3, 0.9, 5)
    for exact in (False, True):
        fast = evaluate(percept_masks(activity), draws, sim, alpha, learn=True, exact=exact)
        slow = reference.evaluate(activity, draws, sim, alpha, learn=True, exact=exact)
        assert np.array_equal(fast.episode_reward, slow.episode_reward)


def test_kernel_results_do_not_depend_on_threads():
    activity, draws, sim = batch("evolved", trials=16, episodes=8)
    alpha = alpha_schedule(0.1, 0.99, 8)
    masks = percept_masks(activity)
    try:
        set_threads(1)
        one = evaluate(masks, draws, sim, alpha, learn=True)
        set_threads(0)
        many = evaluate(masks, draws, sim, alpha, learn=True)
    finally:
        set_threads(0)
    assert np.array_equal(one.episode_reward, many.episode_reward)
    assert np.array_equal(one.values, many.values)


def test_trials_are_independent_of_their_batch():
    activity, draws, sim = batch("evolved", trials=6)
    alpha = alpha_schedule(0.1, 0.99, 6)
    whole = evaluate(percept_masks(activity), draws, sim, alpha, learn=True)
    part = evaluate(percept_masks(activity[[4, 1]]), draws.subset([4, 1]), sim, alpha, learn=True)
    assert np.array_equal(part.episode_reward, whole.episode_reward[[4, 1]])


def test_replay_is_the_same_episode_as_evaluation():
    activity, draws, sim = batch("evolved", trials=2, episodes=1)
    masks = percept_masks(activity)
    life = evaluate(masks, draws, sim, np.zeros(1), learn=False, fixed=HAND)
    rec = replay(masks[1], [HAND] * 3, draws.z0[1, 0], sim)
    assert rec["episode_reward"] == life.episode_reward[1, 0]
    assert rec["z"].shape == (sim.steps + 1, 3)
    assert np.array_equal(rec["z"][0], draws.z0[1, 0])
    assert rec["reward"][1:].mean(axis=1).mean() == pytest.approx(rec["episode_reward"])
    # z moves by v * dt each step
    assert np.allclose(np.diff(rec["z"], axis=0), rec["v"][1:] * sim.dt)


def test_hand_design_lifts_the_object_level_to_the_goal():
    """A sanity check of the task itself: Table 2 behaviours in the hand structure work."""
    sim = LiftingParams()
    z0 = np.array([2.0, 2.9, 2.4])
    rec = replay(percept_masks(hand_activity()[None])[0], [HAND] * 3, z0, sim)
    assert np.abs(rec["z"][-1] - sim.z_goal).max() < 0.05
    assert np.degrees(np.arctan(rec["slope"][-1])) < sim.tau0
    assert rec["v"].max() <= sim.v_max
