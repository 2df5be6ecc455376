"""The learned behaviours' variants (docs/method.md §10): behaviours.rule=q_learning (each
behaviour its own reward and applicability, a discount) and behaviours.tables=team (one table a
behaviour, shared by the robots of a team), the kernel against the plain reference on the same
draws, and single steps worked out by hand."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from coevo import reference, tasks
from coevo.agent.behaviours import percept_masks
from coevo.agent.structure import alpha_schedule, permutations, structure_index
from coevo.lifetime import Draws, QLearning, draw_lifetimes, evaluate, q_learning, replay
from coevo.streams import generation_streams
from coevo.tasks.lifting import DONT_GO_FAST, HURRY_UP, PUSH_MORE, SLOW_DOWN, STOP

TASKS = ["lifting", "navigation"]
COMPARED = ("episode_reward", "structures", "values", "q", "credit_sum", "credit_steps")


def setup(name: str, rows: int | None = None, trials: int = 3, epsilon: float = 0.2):
    """A task, its parameters, draws of ``trials`` x 4 episodes, random tables of ``rows`` robots
    (None: one a robot), the hand structure and dummy masks."""
    task = tasks.get(name)
    sim = task.params()
    draws = draw_lifetimes(
        generation_streams(11, 2), task, sim, trials, 4, 20, behaviour_epsilon=epsilon
    )
    width = max(task.states(sim))
    shape = (trials, rows or task.robots, task.n, width, 2)
    q = np.random.default_rng(5).normal(size=shape)
    hand = structure_index(task.index(task.hand_order), permutations(task.n))
    dummy = np.zeros((trials, np.asarray(task.state_of_percept(sim)).shape[1]), np.int64)
    return task, sim, draws, q, hand, dummy


@pytest.mark.parametrize("name", TASKS)
@pytest.mark.parametrize("learn", [False, True])
@pytest.mark.parametrize("rule, rows", [("q_learning", None), ("q_learning", 1), ("bandit", 1)])
def test_kernel_equals_reference(name, learn, rule, rows):
    """q_learning with one table a robot and with a team's, and the bandit with a team's: the
    same numbers from the kernel and from the plain reference on the same draws."""
    task, sim, draws, q, hand, dummy = setup(name, rows)
    alpha = alpha_schedule(0.1, 0.99, 4)
    chosen = q_learning(task, sim, 0.9) if rule == "q_learning" else None
    kw = dict(learn=learn, fixed=hand, q=q, beta=0.2, behaviour_epsilon=0.2, credit_window=2)
    fast = evaluate(task, sim, dummy, draws, alpha, rule=chosen, **kw)
    slow = reference.evaluate(task, sim, None, draws, alpha, rule=chosen, **kw)
    for field in COMPARED:
        assert np.array_equal(getattr(fast, field), getattr(slow, field)), field
    assert fast.q.shape == q.shape and not np.array_equal(fast.q, q)  # learned: the tables moved
    swapped = None if chosen else q_learning(task, sim, 0.9)
    other = evaluate(task, sim, dummy, draws, alpha, rule=swapped, **kw)
    assert not np.array_equal(other.q, fast.q)  # the rule matters


@pytest.mark.parametrize("name", TASKS)
def test_q_learning_at_zero_discount_on_the_robots_reward_everywhere_is_the_bandit(name):
    """Every behaviour credited with every reward term (their sum is the robot's reward), applying
    everywhere, gamma = 0: the target is the reward, and the lifetimes are the bandit's, bit for
    bit; so the terms sum to the reward and step_terms' reward is step's."""
    task, sim, draws, q, hand, dummy = setup(name)
    width = max(task.states(sim))
    every_term = np.ones((task.n, len(task.reward_terms)))
    plain = QLearning(0.0, every_term, np.ones((task.n, width), np.uint8))
    alpha = alpha_schedule(0.1, 0.99, 4)
    for learn in (False, True):
        kw = dict(learn=learn, fixed=hand, q=q, beta=0.2, behaviour_epsilon=0.2, credit_window=2)
        bandit = evaluate(task, sim, dummy, draws, alpha, **kw)
        as_q = evaluate(task, sim, dummy, draws, alpha, rule=plain, **kw)
        for field in COMPARED:
            assert np.array_equal(getattr(bandit, field), getattr(as_q, field)), field
    own = evaluate(task, sim, dummy, draws, alpha, rule=q_learning(task, sim, 0.0), **kw)
    assert not np.array_equal(own.q, bandit.q)  # the task's own rewards and applicability


@pytest.mark.parametrize("name", TASKS)
def test_frozen_tables_act_only_where_they_apply(name):
    """Tables that act everywhere, frozen, with the q_learning rule: the lifetimes of the behaviour
    set whose activity is the applicability table (the masks path)."""
    task, sim, draws, q, hand, _ = setup(name, epsilon=0.0)
    rule = q_learning(task, sim, 0.9)
    q[..., 0], q[..., 1] = 1.0, 0.0
    masks = percept_masks(np.repeat(rule.applicable[None], 3, 0), task.state_of_percept(sim))
    alpha = alpha_schedule(0.1, 0.99, 4)
    for learn in (False, True):
        plain = evaluate(task, sim, masks, draws, alpha, learn=learn, fixed=hand)
        frozen = evaluate(task, sim, masks * 0, draws, alpha, learn=learn, fixed=hand, q=q,
                          rule=rule)  # fmt: skip
        assert np.array_equal(plain.episode_reward, frozen.episode_reward)
        assert np.array_equal(plain.values, frozen.values)
    everywhere = evaluate(task, sim, masks * 0, draws, alpha, learn=True, fixed=hand, q=q)
    assert not np.array_equal(everywhere.episode_reward, frozen.episode_reward)


# --- one step of lifting, by hand -----------------------------------------------------------------
# Heights 2.2, 2.6, 2.9 at rest: tilted (35.1 degrees), robot 0 lowest, robot 2 highest, all below
# the goal. The hand structure Stop > SlowDown > HurryUp > DontGoFast > PushMore; the tables make
# Stop pass, SlowDown act only for the highest robot (its state 2 * 2 + 1 = 5), HurryUp only for
# the lowest (state 1), DontGoFast act everywhere (but it applies only at v >= v_max, so it
# passes), PushMore act (Q [0.5, 0.2]). So robot 0's HurryUp controls (layer 2, v = 1), robot 1's
# PushMore (layer 4, v = 1), robot 2's SlowDown (layer 1, v = 0). After the step: heights 2.205,
# 2.605, 2.9, tilt 34.9 degrees (a drop of 0.18 < 0.5): r21 = -0.1, r22 = -0.1 sqrt(1) = -0.1;
# r23 = -0.1, +1, +1 (|z - 3| < 0.5 for robots 1 and 2); r24 = r25 = 0. Every state is the same
# after the step but the velocity buckets (DontGoFast's), so s' = s for the others.
R21, R22 = -0.1, -0.1
R23 = (-0.1, 1.0, 1.0)
CTRL = (2, 4, 1)
BETA, GAMMA = 0.5, 0.5


def lifting_step(rows: int):
    task = tasks.get("lifting")
    sim = dataclasses.replace(task.params(), steps=1)
    q = np.zeros((1, rows, 5, 6, 2))
    q[..., 1] = 1.0  # pass
    q[:, :, SLOW_DOWN, 5] = [1.0, 0.0]
    q[:, :, HURRY_UP, 1] = [1.0, 0.0]
    q[:, :, DONT_GO_FAST] = [1.0, 0.0]
    q[:, :, PUSH_MORE, 0] = [0.5, 0.2]
    z0 = np.array([[[2.2, 2.6, 2.9]]])
    shape = (1, 1, 3)
    draws = Draws((z0,), np.zeros((*shape, 1), np.int64), np.zeros(shape), np.ones(shape),
                  np.zeros(shape, np.int64))  # fmt: skip
    hand = structure_index(task.index(task.hand_order), permutations(5))
    rule = q_learning(task, sim, GAMMA)
    life = evaluate(task, sim, np.zeros((1, 72), np.int64), draws, np.zeros(1), learn=False,
                    fixed=hand, q=q, beta=BETA, rule=rule)  # fmt: skip
    rec = replay(task, sim, np.zeros(72, np.int64), [hand] * 3, (z0,), q=q[0], rule=rule)
    assert rec["ctrl"][1].tolist() == list(CTRL)  # the story above
    assert rec["reward"][1].tolist() == [R21 + R22 + r + 0.0 + 0.0 for r in R23]
    return q[0], life.q[0]


def moved(value: float, reward: float, best: float) -> float:
    """Q[s, a] after one update toward reward + gamma * best."""
    return value + BETA * (reward + GAMMA * best - value)


def test_one_q_learning_step_by_hand():
    """Each robot's own tables: every layer down to the controller that applies moves its entry
    toward its own reward plus gamma times its best value at its next state."""
    before, after = lifting_step(rows=3)
    want = before.copy()
    goal = [R23[i] + 0.0 for i in range(3)]  # Stop's own reward: (23) + (24)
    tilt = R21 + R22  # SlowDown's and HurryUp's: (21) + (22)
    for i in range(3):  # Stop passed for every robot, below the goal then and after (s = s' = 0)
        want[i, STOP, 0, 1] = moved(1.0, goal[i], best=1.0)
    want[0, SLOW_DOWN, 1, 1] = moved(1.0, tilt, best=1.0)  # robot 0: SlowDown passed ...
    want[0, HURRY_UP, 1, 0] = moved(1.0, tilt, best=1.0)  # ... and HurryUp acted
    want[1, SLOW_DOWN, 3, 1] = moved(1.0, tilt, best=1.0)  # robot 1: both passed ...
    want[1, HURRY_UP, 3, 1] = moved(1.0, tilt, best=1.0)
    # ... DontGoFast (v = 0) does not apply: untouched; PushMore acted, its reward (23)
    want[1, PUSH_MORE, 0, 0] = moved(0.5, R23[1], best=0.5)
    want[2, SLOW_DOWN, 5, 0] = moved(1.0, tilt, best=1.0)  # robot 2: SlowDown acted
    assert np.array_equal(after, want)
    assert want[0, STOP, 0, 1] == pytest.approx(0.7) and want[1, STOP, 0, 1] == 1.25
    assert want[1, PUSH_MORE, 0, 0] == 0.875 and want[2, SLOW_DOWN, 5, 0] == pytest.approx(0.65)


def test_a_team_table_takes_the_robots_updates_in_robot_order():
    """One table the team: all three robots' Stop passed in state 0, so the one entry Q_Stop[0,
    No-Action] moves three times in the step, robot 0 first, each update starting from (and
    bootstrapping on) the value the one before left."""
    before, after = lifting_step(rows=1)
    want = before.copy()
    entry = 1.0
    for i in range(3):  # the next-state best is the entry itself: Q_Stop[0] = [0, entry]
        entry = moved(entry, R23[i] + 0.0, best=entry)
    want[0, STOP, 0, 1] = entry
    tilt = R21 + R22
    want[0, SLOW_DOWN, 1, 1] = moved(1.0, tilt, best=1.0)
    want[0, HURRY_UP, 1, 0] = moved(1.0, tilt, best=1.0)
    want[0, SLOW_DOWN, 3, 1] = moved(1.0, tilt, best=1.0)
    want[0, HURRY_UP, 3, 1] = moved(1.0, tilt, best=1.0)
    want[0, PUSH_MORE, 0, 0] = moved(0.5, R23[1], best=0.5)
    want[0, SLOW_DOWN, 5, 0] = moved(1.0, tilt, best=1.0)
    assert np.array_equal(after, want)
    assert entry == pytest.approx(1.26875)  # 1 -> 0.7 -> 1.025 -> 1.26875
    backwards = 1.0
    for i in (2, 1, 0):
        backwards = moved(backwards, R23[i], best=backwards)
    assert backwards != pytest.approx(entry)  # the order shows
