"""Zero-Order structure learning: eq (8) values, the stochastic and the exact search (the kernel's
functions and the plain reference's; eq (12) is checked by hand in the kernel, test_settings.py)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from coevo import reference
from coevo.agent.structure import alpha_schedule, flat_value, permutations, value_offsets
from coevo.agent.structure import exact_search as _exact_search
from coevo.agent.structure import structure_index as _structure_index

PERMS = permutations(5)
OFFSETS = value_offsets(5)
STRUCTURES = [tuple(p) for p in PERMS.tolist()]  # the reference's structures, the same order


def structure_index(structure, perms=PERMS):
    return _structure_index(structure, perms)


def structure_value(V, p):
    return reference.structure_value(V.tolist(), STRUCTURES[p])


def stochastic_search(V, candidates):
    return reference.choose(V.tolist(), STRUCTURES, candidates, 0.0, 1.0, 0, 0.0, False)


def exact_search(V, tie_u):
    return _exact_search(V.ravel(), OFFSETS, tie_u, np.empty(len(PERMS)))


def choose_structure(V, cands, tie_u, eps_u, eps_pick, epsilon, exact):
    return reference.choose(V.tolist(), STRUCTURES, cands, tie_u, eps_u, eps_pick, epsilon, exact)


def test_perms_are_all_structures_once():
    assert PERMS.shape == (120, 5)
    assert len({tuple(p) for p in PERMS}) == 120
    for n, count in ((2, 2), (4, 24), (6, 720)):
        table = permutations(n)
        assert table.shape == (count, n) and len({tuple(p) for p in table}) == count
        assert (np.sort(table, axis=1) == np.arange(n)).all()
    assert structure_index([2, 4, 3, 1, 0]) == next(
        i for i, p in enumerate(PERMS) if list(p) == [2, 4, 3, 1, 0]
    )


def test_alpha_schedule_table_5():
    a = alpha_schedule(0.1, 0.99, 20)
    assert a[0] == pytest.approx(0.1)
    assert a[1] == pytest.approx(0.099)
    assert a[19] == pytest.approx(0.1 * 0.99**19)


def test_structure_value_eq_8():
    V = np.arange(25, dtype=float).reshape(5, 5)
    p = structure_index([2, 4, 3, 1, 0])
    assert structure_value(V, p) == 2 + (5 + 4) + (10 + 3) + (15 + 1) + (20 + 0)
    # the kernel reads the same pairs through flat offsets l * 5 + T(l)
    assert OFFSETS[p].tolist() == [2, 9, 13, 16, 20]
    assert flat_value(V.ravel(), OFFSETS, p) == 2 + 9 + 13 + 16 + 20


def test_stochastic_search_keeps_first_strict_maximum():
    V = np.zeros((5, 5))
    a, b, c = (structure_index(s) for s in ([0, 1, 2, 3, 4], [0, 1, 2, 4, 3], [1, 0, 2, 3, 4]))
    assert stochastic_search(V, np.array([c, b, a])) == c  # all tie at 0: the first candidate
    V[0, 0] = 1.0  # a and b are worth 1, c is worth 0
    assert stochastic_search(V, np.array([c, b, a])) == b  # a ties with b: not strictly better
    assert stochastic_search(V, np.array([c, a, b])) == a
    assert stochastic_search(V, np.array([c])) == c


def test_exact_search_equals_linear_assignment(rng):
    for _ in range(50):
        V = rng.normal(size=(5, 5))
        p = exact_search(V, 0.5)
        rows, cols = linear_sum_assignment(V, maximize=True)
        assert structure_value(V, p) == pytest.approx(V[rows, cols].sum())
        assert list(PERMS[p]) == list(cols[np.argsort(rows)])  # unique for continuous random V
        assert choose_structure(V, np.array([0]), 0.5, 1.0, 0, 0.0, True) == p  # the reference


def test_exact_search_breaks_ties_uniformly():
    V = np.zeros((5, 5))
    # all 120 tie: tie_u in [k/120, (k+1)/120) picks structure k
    assert exact_search(V, 0.0) == 0
    assert exact_search(V, 0.999999) == 119
    assert exact_search(V, 60.5 / 120) == 60
    # two optima: behaviour 0 on top is worth 1 and the rest tie -> 24 tied structures
    V[0, 0] = 1.0
    tied = [p for p in range(120) if PERMS[p, 0] == 0]
    assert [exact_search(V, (k + 0.5) / 24) for k in range(24)] == tied


def test_choose_structure_epsilon_and_modes():
    V = np.zeros((5, 5))
    V[1, 3] = 2.0  # behaviour 3 in layer 1 is worth 2; every structure without it is worth 0
    good = structure_index([0, 3, 1, 2, 4])
    cands = np.array([0, 1, good, 2])
    assert choose_structure(V, cands, 0.3, 0.05, 77, 0.1, False) == 77  # explore: u < eps
    assert choose_structure(V, cands, 0.3, 0.1, 77, 0.1, False) == good  # u = eps: no
    assert choose_structure(V, cands, 0.3, 0.5, 77, 0.1, False) == good  # best candidate
    assert choose_structure(V, cands[:2], 0.3, 0.5, 77, 0.1, False) == 0  # a tie: the first
    # exact: the 24 structures with behaviour 3 in layer 1 tie at 2; tie_u = 0.3 takes the 8th
    # (int(0.3 * 24) = 7) in lexicographic order: 0>3>1>2>4, 0>3>1>4>2, 0>3>2>1>4, 0>3>2>4>1,
    # 0>3>4>1>2, 0>3>4>2>1, 1>3>0>2>4, 1>3>0>4>2
    assert PERMS[choose_structure(V, cands, 0.3, 0.5, 77, 0.1, True)].tolist() == [1, 3, 0, 4, 2]
    assert PERMS[choose_structure(V, cands, 0.0, 0.5, 77, 0.0, True)].tolist() == [0, 3, 1, 2, 4]
    assert PERMS[choose_structure(V, cands, 0.99, 0.5, 77, 0.0, True)].tolist() == [4, 3, 2, 1, 0]
    assert choose_structure(V, cands, 0.3, 0.999, 77, 1.0, True) == 77  # epsilon 1: always
    assert choose_structure(V, cands, 0.3, 0.0, 77, 0.0, False) == good  # epsilon 0: never
