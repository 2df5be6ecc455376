"""The evolved structure pool (``structure.mode=evolved``, docs/method.md §9): order crossover and
swap mutation on hand-computed permutations, breeding's rules, and eq (14) for structures."""

from __future__ import annotations

import numpy as np
import pytest

from coevo.agent.structure import permutations
from coevo.evolution.fitness import share_fitness
from coevo.evolution.pools import Operators
from coevo.evolution.structures import (
    breed_structures,
    order_crossover,
    random_structures,
    selection,
    structure_rows,
    swap_mutation,
)


def ops(elites: int, p_crossover: float, p_hard: float) -> Operators:
    """The structure pool's operators (it takes no soft mutation)."""
    return Operators(elites, p_crossover, p_hard, p_soft=0.0, soft_scale=0.1, init_sigma=1.0)


def is_permutation(p, n) -> bool:
    return sorted(np.asarray(p).tolist()) == list(range(n))


def test_order_crossover_gives_the_textbook_child():
    # the OX1 example of Eiben & Smith, Introduction to Evolutionary Computing (order crossover):
    # p1 = 1 2 3 4 5 6 7 8 9, p2 = 9 3 7 8 2 6 5 1 4, segment 4 5 6 7 (positions 3..6): the rest
    # from p2 read after the second cut (1 4 9 3 7 8 2 6 5 without 4 5 6 7: 1 9 3 8 2), written
    # after the second cut and wrapping: child 3 8 2 4 5 6 7 1 9.
    p1 = np.array([1, 2, 3, 4, 5, 6, 7, 8, 9]) - 1
    p2 = np.array([9, 3, 7, 8, 2, 6, 5, 1, 4]) - 1
    child = order_crossover(p1, p2, 3, 6)
    assert (child + 1).tolist() == [3, 8, 2, 4, 5, 6, 7, 1, 9]
    # the other child, the parents' roles swapped: segment 8 2 6 5; rest of p1 after the cut
    # (8 9 1 2 3 4 5 6 7 without 8 2 6 5: 9 1 3 4 7): child 3 4 7 8 2 6 5 9 1
    assert (order_crossover(p2, p1, 3, 6) + 1).tolist() == [3, 4, 7, 8, 2, 6, 5, 9, 1]


def test_order_crossover_at_the_edges():
    p1, p2 = np.array([0, 1, 2, 3, 4]), np.array([4, 3, 2, 1, 0])
    assert order_crossover(p1, p2, 0, 4).tolist() == [0, 1, 2, 3, 4]  # all of p1
    # one gene kept (2 at position 2); the rest in p2's order from position 3 on: 1 0 4 3
    assert order_crossover(p1, p2, 2, 2).tolist() == [4, 3, 2, 1, 0]
    # segment 0 1 at the front; p2 read from position 2: 2 1 0 4 3 -> 2 4 3, placed at 2, 3, 4
    assert order_crossover(p1, p2, 0, 1).tolist() == [0, 1, 2, 4, 3]
    rng = np.random.default_rng(3)
    for _ in range(200):
        a, b = rng.permutation(7), rng.permutation(7)
        lo, hi = sorted(rng.integers(0, 7, 2))
        child = order_crossover(a, b, lo, hi)
        assert is_permutation(child, 7) and (child[lo : hi + 1] == a[lo : hi + 1]).all()


def test_swap_mutation_swaps_two_layers():
    p = np.array([4, 0, 3, 1, 2])
    assert swap_mutation(p, 1, 3).tolist() == [4, 1, 3, 0, 2]
    assert p.tolist() == [4, 0, 3, 1, 2]  # a copy


def test_random_structures_are_uniform_permutations():
    s = random_structures(np.random.default_rng(0), 12000, 3)
    assert all(is_permutation(p, 3) for p in s)
    counts = np.bincount(structure_rows(s, permutations(3)), minlength=6)
    assert counts.min() > 1850 and counts.max() < 2150  # 2000 each


def test_structure_rows_find_each_structure():
    perms = permutations(5)
    rows = np.array([0, 7, 119, 64])
    assert structure_rows(perms[rows], perms).tolist() == rows.tolist()


def test_a_structure_is_credited_with_the_mean_of_the_trials_it_joined():
    members = np.array([2, 0, 2, 2, 1, 0])  # the structure individual of each trial
    fit = np.array([0.3, -0.5, 0.9, 0.0, 1.2, 0.1])
    # 0: (-0.5 + 0.1) / 2 = -0.2; 1: 1.2; 2: (0.3 + 0.9 + 0.0) / 3 = 0.4; 3 joined none: -0.2
    assert share_fitness(members, fit, 4).tolist() == pytest.approx([-0.2, 1.2, 0.4, -0.2])


def test_breeding_keeps_the_elites_and_makes_permutations():
    rng = np.random.default_rng(7)
    pool = random_structures(rng, 10, 5)
    fitness = np.array([0.1, 0.9, -0.3, 0.9, 0.5, 0.0, 0.2, -1.0, 0.4, 0.3])
    out = breed_structures(pool, fitness, rng, ops(3, 0.8, 0.5))
    assert out.shape == pool.shape and all(is_permutation(p, 5) for p in out)
    assert (out[:3] == pool[[1, 3, 4]]).all()  # the best three, ties by index


def test_without_crossover_or_mutation_children_are_roulette_parents():
    pool = permutations(4)[[0, 5, 10, 15, 20]]  # distinct structures tell their parents
    fitness = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    a, b = np.random.default_rng(11), np.random.default_rng(11)
    out = breed_structures(pool, fitness, a, ops(1, 0.0, 0.0))
    _, parent1, _, _ = selection(fitness, b, 4, 0.0)
    assert (out[1:] == pool[parent1]).all() and (out[0] == pool[4]).all()


def test_the_rates_shift_no_draw():
    pool = random_structures(np.random.default_rng(1), 8, 5)
    fitness = np.linspace(0, 1, 8)
    after = []
    for p_c, p_h in [(0.0, 0.0), (1.0, 1.0), (0.3, 0.7)]:
        rng = np.random.default_rng(5)
        breed_structures(pool, fitness, rng, ops(2, p_c, p_h))
        after.append(rng.random())
    assert after[0] == after[1] == after[2]


def test_crossover_and_mutation_act_at_their_rates():
    pool = random_structures(np.random.default_rng(2), 6, 5)
    fitness = np.zeros(6)  # every parent equally likely
    cross = breed_structures(pool, fitness, np.random.default_rng(9), ops(0, 1.0, 0.0))
    copies = breed_structures(pool, fitness, np.random.default_rng(9), ops(0, 0.0, 0.0))
    swapped = breed_structures(pool, fitness, np.random.default_rng(9), ops(0, 0.0, 1.0))
    assert not (cross == copies).all()
    # every swapped child differs from its copy in exactly two layers
    assert ((swapped != copies).sum(axis=1) == 2).all()
