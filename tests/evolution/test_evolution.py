"""Co-evolution: trial fitness (13), sharing (14), operators (17-19), breeding, rates (26-27)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from coevo.evolution.fitness import share_fitness, trial_fitness
from coevo.evolution.pools import (
    Operators,
    breed,
    crossover,
    draw_trials,
    hard_mutation,
    init_pools,
    roulette,
    soft_mutation,
)
from coevo.evolution.schedule import fitness_derivative, mutation_on, mutation_rate_step


def test_trial_fitness_is_mean_of_last_k_episodes():
    ep = np.array([[0.0, 1.0, 2.0, 3.0], [4.0, -1.0, -2.0, 0.5]])
    assert trial_fitness(ep, 2).tolist() == [2.5, -0.75]
    assert trial_fitness(ep, 4).tolist() == [1.5, 0.375]


def test_share_fitness_eq_14_and_absent_individuals():
    members = np.array([0, 2, 0, 2, 2])
    fit = np.array([1.0, 0.3, 3.0, 0.6, 0.0])
    f = share_fitness(members, fit, population=4)
    # individual 0: (1 + 3) / 2; individual 2: (0.3 + 0.6 + 0) / 3; 1 and 3 joined no trial
    assert f.tolist() == pytest.approx([2.0, 0.3, 0.3, 0.3])


def test_crossover_eq_19_by_hand():
    q1 = np.array([[[1.0, 2.0]]])
    q2 = np.array([[[3.0, -2.0]]])
    assert crossover(q1, q2, 0.25)[0, 0].tolist() == [2.5, -1.0]


def test_soft_mutation_eq_18_scale():
    q = np.array([[3.0, 4.0]])  # norm 5
    assert soft_mutation(q, np.ones_like(q), 0.1)[0].tolist() == pytest.approx([3.5, 4.5])
    zero = np.zeros((1, 2))  # sigma = 0.1 * 0: a zero table stays put
    assert soft_mutation(zero, np.ones_like(zero), 0.1)[0].tolist() == [0.0, 0.0]


def test_hard_mutation_eq_17_is_fresh_normal():
    x = hard_mutation(np.random.default_rng(0), (4000, 6, 2), 1.0)
    assert x.shape == (4000, 6, 2)
    assert abs(x.mean()) < 0.02 and abs(x.std() - 1.0) < 0.02


def test_roulette_is_proportional_to_shifted_fitness():
    f = np.array([1.0, 2.0, 4.0])  # weights f - min + 1e-6 = 0, 1, 3 (+1e-6)
    picks = roulette(f, np.random.default_rng(1).random(40_000))
    share = np.bincount(picks, minlength=3) / picks.size
    assert share[0] < 1e-3
    assert share[1] == pytest.approx(0.25, abs=0.01)
    assert share[2] == pytest.approx(0.75, abs=0.01)


def test_init_pools_shapes_and_scale():
    pools = init_pools(np.random.default_rng(0), 20, (1, 6, 2, 6, 6), 2.0)
    assert [p.shape for p in pools] == [(20, n, 2) for n in (1, 6, 2, 6, 6)]
    assert np.concatenate([p.ravel() for p in pools]).std() == pytest.approx(2.0, rel=0.15)


def test_draw_trials_random_and_balanced():
    rng = np.random.default_rng(3)
    d = draw_trials(rng, 100, 20, 5, "random")
    assert d.shape == (100, 5) and d.min() >= 0 and d.max() < 20
    b = draw_trials(rng, 100, 20, 5, "balanced")
    for col in b.T:  # every individual joins exactly N / pool_size = 5 trials
        assert np.bincount(col, minlength=20).tolist() == [5] * 20
    b = draw_trials(rng, 30, 20, 2, "balanced")  # 30 = 20 + 10: each joins 1 or 2 trials
    for col in b.T:
        counts = np.bincount(col, minlength=20)
        assert sorted(set(counts)) == [1, 2] and counts.sum() == 30


def test_breed_copies_elites_and_respects_zero_rates():
    rng = np.random.default_rng(5)
    pool = rng.normal(size=(6, 3, 2))
    fitness = np.array([0.1, 0.9, 0.5, 0.2, 0.8, 0.0])
    kw = dict(elites=2, soft_scale=0.1, init_sigma=1.0)
    child = breed(
        pool,
        fitness,
        np.random.default_rng(0),
        Operators(p_crossover=0.0, p_hard=0.0, p_soft=0.0, **kw),
    )
    assert np.array_equal(child[0], pool[1]) and np.array_equal(child[1], pool[4])
    # no crossover, no mutation: every child is a copy of some parent
    for c in child[2:]:
        assert any(np.array_equal(c, p) for p in pool)
    # crossover only: children lie on segments between parents (convex, entry-wise bounded)
    child = breed(
        pool,
        fitness,
        np.random.default_rng(0),
        Operators(p_crossover=1.0, p_hard=0.0, p_soft=0.0, **kw),
    )
    assert (child >= pool.min(axis=0) - 1e-12).all() and (child <= pool.max(axis=0) + 1e-12).all()
    # hard mutation always: the non-elites are fresh tables, unlike any parent
    child = breed(
        pool,
        fitness,
        np.random.default_rng(0),
        Operators(p_crossover=0.0, p_hard=1.0, p_soft=0.0, **kw),
    )
    assert not any(np.array_equal(c, p) for c in child[2:] for p in pool)
    assert child.shape == pool.shape


def test_breed_draws_do_not_depend_on_rates():
    # every draw is taken whatever the rates: the stream is left in the same state
    pool = np.random.default_rng(1).normal(size=(8, 2, 2))
    fitness = np.linspace(0, 1, 8)
    kw = dict(elites=2, p_crossover=0.5, soft_scale=0.1, init_sigma=1.0)
    after = []
    for p_hard, p_soft in ((0.0, 0.0), (0.5, 0.5), (1.0, 0.0)):
        rng = np.random.default_rng(9)
        breed(pool, fitness, rng, Operators(p_hard=p_hard, p_soft=p_soft, **kw))
        after.append(rng.random())
    assert after[0] == after[1] == after[2]


def test_fitness_derivative_eq_26_by_hand():
    fbar = [float(k) for k in range(1, 11)]  # fbar(k) = k, generations 1..10
    # m = 10, L1 = 5, L2 = 9: sum k=5..10 = 45; sum k=1..6 = 21; D = 24 / 10
    assert fitness_derivative(fbar, 10, 5, 9) == pytest.approx(2.4)
    neg = [-x for x in fbar]  # falling fitness, negative values: |fbar(m)| keeps D < 0
    assert fitness_derivative(neg, 10, 5, 9) == pytest.approx(-2.4)
    assert fitness_derivative([1.0] * 10, 10, 5, 9) == 0.0
    with pytest.raises(ValueError):
        fitness_derivative(fbar, 9, 5, 9)
    assert fitness_derivative([0.0] * 10, 10, 5, 9) == 0.0
    assert fitness_derivative([1.0] * 9 + [0.0], 10, 5, 9) == -math.inf


def test_mutation_rate_step_eq_27():
    kw = dict(eta=0.95, theta=0.2, kappa=1.06, gamma=0.01)
    assert mutation_rate_step(0.2, -0.5, **kw) == pytest.approx(0.19)  # degrading
    assert mutation_rate_step(0.2, 0.005, **kw) == pytest.approx(0.212)  # stagnating
    assert mutation_rate_step(0.99, 0.0, **kw) == 1.0  # capped at 1
    assert mutation_rate_step(0.2, 0.1, **kw) == 0.2  # neither


def test_mutation_switches_off_after_generation_34():
    assert mutation_on(34, 34) and not mutation_on(35, 34)


def test_breed_is_the_reference_breeding_to_the_bit():
    """The numba breeding takes the same draws and does the same arithmetic as the plain NumPy
    one (soft mutation's norm included), for any shape, rate and tie."""
    from oracles import breed_reference

    rng = np.random.default_rng(0)
    for trial in range(300):
        pop, states = int(rng.integers(2, 30)), int(rng.integers(1, 9))
        pool = rng.normal(size=(pop, states, 2)) * rng.uniform(0.01, 10)
        fitness = rng.normal(size=pop) if trial % 3 else np.round(rng.normal(size=pop), 1)
        kw = dict(
            elites=int(rng.integers(0, pop)),
            p_crossover=float(rng.random()),
            p_hard=float(rng.choice([0.0, rng.random(), 1.0])),
            p_soft=float(rng.choice([0.0, rng.random(), 1.0])),
            soft_scale=float(rng.choice([0.0, 0.1, 1.0])),
            init_sigma=float(rng.uniform(0.5, 3.0)),
        )
        seed = int(rng.integers(1 << 30))
        fast, slow = np.random.default_rng(seed), np.random.default_rng(seed)
        assert np.array_equal(
            breed(pool, fitness, fast, Operators(**kw)),
            breed_reference(pool, fitness, slow, Operators(**kw)),
        )
        assert fast.random() == slow.random()  # and the stream is left at the same place
