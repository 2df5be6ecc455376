"""Tests that bite: every GA and structure setting changes a run's numbers the way it should, each
checked against an expectation worked out independently of the code under test (hand-computed
numbers, scipy's assignment solver, the plain reference lifetime, or a statistical property of a
real small run). docs/mutation.md lists the one-line mutants each test kills.

The runs are small (3 generations, a few dozen trials of 20 steps) and cached per module; the
breeding and the lifetime evaluation are observed through spies that return the real results.
"""

from __future__ import annotations

import copy
import functools
import math
from dataclasses import asdict

import numpy as np
import pytest
import yaml
from conftest import SMALL
from oracles import breed_reference

import coevo.experiment as ex
from coevo import reference, tasks
from coevo.agent.structure import permutations, structure_index
from coevo.config import compose, to_config
from coevo.evolution.pools import Operators, breed, roulette
from coevo.lifetime import Draws, draw_lifetimes, evaluate
from coevo.streams import generation_streams, stream
from coevo.tasks.lifting import LiftingConf
from coevo.tasks.lifting import kernel as lifting_kernel

LIFTING = tasks.get("lifting")
PERMS = permutations(5)
BIG = ("ga.population=10", "ga.trials=20")  # pools large enough for statistics
BREEDINGS = (breed, breed_reference)


# --- real small runs, observed ------------------------------------------------------------------


@functools.cache
def _composed(case: str) -> dict:
    return compose([f"case={case}", *SMALL])


def small_config(case: str, *overrides: str):
    """conftest's small config of ``case`` with ``key=value`` overrides, composed by Hydra once per
    case (composing costs some 0.3 s; the runs themselves some 0.05 s)."""
    data = copy.deepcopy(_composed(case))
    for item in overrides:
        key, value = item.split("=", 1)
        *path, last = key.split(".")
        node = data
        for part in path:
            node = node[part]
        node[last] = yaml.safe_load(value)
    return to_config(data)


@functools.cache
def spied(case: str, *overrides: str):
    """A run of ``case`` with every breeding and every lifetime evaluation recorded."""
    calls: dict[str, list[dict]] = {"breed": [], "evaluate": []}
    real_breed, real_evaluate = ex.breed, ex.evaluate

    def spy_breed(pool, fitness, rng, ops):
        out = real_breed(pool, fitness, rng, ops)
        record = dict(
            pool=np.array(pool), fitness=np.array(fitness), out=np.array(out), **asdict(ops)
        )
        calls["breed"].append(record)
        return out

    def spy_evaluate(task, sim, masks, draws, alpha, **kw):
        life = real_evaluate(task, sim, masks, draws, alpha, **kw)
        calls["evaluate"].append(dict(draws=draws, alpha=np.array(alpha), life=life, **kw))
        return life

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(ex, "breed", spy_breed)
        mp.setattr(ex, "evaluate", spy_evaluate)
        result = ex.run(small_config(case, *overrides))
    return result, calls


def breedings(calls, pools=range(5)):
    """(generation, pool, record) of every breeding; five pools after each generation."""
    return [(i // 5 + 1, i % 5, c) for i, c in enumerate(calls["breed"]) if i % 5 in pools]


def rows_equal(a: np.ndarray, pool: np.ndarray) -> np.ndarray:
    """Which rows of ``pool`` equal table ``a`` exactly."""
    return (pool == a).all(axis=(1, 2))


def is_copy(child, pool) -> bool:
    return bool(rows_equal(child, pool).any())


# --- elitism ------------------------------------------------------------------------------------


def test_the_best_elites_survive_unchanged():
    _, calls = spied("evolve_learn", *BIG)
    assert len(calls["breed"]) == 2 * 5
    for _, _, c in breedings(calls):
        assert c["elites"] == 2
        best = np.sort(c["fitness"])[::-1]
        for j in range(2):  # the j-th row of the next pool is an individual of the j-th fitness
            same = rows_equal(c["out"][j], c["pool"])
            assert same[c["fitness"] == best[j]].any()


@pytest.mark.parametrize("elites", [2, 3])
def test_exactly_elites_parents_survive_when_every_child_is_fresh(elites):
    # p_hard = 1: every child is a fresh table, so only the elites are copies of the old pool
    _, calls = spied("evolve_learn", *BIG, "ga.p_hard=1.0", f"ga.elites={elites}")
    for _, _, c in breedings(calls):
        copies = [is_copy(row, c["pool"]) for row in c["out"]]
        assert copies == [True] * elites + [False] * (10 - elites)


def test_the_bred_pools_are_the_next_generations_pools():
    _, calls = spied("evolve_learn", *BIG)
    first, second = calls["breed"][:5], calls["breed"][5:]
    for a, b in zip(first, second, strict=True):
        assert np.array_equal(a["out"], b["pool"])


# --- crossover ----------------------------------------------------------------------------------


def segment(child, pool, tol=1e-9):
    """Whether ``child`` is ``a * p_i + (1 - a) * p_j`` for two distinct rows and a in [0, 1]."""
    for i in range(len(pool)):
        for j in range(len(pool)):
            d = pool[i] - pool[j]
            if i == j or not d.any():
                continue
            a = float(((child - pool[j]) * d).sum() / (d * d).sum())
            if -tol <= a <= 1 + tol and np.abs(a * pool[i] + (1 - a) * pool[j] - child).max() < tol:
                return True
    return False


def test_without_crossover_or_mutation_every_child_is_a_copy_of_one_parent():
    _, calls = spied("evolve_learn", *BIG, "ga.p_crossover=0", "ga.p_hard=0", "ga.p_soft=0")
    for _, _, c in breedings(calls):
        assert all(is_copy(row, c["pool"]) for row in c["out"])


def test_with_crossover_always_children_mix_two_parents():
    _, calls = spied("evolve_learn", *BIG, "ga.p_crossover=1", "ga.p_hard=0", "ga.p_soft=0")
    mixed = total = 0
    for _, _, c in breedings(calls, pools=(1, 3, 4)):  # the pools of six-state tables
        for row in c["out"][2:]:
            total += 1
            if not is_copy(row, c["pool"]):
                mixed += 1
                assert segment(row, c["pool"])  # eq (19): on the segment between two parents
    assert mixed >= 0.6 * total  # a copy only when both roulettes pick the same parent


# --- mutation -----------------------------------------------------------------------------------


def soft_spread(calls) -> float:
    """The spread of soft mutation relative to the parent's norm, pooled over every child:
    eq (18) makes ``(child - parent) / ||parent||_F`` ~ N(0, soft_scale^2) entry by entry."""
    ratios = []
    for _, _, c in breedings(calls, pools=(1, 3, 4)):
        for row in c["out"][2:]:
            rel = [np.abs(row - p).max() / np.linalg.norm(p) for p in c["pool"]]
            parent = c["pool"][int(np.argmin(rel))]  # the nearest parent: noise is small
            ratios.append(((row - parent) / np.linalg.norm(parent)).ravel())
    return float(np.concatenate(ratios).std())


@pytest.mark.parametrize("scale", [0.02, 0.05])
def test_soft_mutation_spread_is_soft_scale_times_the_norm(scale):
    only_soft = ("ga.p_crossover=0", "ga.p_hard=0", "ga.p_soft=1", f"ga.soft_scale={scale}")
    _, calls = spied("evolve_learn", *BIG, *only_soft)
    assert soft_spread(calls) == pytest.approx(scale, rel=0.2)


@pytest.mark.parametrize("sigma", [0.5, 2.0])
def test_init_sigma_is_the_spread_of_initial_pools_and_of_fresh_tables(sigma):
    _, calls = spied("evolve_learn", *BIG, "ga.p_hard=1.0", f"ga.init_sigma={sigma}")
    initial = np.concatenate([c["pool"].ravel() for _, _, c in breedings(calls)[:5]])
    assert initial.std() == pytest.approx(sigma, rel=0.15)  # Table 5: N(0, init_sigma^2)
    fresh = np.concatenate([c["out"][2:].ravel() for _, _, c in breedings(calls)])
    assert fresh.std() == pytest.approx(sigma, rel=0.15)  # eq (17)
    assert abs(fresh.mean()) < 0.2 * sigma


@pytest.mark.parametrize("fn", BREEDINGS, ids=["numba", "reference"])
def test_a_hard_mutated_child_is_not_also_soft_mutated(fn):
    # p_hard = p_soft = 1 and a huge soft scale: the children must still be plain N(0, 1) tables
    pool = np.random.default_rng(0).normal(size=(400, 6, 2))
    kw = dict(elites=0, p_crossover=0.5, p_hard=1.0, p_soft=1.0, soft_scale=10.0, init_sigma=1.0)
    children = fn(pool, np.zeros(400), np.random.default_rng(1), Operators(**kw))
    assert children.std() == pytest.approx(1.0, rel=0.05)
    # half hard: the other half is soft-mutated, with spread 10 * ||Q|| (about 35 here)
    kw["p_hard"] = 0.5
    children = fn(pool, np.zeros(400), np.random.default_rng(1), Operators(**kw))
    spread = children.reshape(400, -1).std(axis=1)
    small = spread < 3.0
    assert 0.4 < small.mean() < 0.6  # only the fresh ones, about half, stay at scale 1


# --- parent selection ---------------------------------------------------------------------------


def one_hot_pool(n: int) -> np.ndarray:
    """Individual i is the table with a single 1 in state i: a child's nonzero states name its
    parents."""
    pool = np.zeros((n, n, 2))
    pool[np.arange(n), np.arange(n), 0] = 1.0
    return pool


@pytest.mark.parametrize("fn", BREEDINGS, ids=["numba", "reference"])
def test_crossover_takes_two_different_parents(fn):
    n = 40
    kw = dict(elites=0, p_crossover=1.0, p_hard=0.0, p_soft=0.0, soft_scale=0.1, init_sigma=1.0)
    children = fn(one_hot_pool(n), np.zeros(n), np.random.default_rng(2), Operators(**kw))[..., 0]
    parents = (children > 0).sum(axis=1)
    assert np.allclose(children.sum(axis=1), 1.0)  # alpha * p1 + (1 - alpha) * p2
    assert (parents <= 2).all()
    assert (parents == 2).mean() > 0.9  # equal weights: the same parent twice 1 time in 40
    kw["p_crossover"] = 0.0
    children = fn(one_hot_pool(n), np.zeros(n), np.random.default_rng(2), Operators(**kw))[..., 0]
    assert ((children > 0).sum(axis=1) == 1).all() and (children.max(axis=1) == 1.0).all()


@pytest.mark.parametrize("fn", BREEDINGS, ids=["numba", "reference"])
def test_roulette_in_breeding_favours_high_fitness(fn):
    # fitness i / 39 for individual i: weights f - min(f) + 1e-6 are proportional to i
    n, fitness = 40, np.arange(40) / 39.0
    kw = dict(elites=0, p_crossover=0.0, p_hard=0.0, p_soft=0.0, soft_scale=0.1, init_sigma=1.0)
    picks = np.concatenate(
        [
            fn(one_hot_pool(n), fitness, np.random.default_rng(seed), Operators(**kw))[
                ..., 0
            ].argmax(axis=1)
            for seed in range(25)
        ]
    )
    share = np.bincount(picks, minlength=n) / picks.size
    assert share[0] == 0.0  # weight 1e-6 of a total of 20
    assert share[20:].sum() == pytest.approx(sum(range(20, 40)) / sum(range(40)), abs=0.05)
    assert picks.mean() == pytest.approx(sum(i * i for i in range(40)) / sum(range(40)), abs=1.0)


def test_roulette_operator_favours_high_fitness():
    picks = roulette(np.array([-3.0, -1.0, 5.0, 2.0]), np.random.default_rng(4).random(20_000))
    share = np.bincount(picks, minlength=4) / picks.size
    # weights 0, 2, 8, 5 (+1e-6): shares 0, 2/15, 8/15, 5/15
    assert share.tolist() == pytest.approx([0.0, 2 / 15, 8 / 15, 5 / 15], abs=0.01)


# --- fitness sharing ----------------------------------------------------------------------------


def test_each_pool_is_bred_on_the_fitness_of_its_own_members():
    result, calls = spied("evolve_learn", *BIG)
    trials = result.trials
    for m, b, c in breedings(calls):
        gen = trials[trials["generation"] == m]
        joined = gen.groupby(f"ind_{LIFTING.behaviours[b]}")["fitness"].mean()
        expected = np.full(10, joined.min())  # eq (14); absent: the pool's lowest
        expected[joined.index.to_numpy()] = joined.to_numpy()
        assert c["fitness"] == pytest.approx(expected, abs=1e-12)
    # the pools really are different: different members give different fitness
    first = [c["fitness"] for c in calls["breed"][:5]]
    assert not all(np.array_equal(first[0], f) for f in first[1:])


# --- structure learning in a run ----------------------------------------------------------------


def test_stochastic_search_picks_among_candidates_and_first_one_when_values_tie():
    _, calls = spied("evolve_learn", *BIG)
    for c in calls["evaluate"]:
        s, cand = c["life"].structures, c["draws"].candidates
        assert c["epsilon"] == 0.0 and c["exact"] is False
        # episode 0: V is all zero, every candidate ties, the first strict maximum is the first
        assert np.array_equal(s[:, 0], cand[:, 0, :, 0])
        assert (s[..., None] == cand).any(axis=-1).all()  # never a structure not drawn


def test_epsilon_one_always_explores():
    _, calls = spied("evolve_learn", "structure.epsilon=1.0")
    for c in calls["evaluate"]:
        assert np.array_equal(c["life"].structures, c["draws"].eps_pick)


def test_epsilon_explores_at_its_rate():
    _, calls = spied("evolve_learn", *BIG, "structure.epsilon=0.3")
    explored = []
    for c in calls["evaluate"]:
        s, d = c["life"].structures, c["draws"]
        explore = d.eps_u < 0.3
        assert np.array_equal(s[explore], d.eps_pick[explore])
        searched = (s[..., None] == d.candidates).any(axis=-1)
        assert searched[~explore].all()
        explored.append(explore.mean())
    assert np.mean(explored) == pytest.approx(0.3, abs=0.05)


def test_exact_search_breaks_all_ties_by_tie_u_in_episode_0():
    _, calls = spied("evolve_learn", "structure.search=exact")
    for c in calls["evaluate"]:
        assert c["exact"] is True
        tie = c["draws"].tie_u[:, 0]  # all 120 structures tie at V = 0: pick floor(u * 120)
        assert np.array_equal(c["life"].structures[:, 0], np.floor(tie * 120).astype(int))


@pytest.mark.parametrize(
    "overrides, alpha0, decay",
    [((), 0.1, 0.99), (("structure.alpha_decay=0.5", "structure.alpha0=0.2"), 0.2, 0.5)],
)
def test_the_learning_rates_follow_alpha0_and_decay(overrides, alpha0, decay):
    _, calls = spied("evolve_learn", *overrides)
    expected = [alpha0 * decay**e for e in range(4)]  # ga.episodes = 4
    for c in calls["evaluate"]:
        assert c["alpha"].tolist() == pytest.approx(expected, rel=1e-12)


def test_alpha_decay_changes_the_numbers():
    a, _ = spied("hand_learn")
    b, _ = spied("hand_learn", "structure.alpha_decay=0.5", "structure.alpha0=0.2")
    assert not np.array_equal(a.trials["fitness"], b.trials["fitness"])


# --- the kernel's settings, against independent oracles ----------------------------------------


def kernel_draws(trials, episodes, seed=0, candidates=20):
    rng = np.random.default_rng(seed)
    shape = (trials, episodes, 3)
    return Draws(
        world=(rng.uniform(2.0, 3.0, shape),),
        candidates=rng.integers(0, 120, (*shape, candidates)),
        tie_u=rng.random(shape),
        eps_u=rng.random(shape),
        eps_pick=rng.integers(0, 120, shape),
    )


def hand_masks(trials, sim):
    from coevo.agent.behaviours import percept_masks

    activity = np.repeat(LIFTING.hand_activity(sim)[None], trials, axis=0)
    return percept_masks(activity, LIFTING.state_of_percept(sim))


def test_kernel_search_settings_against_scipy_and_a_numpy_argmax():
    from scipy.optimize import linear_sum_assignment

    sim, T = LiftingConf(steps=2), 30
    draws = kernel_draws(T, 1)
    prior = np.random.default_rng(1).normal(size=(T, 3, 5, 5))
    run = functools.partial(evaluate, LIFTING, sim, hand_masks(T, sim), draws, np.array([0.1]))
    exact = run(learn=True, exact=True, prior=prior).structures[:, 0]
    stochastic = run(learn=True, exact=False, prior=prior).structures[:, 0]
    explore = run(learn=True, exact=True, epsilon=0.4, prior=prior).structures[:, 0]
    for t in range(T):
        for i in range(3):
            rows, cols = linear_sum_assignment(prior[t, i], maximize=True)
            assert PERMS[exact[t, i]].tolist() == cols[np.argsort(rows)].tolist()
            cand = draws.candidates[t, 0, i]
            worth = prior[t, i][np.arange(5), PERMS[cand]].sum(axis=1)  # eq (8)
            assert stochastic[t, i] == cand[int(np.argmax(worth))]  # the first maximum
            u = draws.eps_u[t, 0, i]
            assert explore[t, i] == (draws.eps_pick[t, 0, i] if u < 0.4 else exact[t, i])


def test_kernel_learning_rates_decay_every_pair_of_the_structure_by_hand():
    # PushMore (always active) on top: it controls every step, the four layers below never do,
    # so their V decays by (1 - alpha_e) each step from the prior 1; pairs outside T stay 1
    sim, T = LiftingConf(steps=3), 2
    top = structure_index([0, 1, 2, 3, 4], PERMS)  # PushMore > DontGoFast > Stop > ...
    draws = kernel_draws(T, 3)
    draws.eps_pick[:] = top
    alpha = np.array([0.1, 0.05, 0.2])
    life = evaluate(
        LIFTING, sim, hand_masks(T, sim), draws, alpha, learn=True, epsilon=1.0,
        prior=np.ones((T, 3, 5, 5)),
    )  # fmt: skip
    decayed = (0.9 * 0.95 * 0.8) ** 3
    for layer in range(1, 5):
        assert life.values[:, :, layer, layer] == pytest.approx(decayed, rel=1e-12)
    off = ~np.eye(5, dtype=bool)
    assert (life.values[:, :, off] == 1.0).all()


# --- champion and trajectory: values, not shapes ------------------------------------------------


CASES = ("evolve_learn", "evolve_fixed", "hand_learn", "hand_fixed")


@pytest.mark.parametrize("case", CASES)
def test_champion_fitness_is_its_lifetime_replayed_by_the_reference(case):
    """The champion's behaviours, lived again by the plain reference on the final generation's
    draws, earn the champion's recorded fitness, structures and values."""
    cfg = small_config(case)
    result, _ = spied(case)
    c = result.champion
    sim, g = cfg.simulator, cfg.ga
    width = max(LIFTING.states(sim))
    activity = np.zeros((1, 5, width), np.uint8)
    for b, name in enumerate(LIFTING.behaviours):
        q = np.array(c["behaviours"][name]["q"])
        assert c["behaviours"][name]["activity"] == (q[:, 0] >= q[:, 1]).astype(int).tolist()
        activity[0, b, : len(q)] = c["behaviours"][name]["activity"]
    if case.startswith("hand"):
        assert np.array_equal(activity[0], LIFTING.hand_activity(sim))
    rng = generation_streams(cfg.seed, g.generations)
    draws = draw_lifetimes(rng, LIFTING, sim, g.trials, g.episodes, cfg.structure.candidates)
    hand = structure_index(LIFTING.index(cfg.structure.order), PERMS)
    alpha = [0.1 * 0.99**e for e in range(g.episodes)]
    life = reference.evaluate(
        LIFTING, sim, activity, draws.subset([c["trial"]]), alpha,
        learn=case.endswith("learn"), fixed=hand,
    )  # fmt: skip
    fitness = float(np.mean(life.episode_reward[0, -g.fitness_episodes :]))
    assert c["fitness"] == pytest.approx(fitness, abs=1e-12)
    structures = [[LIFTING.behaviours[b] for b in PERMS[p]] for p in life.structures[0, -1]]
    assert c["structures"] == structures
    assert np.allclose(c["values"], life.values[0], atol=1e-12)


@functools.cache
def hand_fixed_100():
    return spied("hand_fixed", "simulator.steps=100")[0]


@pytest.mark.parametrize("case", CASES)
def test_trajectory_is_the_champions_replayed_episode(case):
    cfg = small_config(case)
    result, _ = spied(case)
    c, t = result.champion, result.trajectory
    sim = cfg.simulator
    z = t.pivot(index="step", columns="robot", values="z").to_numpy()
    v = t.pivot(index="step", columns="robot", values="v").to_numpy()
    reward = t.pivot(index="step", columns="robot", values="reward").to_numpy()
    world = lifting_kernel.draw_world(stream(cfg.seed, "replay"), 1, 1, sim)
    assert z[0].tolist() == world[0][0, 0].tolist() == c["replay"]["z0"]
    assert (v[0] == 0).all()
    assert np.allclose(z[1:], z[:-1] + v[1:] * sim.dt, atol=1e-12)  # z(k) = z(k-1) + v(k) dt
    assert (v >= 0).all()  # no action drives v below 0
    gx = (z[:, 1] - z[:, 0]) / sim.side
    gy = (2 * z[:, 2] - z[:, 0] - z[:, 1]) / (sim.side * math.sqrt(3))
    tilt = t.pivot(index="step", columns="robot", values="tilt").to_numpy()
    assert np.allclose(tilt, np.degrees(np.arctan(np.hypot(gx, gy)))[:, None])
    assert reward[1:].mean() == pytest.approx(c["replay"]["episode_reward"], abs=1e-12)
    # and the reference, given the champion's structures, lives the same episode
    names = [LIFTING.index(s) for s in c["structures"]]
    fixed = [structure_index(s, PERMS) for s in names]
    activity = np.zeros((1, 5, max(LIFTING.states(sim))), np.uint8)
    for b, name in enumerate(LIFTING.behaviours):
        row = c["behaviours"][name]["activity"]
        activity[0, b, : len(row)] = row
    shape = (1, 1, 3)
    one = Draws(world, np.zeros((*shape, 1), np.int64), np.zeros(shape), np.ones(shape),
                np.zeros(shape, np.int64))  # fmt: skip
    life = reference.evaluate(LIFTING, sim, activity, one, [0.0], learn=False, fixed=fixed)
    assert life.episode_reward[0, 0] == pytest.approx(c["replay"]["episode_reward"], abs=1e-12)
    layer = t.pivot(index="step", columns="robot", values="layer").to_numpy()
    assert (layer[0] == -1).all() and (layer[1:] >= -1).all() and (layer < 5).all()


def test_hand_design_trajectory_reaches_the_goal_level_and_bounded():
    t = hand_fixed_100().trajectory
    z = t.pivot(index="step", columns="robot", values="z").to_numpy()
    v = t.pivot(index="step", columns="robot", values="v").to_numpy()
    tilt = t.groupby("step")["tilt"].first().to_numpy()
    assert (v <= 5).all()  # DontGoFast caps v at v_max
    assert (z <= 3.0 + 5 * 0.005 + 1e-12).all()  # Stop at the goal: overshoot at most one step
    assert (np.abs(z[-1] - 3.0) < 0.5).all() and (z[-1] >= z[0]).all()
    assert tilt[-1] < 5.0  # level at the end (below tau0)
    assert (np.diff(z, axis=0) >= 0).all()
    assert (t.query("step > 0")["controlling"] != "none").all()  # PushMore always acts


# --- mutmut's survivors in coevo/evolution (docs/mutation.md) ------------------------------------


def test_eq_27_thresholds_are_strict():
    kw = dict(eta=0.95, theta=0.2, kappa=1.06, gamma=0.01)
    from coevo.evolution.schedule import mutation_rate_step

    assert mutation_rate_step(0.2, -0.2, **kw) == 0.2  # D = -theta: not degrading (D < -theta)
    assert mutation_rate_step(0.2, 0.01, **kw) == 0.2  # |D| = gamma: not stagnating (|D| < gamma)
    assert mutation_rate_step(0.2, -0.01, **kw) == 0.2
    assert mutation_rate_step(0.2, -0.2000001, **kw) == pytest.approx(0.19)


def test_eq_26_refuses_early_generations_with_a_message_naming_the_bound():
    from coevo.evolution.schedule import fitness_derivative

    with pytest.raises(ValueError, match=r"^eq \(26\) needs m >= L2 \+ 1 = 10, got m = 9$"):
        fitness_derivative([1.0] * 9, 9, 5, 9)


@pytest.mark.parametrize("fn", BREEDINGS, ids=["numba", "reference"])
def test_breeding_an_integer_pool_gives_real_children(fn):
    # a pool given as integers (a hand-made pool) breeds as reals: eq (19) is not truncated
    kw = dict(elites=0, p_crossover=1.0, p_hard=0.0, p_soft=0.0, soft_scale=0.1, init_sigma=1.0)
    pool = one_hot_pool(40).astype(np.int64)
    fitness = np.arange(40)  # integer fitness too
    children = fn(pool, fitness, np.random.default_rng(2), Operators(**kw))
    real = fn(pool.astype(float), fitness.astype(float), np.random.default_rng(2), Operators(**kw))
    assert children.dtype == np.float64 and np.array_equal(children, real)
    assert ((children > 0) & (children < 1)).any()


# --- mutmut's survivors in coevo/agent ----------------------------------------------------------


def test_activity_tables_batch_and_stack_as_bytes():
    from coevo.agent.behaviours import activity_to_q, stack_activity

    q = activity_to_q(np.array([[1, 0, 1], [0, 0, 1]], np.uint8))  # a batch of two tables
    assert q.shape == (2, 3, 2) and q.dtype == np.float64
    assert q[0].tolist() == [[1.0, 0.0], [0.0, 1.0], [1.0, 0.0]]
    out = stack_activity([np.ones((2, 1), np.uint8), np.zeros((2, 3), np.uint8)])
    assert out.dtype == np.uint8 and out.shape == (2, 2, 3)
    assert out[:, 0].tolist() == [[1, 0, 0], [1, 0, 0]] and not out[:, 1].any()


# --------------------------------------------------------------------------- timings, threads,
# and the draws a run makes (mutmut's survivors in experiment.run)


def test_the_run_counts_its_robot_steps_and_times_its_kernel(monkeypatch):
    """robot_steps = G * T * E * R * S exactly; kernel_seconds adds up every generation's kernel
    call (a clock that ticks 1 per reading: each call is two readings apart)."""
    cfg = small_config("hand_learn")
    ticks = iter(range(10**6, 2 * 10**6))  # a clock far from 0: a sum instead of a difference shows
    monkeypatch.setattr(ex.time, "perf_counter", lambda: float(next(ticks)))
    seen: list[dict] = []
    result = ex.run(cfg, on_generation=seen.append)
    t = result.timings
    g, sim = cfg.ga, cfg.simulator
    per_generation = g.trials * g.episodes * 3 * sim.steps
    assert t["robot_steps"] == g.generations * per_generation
    assert t["kernel_seconds"] == g.generations  # 1 tick per kernel call, summed
    assert 0 < t["kernel_seconds"] < t["seconds"] < 1000
    table = result.generations
    assert ((table["seconds"] > 0) & (table["seconds"] < 1000)).all()
    assert np.array_equal(table["robot_steps_per_s"], per_generation / table["seconds"])
    # every generation's row goes to on_generation, with the number of generations
    assert [r["generation"] for r in seen] == list(range(1, g.generations + 1))
    assert all(r["generations"] == g.generations for r in seen)
    assert [r["fitness_mean"] for r in seen] == table["fitness_mean"].tolist()


def test_the_run_uses_the_threads_it_is_given():
    import numba

    before = numba.get_num_threads()
    try:
        ex.run(small_config("hand_fixed"), threads=1)
        assert numba.get_num_threads() == 1
    finally:
        numba.set_num_threads(before)


@pytest.mark.parametrize(
    ("case", "overrides", "empty"),
    [
        ("hand_fixed", (), {"candidates", "tie_u", "eps_u", "eps_pick"}),  # nothing is learned
        ("hand_learn", (), {"tie_u", "eps_u", "eps_pick"}),  # stochastic, epsilon 0
        ("hand_learn", ("structure.search=exact",), {"candidates", "eps_u", "eps_pick"}),
        ("hand_learn", ("structure.epsilon=0.2",), {"tie_u"}),
    ],
)
def test_a_run_draws_only_what_its_lifetimes_use(case, overrides, empty):
    """The draws a lifetime cannot use are not drawn (zeros, or no candidates, in their place)."""
    _, calls = spied(case, *overrides)
    draws = calls["evaluate"][0]["draws"]
    names = ("candidates", "tie_u", "eps_u", "eps_pick")
    skipped = {k for k in names if not getattr(draws, k).any()}
    assert skipped == empty
