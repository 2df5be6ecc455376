"""Q-table behaviours: greedy choice (eq 16), activity tables and per-percept masks."""

from __future__ import annotations

import numpy as np

from coevo.agent import behaviours as bh
from coevo.tasks import lifting
from coevo.tasks.lifting.kernel import percept as _percept

PAPER = lifting.LiftingConf()
SOP = lifting.state_of_percept(PAPER)


def percept(v, z, rank, tilted, z_goal):
    return _percept(v, z, rank, tilted, z_goal, 5)


def test_greedy_activity_acts_where_action_value_is_not_below_no_action():
    q = np.array([[0.3, -0.2], [-1.0, 0.5], [0.7, 0.7]])
    assert bh.greedy_activity(q).tolist() == [1, 0, 1]  # a tie acts (Q[s,0] >= Q[s,1])


def test_activity_to_q_round_trips():
    act = np.array([1, 0, 0, 1], dtype=np.uint8)
    q = bh.activity_to_q(act)
    assert q.tolist() == [[1, 0], [0, 1], [0, 1], [1, 0]]
    assert bh.greedy_activity(q).tolist() == act.tolist()


def test_hand_q_tables_reproduce_table_2():
    states = lifting.states(PAPER)
    tables = bh.hand_q_tables(lifting.hand_activity(PAPER), states)
    assert [t.shape for t in tables] == [(n, 2) for n in states]
    act = bh.stack_activity([bh.greedy_activity(t)[None] for t in tables])[0]
    assert (act == lifting.hand_activity(PAPER)).all()


def test_percept_masks_set_one_bit_per_active_behaviour():
    act = lifting.hand_activity(PAPER)[None]
    mask = bh.percept_masks(act, SOP)[0]
    # v = 7, at goal, highest, tilted: PushMore, DontGoFast (v >= 5), Stop, SlowDown are active
    p = percept(7, 3.1, 2, 1, 3.0)
    expected = (1 << lifting.PUSH_MORE) | (1 << lifting.DONT_GO_FAST)
    expected |= (1 << lifting.STOP) | (1 << lifting.SLOW_DOWN)
    assert mask[p] == expected
    # v = 2, below goal, lowest, tilted: PushMore and HurryUp
    p = percept(2, 2.5, 0, 1, 3.0)
    assert mask[p] == (1 << lifting.PUSH_MORE) | (1 << lifting.HURRY_UP)
    # only PushMore when level, slow and below the goal
    assert mask[percept(1, 2.5, 1, 0, 3.0)] == 1 << lifting.PUSH_MORE


def test_percept_masks_agree_with_state_maps(rng):
    act = rng.integers(0, 2, size=(3, 5, 6)).astype(np.uint8)
    masks = bh.percept_masks(act, SOP)
    for t in range(3):
        for p in range(SOP.shape[1]):
            for b in range(5):
                bit = (masks[t, p] >> b) & 1
                assert bit == act[t, b, lifting.behaviour_state(b, p)]
