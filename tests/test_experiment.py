"""One run end to end (without the CLI): wiring of Table 1, determinism, common random numbers."""

from __future__ import annotations

import os

import numpy as np
import pandas as pd
import pytest
from conftest import small_config

from coevo.experiment import run

TIMING = ["seconds", "robot_steps_per_s"]


def tables(result):
    return result.generations.drop(columns=TIMING), result.trials, result.trajectory


@pytest.fixture(scope="module")
def runs():
    return {
        case: run(small_config(case))
        for case in ("evolve_learn", "evolve_fixed", "hand_learn", "hand_fixed")
    }


def test_same_config_and_seed_give_identical_tables(runs):
    again = run(small_config("evolve_learn"))
    for a, b in zip(tables(runs["evolve_learn"]), tables(again), strict=True):
        pd.testing.assert_frame_equal(a, b)
    assert again.champion == runs["evolve_learn"].champion


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="one core: numba has one thread")
def test_threads_do_not_change_numbers():
    one = run(small_config("hand_learn"), threads=1)
    two = run(small_config("hand_learn"), threads=2)
    for a, b in zip(tables(one), tables(two), strict=True):
        pd.testing.assert_frame_equal(a, b)


def test_another_seed_gives_other_numbers(runs):
    other = run(small_config("evolve_learn", "seed=1"))
    assert not other.trials["fitness"].equals(runs["evolve_learn"].trials["fitness"])


def test_fitness_wiring_eq_13(runs):
    r = runs["evolve_learn"]
    window = 2  # ga.fitness_episodes in the small config
    per_trial = r.trials["episode_reward"].map(lambda ep: float(np.mean(ep[-window:])))
    assert np.allclose(per_trial, r.trials["fitness"])
    means = r.trials.groupby("generation")["fitness"].mean().to_numpy()
    assert np.allclose(means, r.generations["fitness_mean"])
    best = r.trials.groupby("generation")["fitness"].max().to_numpy()
    assert np.allclose(best, r.generations["fitness_best"])


def test_common_random_numbers_across_cases(runs, monkeypatch):
    """With one seed, every case sees the same initial heights and search draws in every
    generation, and the two evolving cases start from the same pools and trial draws."""
    import coevo.experiment as ex

    seen: dict[str, list] = {}
    real = ex.evaluate

    def spy(task, sim, masks, draws, *args, **kw):
        seen.setdefault(case, []).append((masks.copy(), draws))
        return real(task, sim, masks, draws, *args, **kw)

    monkeypatch.setattr(ex, "evaluate", spy)
    for case in ("evolve_learn", "evolve_fixed", "hand_learn", "hand_fixed"):
        run(small_config(case))
    for case in ("evolve_fixed", "hand_learn", "hand_fixed"):
        for (_, mine), (_, ref) in zip(seen[case], seen["evolve_learn"], strict=True):
            assert np.array_equal(mine.world[0], ref.world[0])
            if case == "hand_learn":  # the search draws of every learning case
                assert np.array_equal(mine.candidates, ref.candidates)
            else:  # a fixed structure searches nothing: its search draws are skipped
                assert mine.candidates.size == 0 and ref.candidates.size > 0
    first = [seen[c][0][0] for c in ("evolve_learn", "evolve_fixed")]
    assert np.array_equal(*first)  # same initial pools, same draws: the same behaviour sets
    assert not np.array_equal(seen["evolve_learn"][0][0], seen["hand_learn"][0][0])
    z0 = {c: r.trajectory.query("step == 0")["z"].to_numpy() for c, r in runs.items()}
    assert all(np.array_equal(z0["hand_fixed"], z) for z in z0.values())


def test_hand_cases_do_not_evolve(runs):
    for case in ("hand_learn", "hand_fixed"):
        r = runs[case]
        assert r.generations[["p_hard", "p_soft"]].isna().all().all()
        assert (r.trials.filter(like="ind_") == -1).all().all()
    hand = "Stop>SlowDown>HurryUp>DontGoFast>PushMore"
    fixed = runs["hand_fixed"].trials
    assert (fixed[["structure_r0", "structure_r1", "structure_r2"]] == hand).all().all()
    assert (runs["evolve_fixed"].generations["structure_mode"] == hand).all()
    assert (runs["hand_fixed"].generations["structure_share"] == 1.0).all()


def test_mutation_rates_adapt_then_switch_off(monkeypatch):
    import coevo.experiment as ex

    bred: list[tuple[float, float]] = []
    real = ex.breed

    def spy(pool, fitness, rng, ops):
        bred.append((ops.p_hard, ops.p_soft))
        return real(pool, fitness, rng, ops)

    monkeypatch.setattr(ex, "breed", spy)
    cfg = small_config(
        "evolve_learn",
        "ga.generations=8",
        "ga.adapt.l1=1",
        "ga.adapt.l2=2",
        "ga.mutation_off_after=6",
        "ga.adapt.theta=0.0",
        "ga.adapt.gamma=0.5",
    )
    g = run(cfg).generations
    f = [None, *g["fitness_mean"]]  # f[k]: mean trial fitness of generation k
    p, expected = 0.2, [0.2]
    for m in range(1, 8):  # the rate that bred generation m + 1, worked out by hand
        if m >= 3:
            # eq (26), L1 = 1, L2 = 2: (f(m-1) + f(m) - (f(m-2) + f(m-1) + f(m))) / |f(m)|
            d = -f[m - 2] / abs(f[m])
            # eq (27), theta = 0, gamma = 0.5: degrading (D < 0) or stagnating (|D| < 0.5)
            if d < 0:
                p = 0.95 * p
            elif abs(d) < 0.5:
                p = min(1.0, 1.06 * p)
        expected.append(p if m + 1 <= 6 else 0.0)
    assert g["p_hard"].tolist() == pytest.approx(expected)
    assert g["p_hard"].iloc[5] != 0.2  # it did adapt
    assert g["p_soft"].tolist() == pytest.approx([x * 0.5 / 0.2 for x in expected])
    # what breeding really used: five pools after each of generations 1..7, and never mutation
    # for the populations of generations 7 and 8
    assert len(bred) == 5 * 7
    used = [bred[5 * (m - 1)] for m in range(1, 8)]
    assert [h for h, _ in used] == pytest.approx(expected[1:])
    assert all(b == (0.0, 0.0) for b in bred[5 * 5 :])
    assert all(h > 0 and s > 0 for h, s in bred[: 5 * 5])
    assert all(b == bred[5 * (i // 5)] for i, b in enumerate(bred))  # all pools alike


def test_champion_is_the_best_final_trial(runs):
    for case, r in runs.items():
        last = r.trials.query(f"generation == {r.generations['generation'].max()}")
        best = last.loc[last["fitness"].idxmax()]
        c = r.champion
        assert c["fitness"] == pytest.approx(best["fitness"]) and c["trial"] == best["trial"]
        assert [">".join(s) for s in c["structures"]] == [best[f"structure_r{i}"] for i in range(3)]
        assert np.array(c["values"]).shape == (3, 5, 5)
        assert set(c["behaviours"]) == {"PushMore", "DontGoFast", "Stop", "HurryUp", "SlowDown"}
        if case.startswith("evolve"):
            assert c["behaviours"]["Stop"]["individual"] == best["ind_Stop"]


def test_trajectory_records_one_episode(runs):
    t = runs["evolve_learn"].trajectory
    steps = 20  # simulator.steps in the small config
    assert len(t) == (steps + 1) * 3
    assert list(t.columns[:2]) == ["step", "robot"]  # the identity is the writer's to add
    assert (t.query("step == 0")["controlling"] == "none").all()
    names = {"PushMore", "DontGoFast", "Stop", "HurryUp", "SlowDown", "none"}
    assert set(t["controlling"]) <= names
    tilt = t.groupby("step")["tilt"].nunique()
    assert (tilt == 1).all()  # one tilt per step, repeated for the three robots
