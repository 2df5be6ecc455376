"""The one-population GA (``ga.method=joint``, docs/method.md §8): whole sets are drawn, credited
(eq 14 for the set) and selected; crossover (eq 19) and mutation (eqs 17, 18) act per behaviour."""

from __future__ import annotations

import numpy as np
import pytest

from coevo.evolution.joint import breed_sets, draw_sets, set_fitness
from coevo.evolution.pools import Operators

NO_OPS = dict(p_crossover=0.0, p_hard=0.0, p_soft=0.0, soft_scale=0.1, init_sigma=1.0)


def constant_pools(population: int, states=(1, 3)) -> list[np.ndarray]:
    """Individual j's table of kind b is all ``(j + 1) * 10**b``: a child's table tells its
    parents."""
    values = np.arange(1, population + 1, dtype=np.float64)
    return [np.ones((population, s, 2)) * (10.0**b * values)[:, None, None] for b, s in
            enumerate(states)]  # fmt: skip


def test_set_fitness_is_the_mean_of_the_trials_the_set_joined():
    members = np.array([1, 0, 1, 1, 3])
    fit = np.array([0.5, -1.0, 1.5, 0.1, 2.0])
    # set 0: -1; set 1: (0.5 + 1.5 + 0.1) / 3 = 0.7; set 3: 2; set 2 joined none: the lowest, -1
    assert set_fitness(members, fit, 4).tolist() == pytest.approx([-1.0, 0.7, -1.0, 2.0])


def test_draw_sets_takes_one_whole_set_per_trial():
    d = draw_sets(np.random.default_rng(0), 40, 8, 5, "random")
    assert d.shape == (40, 5) and (d == d[:, :1]).all() and d.min() >= 0 and d.max() < 8
    b = draw_sets(np.random.default_rng(0), 40, 8, 3, "balanced")
    assert (b == b[:, :1]).all()
    assert np.bincount(b[:, 0], minlength=8).tolist() == [5] * 8  # 40 / 8 trials each


def test_elites_are_the_best_whole_sets_copied_unchanged():
    pools = [np.random.default_rng(100 + b).normal(size=(5, s, 2)) for b, s in enumerate((1, 6, 2))]
    fitness = np.array([0.1, 0.9, -0.3, 0.9, 0.5])  # best: 1 and 3 (a tie: the first first)
    out = breed_sets(
        pools, fitness, np.random.default_rng(1), Operators(elites=2, **{**NO_OPS, "p_hard": 1.0})
    )
    assert [o.shape for o in out] == [p.shape for p in pools]
    for o, p in zip(out, pools, strict=True):
        assert np.array_equal(o[0], p[1]) and np.array_equal(o[1], p[3])
        assert not any(np.array_equal(o[j], p[i]) for j in range(2, 5) for i in range(5))


def test_selection_takes_whole_sets():
    """Without crossover and mutation every child is a copy of one parent set: its tables of all
    kinds come from the same individual."""
    pools = constant_pools(30)
    fitness = np.random.default_rng(2).random(30)
    out = breed_sets(pools, fitness, np.random.default_rng(3), Operators(elites=0, **NO_OPS))
    parent = out[0][:, 0, 0]
    assert np.array_equal(out[1], 10.0 * np.broadcast_to(parent[:, None, None], (30, 3, 2)))
    assert len(set(parent)) > 1  # several parents were chosen


def test_crossover_eq_19_per_behaviour_with_its_own_alpha():
    """p_crossover = 1 and two candidate parents (1 and 2 by value): a child's kind-0 table is
    alpha_0 p1 + (1 - alpha_0) p2, its kind-1 table 10 (alpha_1 p1 + (1 - alpha_1) p2), with the
    same parents and an alpha of its own; one alpha per table (it is constant)."""
    pools = constant_pools(3)  # values 1, 2, 3 and 10, 20, 30
    fitness = np.array([0.0, 1.0, 1.0])  # roulette weights 1e-6, 1, 1: parents 1 and 2 (2, 3)
    out = breed_sets(
        pools,
        fitness,
        np.random.default_rng(4),
        Operators(elites=0, **{**NO_OPS, "p_crossover": 1.0}),
    )
    for o in out:
        assert (o == o[:, :1, :1]).all()  # every table constant: one alpha each
    a, b = out[0][:, 0, 0], out[1][:, 0, 0] / 10.0
    for v in (a, b):
        assert ((v >= 2.0 - 1e-9) & (v <= 3.0 + 1e-9)).all()
    crossed = (a % 1.0 != 0) & (b % 1.0 != 0)  # strictly between the two parents
    assert crossed.any() and not np.allclose(a[crossed], b[crossed])  # alphas differ by kind


def test_crossover_rate_and_mutation_per_behaviour():
    pools = constant_pools(2000)
    fitness = np.zeros(2000)
    out = breed_sets(
        pools, fitness, np.random.default_rng(5),
        Operators(elites=0, **{**NO_OPS, "p_crossover": 0.3, "p_hard": 0.4}),
    )  # fmt: skip
    values = [o[:, 0, 0] / 10.0**b for b, o in enumerate(out)]
    integral = [(v % 1.0 == 0) & (v >= 1) & (v <= 2000) for v in values]  # a parent's table
    hard = [~(o == o[:, :1, :1]).all(axis=(1, 2)) for o in out]  # fresh: not constant
    for h in hard:
        assert h.mean() == pytest.approx(0.4, abs=0.04)  # eq (17) at p_hard per table
    assert not np.array_equal(hard[0], hard[1])  # each behaviour's own draw
    copied = integral[0] & ~hard[0]
    # a child is crossed with p_crossover (not crossed: a copy of its parent 1 in every kind)
    assert (1 - copied[~hard[0]].mean()) == pytest.approx(0.3 * (1 - 1 / 2000), abs=0.04)


def test_soft_mutation_eq_18_per_table():
    """One parent set (values 1 and 10, 500 x 2 tables): every entry of each child table moves by
    N(0, sigma^2), sigma = 0.1 ||Q||_F = 0.1 value sqrt(1000), the table's own norm."""
    pools = constant_pools(1, states=(500, 500))
    out = breed_sets(
        pools, np.zeros(1), np.random.default_rng(6),
        Operators(elites=0, **{**NO_OPS, "p_soft": 1.0, "soft_scale": 0.1}),
    )  # fmt: skip
    for b, o in enumerate(out):
        moved = (o - pools[b]).ravel()
        sigma = 0.1 * 10.0**b * np.sqrt(1000)
        assert moved.std() == pytest.approx(sigma, rel=0.06) and abs(moved.mean()) < sigma / 10
