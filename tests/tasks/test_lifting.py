"""The lifting task (docs/method.md §1, Tables 3-5): geometry, perception, actions, rewards
(20)-(25)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from coevo.tasks import lifting
from coevo.tasks.lifting import (
    DONT_GO_FAST,
    HURRY_UP,
    PUSH_MORE,
    SLOW_DOWN,
    STOP,
    LiftingConf,
)
from coevo.tasks.lifting import kernel as lifting_kernel
from coevo.tasks.lifting.kernel import (
    apply_action,
    ranks,
    robot_reward,
    shared_reward,
    tilt_slope,
)
from coevo.tasks.lifting.kernel import percept as _percept
from coevo.tasks.lifting.reference import tilt_degrees as tilt_deg

PAPER = LiftingConf()


def percept(v, z, rank, tilted, z_goal, v_max=5):
    return _percept(v, z, rank, tilted, z_goal, v_max)


def slope(deg: float) -> float:
    return math.tan(math.radians(deg))


def plain_slope(z0: float, z1: float, z2: float, side: float) -> float:
    """tan(tau) of the plane through the three contact points, dividing by ``side``."""
    gx = (z1 - z0) / side
    gy = (2.0 * z2 - z0 - z1) / (side * math.sqrt(3.0))
    return math.sqrt(gx * gx + gy * gy)


def test_tilt_of_hand_computed_planes():
    # robot 1 one side higher, robot 2 at the mean of 0 and 1: plane rises along x only
    assert tilt_deg([0.0, 1.0, 0.5], side=1.0) == pytest.approx(45.0)
    # robot 2 raised by h: gradient along y is 2h / (s sqrt 3)
    h = math.sqrt(3.0) / 2.0
    assert tilt_deg([0.0, 0.0, h], side=1.0) == pytest.approx(45.0)
    assert tilt_deg([2.0, 2.0, 2.0], side=1.0) == 0.0
    # a larger triangle halves the slope
    assert tilt_deg([0.0, 2.0, 1.0], side=2.0) == pytest.approx(45.0)
    p = lifting_kernel.params(PAPER)
    assert tilt_slope(0.0, 1.0, 0.5, p, p.side_pow2) == pytest.approx(1.0)
    z = [2.1, 2.7, 2.4]
    assert math.degrees(math.atan(tilt_slope(*z, p, p.side_pow2))) == pytest.approx(
        tilt_deg(z, 1.0)
    )
    assert math.degrees(math.atan(plain_slope(*z, 1.0))) == pytest.approx(tilt_deg(z, 1.0))


def test_ranks_lowest_to_highest_ties_by_index():
    assert ranks(1.0, 3.0, 2.0) == (0, 2, 1)
    assert ranks(2.0, 2.0, 2.0) == (0, 1, 2)
    assert ranks(5.0, 1.0, 1.0) == (2, 0, 1)


def test_percept_encodes_bucket_goal_rank_tilt():
    # ((bucket * 2 + at_goal) * 3 + rank) * 2 + tilted
    assert percept(0, 2.5, 0, 0, 3.0) == 0
    assert percept(-3, 2.5, 0, 0, 3.0) == 0  # v <= 0 -> bucket 0
    assert percept(7, 3.0, 2, 1, 3.0) == ((5 * 2 + 1) * 3 + 2) * 2 + 1 == 71
    assert percept(3, 2.9, 1, 1, 3.0) == ((3 * 2 + 0) * 3 + 1) * 2 + 1
    assert lifting.decode_percept(71) == (5, 1, 2, 1)


def test_behaviour_states_follow_table_4():
    p = percept(4, 3.2, 2, 1, 3.0)
    assert lifting.behaviour_state(PUSH_MORE, p) == 0
    assert lifting.behaviour_state(DONT_GO_FAST, p) == 4
    assert lifting.behaviour_state(STOP, p) == 1
    assert lifting.behaviour_state(HURRY_UP, p) == 2 * 2 + 1
    assert lifting.behaviour_state(SLOW_DOWN, p) == 5
    sop = lifting.state_of_percept(PAPER)
    assert sop.shape == (5, 72)  # (v_max + 1) * 2 * 3 * 2 percepts
    for b, n in enumerate(lifting.states(PAPER)):
        assert sop[b].max() == n - 1
    assert lifting.states(PAPER) == (1, 6, 2, 6, 6)  # Table 4


@pytest.mark.parametrize(
    "b, v, expected",
    [
        (PUSH_MORE, 5, 6),  # no cap
        (DONT_GO_FAST, 7, 5),
        (DONT_GO_FAST, 3, 3),
        (STOP, 4, 0),
        (HURRY_UP, 4, 5),
        (HURRY_UP, 5, 5),
        (SLOW_DOWN, 1, 0),
        (SLOW_DOWN, 0, 0),
        (SLOW_DOWN, 3, 2),
    ],
)
def test_actions(b, v, expected):
    assert apply_action(b, v, 1, 5) == expected


def test_reward_terms_worked_by_hand():
    # k = 4, tilt 10 -> 9.4 degrees (a drop of 0.6 > 0.5): r21 = +1; tilt >= tau0: r22 = -0.1*2
    shared = shared_reward(slope(10.0), slope(9.4), 4, slope(5.0), slope(0.5))
    assert shared == pytest.approx(1.0 - 0.2)
    # z = 3.3: near the goal (r23 = +1) but past goal + 0.2 (r24 = -1); v = 6 > 5: r25 = -0.1
    assert robot_reward(shared, 3.3, 6, 3.0, 5) == pytest.approx(0.8 + 1.0 - 1.0 - 0.1)
    # k = 9, tilt 3 -> 2.8 (drop 0.2: r21 = -0.1), level: r22 = 1/3; far below goal: r23 = -0.1
    shared = shared_reward(slope(3.0), slope(2.8), 9, slope(5.0), slope(0.5))
    assert shared == pytest.approx(-0.1 + 1.0 / 3.0)
    assert robot_reward(shared, 2.0, 2, 3.0, 5) == pytest.approx(shared - 0.1)
    # rising tilt is punished by r21; a tilt below 0.5 degrees cannot drop by 0.5
    assert shared_reward(slope(4.0), slope(4.2), 1, slope(5.0), slope(0.5)) == pytest.approx(0.9)
    assert shared_reward(slope(0.4), 0.0, 1, slope(5.0), slope(0.5)) == pytest.approx(0.9)


def test_tilt_drop_threshold_matches_degrees():
    # the kernel compares slopes; it must agree with the literal degree test on either side
    for prev, now in [(8.0, 7.49), (8.0, 7.51), (0.6, 0.09), (0.6, 0.11), (30.0, 29.4)]:
        r22 = 1.0 if now < 5.0 else -0.1  # k = 1
        r21 = shared_reward(slope(prev), slope(now), 1, slope(5.0), slope(0.5)) - r22
        assert r21 == pytest.approx(1.0 if now - prev < -0.5 else -0.1)


def test_hand_behaviours_are_table_2():
    act = lifting.hand_activity(PAPER)
    assert act[PUSH_MORE, :1].tolist() == [1]
    assert act[DONT_GO_FAST, :6].tolist() == [0, 0, 0, 0, 0, 1]
    assert act[STOP, :2].tolist() == [0, 1]
    assert act[HURRY_UP, :6].tolist() == [0, 1, 0, 0, 0, 0]  # lowest and tilted
    assert act[SLOW_DOWN, :6].tolist() == [0, 0, 0, 0, 0, 1]  # highest and tilted


@pytest.mark.parametrize("v_max", [3, 5, 8])
def test_dont_go_fast_buckets_follow_v_max(v_max):
    """DontGoFast sees v <= 0, 1, ..., v_max - 1, >= v_max (Table 4 at v_max = 5), and the hand
    DontGoFast acts in the top bucket only, so the hand behaviours never exceed v_max."""
    sim = LiftingConf(v_max=v_max)
    assert lifting.states(sim)[DONT_GO_FAST] == v_max + 1
    buckets = [percept(v, 2.5, 0, 0, 3.0, v_max) // 12 for v in range(-1, v_max + 3)]
    assert buckets == [0, 0, *range(1, v_max), v_max, v_max, v_max]
    hand = lifting.hand_activity(sim)[DONT_GO_FAST, : v_max + 1]
    assert hand.tolist() == [0] * v_max + [1]


def test_hand_design_keeps_velocity_under_any_v_max():
    from coevo.agent.behaviours import percept_masks
    from coevo.agent.structure import permutations, structure_index
    from coevo.lifetime import replay

    task = lifting.TASK
    for v_max in (2, 3, 5, 7):
        sim = LiftingConf(v_max=v_max, steps=60)
        mask = percept_masks(lifting.hand_activity(sim)[None], lifting.state_of_percept(sim))[0]
        hand = structure_index(task.index(task.hand_order), permutations(5))
        rec = replay(task, sim, mask, [hand] * 3, (np.array([[[2.0, 2.1, 2.2]]]),))
        v = rec["trace"][:, :, 1]
        assert v.max() == v_max  # it reaches the limit and never passes it


def test_draw_world_is_table_5_initial_heights():
    rng = np.random.default_rng(0)
    (z,) = lifting_kernel.draw_world(rng, 40, 5, LiftingConf(z_init=[1.5, 2.5]))
    assert z.shape == (40, 5, 3) and (z >= 1.5).all() and (z <= 2.5).all()
    assert z.std() > 0.2  # spread over the interval, not a constant


def test_rewards_stay_within_the_bounds_of_eq_20():
    rng = np.random.default_rng(0)
    p = lifting_kernel.params(PAPER)
    for k in (1, 4, 100):
        for g_prev, g_now, zi, v in rng.uniform([0, 0, 0, 0], [1, 1, 6, 12], (200, 4)):
            r = robot_reward(
                shared_reward(g_prev, g_now, k, p.tan_tau0, p.tan_drop), zi, int(v), 3.0, 5
            )
            assert -1.4 - 0.1 * math.sqrt(k) <= r <= 2.0 + 1.0 / math.sqrt(k)


@pytest.mark.parametrize("side, pow2", [(1.0, True), (2.0, True), (0.25, True), (3.0, False)])
def test_the_fast_slope_is_the_slope_to_the_bit(side, pow2):
    """Dividing by a power of two and multiplying by its (exact) reciprocal give the same bits;
    any other side keeps the division."""
    p = lifting_kernel.params(LiftingConf(side=side))
    assert p.side_pow2 is pow2
    z = np.random.default_rng(1).uniform(1.0, 4.0, size=(2000, 3))
    for z0, z1, z2 in z:
        assert tilt_slope(z0, z1, z2, p, p.side_pow2) == plain_slope(z0, z1, z2, side)
        assert tilt_slope(z0, z1, z2, p, False) == plain_slope(z0, z1, z2, side)
    if not pow2:  # the multiplication would not be exact here: the guard matters
        fast = [tilt_slope(*row, p, True) for row in z]
        assert any(f != plain_slope(*row, side) for f, row in zip(fast, z, strict=True))
