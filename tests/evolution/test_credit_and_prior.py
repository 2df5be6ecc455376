"""Beyond the paper: per-behaviour credit (``ga.credit``) and inherited structure priors
(``structure.prior``). Formulas against hand-computed values, and the wiring of every option into
the generation loop (each test fails when the option is ignored)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import yaml
from conftest import small_config
from typer.testing import CliRunner

from coevo.agent.structure import permutations
from coevo.cli import app
from coevo.config import ConfigError, compose
from coevo.evolution.fitness import lifetime_credit, optimistic_fitness, share_fitness
from coevo.evolution.prior import inherited_prior, inject_candidate, prior_structure
from coevo.experiment import run
from coevo.streams import generation_streams

TIMING = ["seconds", "robot_steps_per_s"]


# --- formulas ------------------------------------------------------------------------------------


def test_lifetime_credit_by_hand():
    fit = np.array([1.0, -0.5])
    credit_sum = np.array([[2.0, 0.0, -3.0], [0.6, 5.0, 0.0]])
    credit_steps = np.array([[4, 0, 2], [3, 10, 0]])
    got = lifetime_credit(fit, credit_sum, credit_steps, 0.25)
    # own means: [0.5, -, -1.5], [0.2, 0.5, -]; never controlled: the trial's fitness
    want = np.array(
        [
            [0.75 * 1.0 + 0.25 * 0.5, 1.0, 0.75 * 1.0 + 0.25 * -1.5],
            [0.75 * -0.5 + 0.25 * 0.2, 0.75 * -0.5 + 0.25 * 0.5, -0.5],
        ]
    )
    assert np.allclose(got, want)
    assert np.array_equal(
        lifetime_credit(fit, credit_sum, credit_steps, 0.0), np.repeat(fit[:, None], 3, axis=1)
    )  # weight 0 is eq (14) exactly
    assert np.allclose(lifetime_credit(fit, credit_sum, credit_steps, 1.0)[0], [0.5, 1.0, -1.5])


def test_optimistic_fitness_is_the_best_trial_joined():
    members = np.array([0, 0, 1, 2, 0])
    fit = np.array([0.1, 0.5, 0.3, -0.2, -1.0])
    got = optimistic_fitness(members, fit, 5)
    assert got.tolist() == [0.5, 0.3, -0.2, -0.2, -0.2]  # 3 and 4 joined none: the lowest
    assert share_fitness(members, fit, 5)[0] == pytest.approx((0.1 + 0.5 - 1.0) / 3)


def test_inherited_prior_is_the_mean_of_the_best_tenth():
    T, R, n = 20, 3, 2
    values = np.zeros((T, R, n, n))
    for t in range(T):
        values[t] = t  # every entry of trial t's tables is t ...
    values[7, 1] = [[100.0, 0.0], [0.0, 100.0]]  # ... but robot 1 of trial 7
    fitness = np.linspace(0, 1, T)
    fitness[7] = 5.0  # trials 7 and 19 are the best two (ceil(0.1 * 20) = 2)
    got = inherited_prior(values, fitness)
    robots_7 = np.array([[7, 7], [7, 7]]) * 2 + np.array([[100, 0], [0, 100]])
    want = (robots_7 + 3 * 19) / (2 * R)
    assert np.allclose(got, want)
    assert np.allclose(inherited_prior(values[:3], fitness[:3]), 2.0)  # at least one trial


def test_prior_structure_and_candidate_injection():
    perms = permutations(3)
    table = np.array([[0.0, 0.0, 1.0], [2.0, 0.0, 0.0], [0.0, 3.0, 0.0]])
    p = prior_structure(table, perms)
    assert perms[p].tolist() == [2, 0, 1]  # the linear assignment optimum
    assert perms[prior_structure(np.zeros((3, 3)), perms)].tolist() == [0, 1, 2]  # first on a tie
    cand = np.arange(2 * 3 * 2 * 4).reshape(2, 3, 2, 4) % 6
    rest = cand[..., 1:].copy()
    inject_candidate(cand, 5)
    assert (cand[..., 0] == 5).all() and np.array_equal(cand[..., 1:], rest)


def test_new_keys_have_the_papers_defaults_and_are_checked():
    cfg = small_config()
    assert (cfg.ga.credit, cfg.ga.credit_weight) == ("shared", 0.5)
    assert (cfg.structure.prior, cfg.structure.prior_weight) == ("none", 1.0)
    for bad, message in [
        ("ga.credit=mean", "ga.credit"),
        ("ga.credit_weight=1.5", "ga.credit_weight=1.5 is out of range"),
        ("ga.credit_weight=-0.1", "ga.credit_weight=-0.1 is out of range"),
        ("structure.prior=parents", "structure.prior"),
        ("structure.prior_weight=-1", "structure.prior_weight=-1.0 is out of range"),
    ]:
        with pytest.raises(ConfigError, match=message) as err:
            compose([bad])
        assert "\n" not in str(err.value)


# --- wiring --------------------------------------------------------------------------------------


@pytest.fixture
def spies(monkeypatch):
    """Every kernel call (its keyword arguments, its draws and its result) and every pool's
    individual fitness handed to breeding, in order."""
    import coevo.experiment as ex

    seen = {"evaluate": [], "breed": []}
    real_evaluate, real_breed = ex.evaluate, ex.breed

    def evaluate(task, sim, masks, draws, alpha, **kw):
        life = real_evaluate(task, sim, masks, draws, alpha, **kw)
        seen["evaluate"].append({"kw": kw, "draws": draws, "life": life})
        return life

    def breed(pool, fitness, rng, ops):
        seen["breed"].append(np.array(fitness))
        return real_breed(pool, fitness, rng, ops)

    monkeypatch.setattr(ex, "evaluate", evaluate)
    monkeypatch.setattr(ex, "breed", breed)
    return seen


def members_of(result, generation: int) -> np.ndarray:
    trials = result.trials.query(f"generation == {generation}")
    return trials.filter(like="ind_").to_numpy()


def test_the_default_path_tallies_nothing_and_inherits_nothing(spies):
    run(small_config("evolve_learn"))
    for call in spies["evaluate"]:
        assert call["kw"]["prior"] is None and call["kw"]["credit_window"] is None


@pytest.mark.parametrize("weight", [0.5, 1.0])
def test_lifetime_credit_is_what_breeding_sees(spies, weight):
    cfg = small_config("evolve_learn", "ga.credit=lifetime", f"ga.credit_weight={weight}")
    result = run(cfg)
    g = cfg.ga
    for m in range(1, g.generations):  # no breeding after the last generation
        call = spies["evaluate"][m - 1]
        assert call["kw"]["credit_window"] == g.fitness_episodes
        life = call["life"]
        fitness = result.trials.query(f"generation == {m}")["fitness"].to_numpy()
        per = lifetime_credit(fitness, life.credit_sum, life.credit_steps, weight)
        members = members_of(result, m)
        for b in range(5):
            got = spies["breed"][5 * (m - 1) + b]
            assert np.allclose(got, share_fitness(members[:, b], per[:, b], g.population))
        shared = [share_fitness(members[:, b], fitness, g.population) for b in range(5)]
        assert not all(
            np.allclose(spies["breed"][5 * (m - 1) + b], shared[b]) for b in range(5)
        )  # it is not eq (14)


def test_optimistic_credit_is_what_breeding_sees(spies):
    cfg = small_config("evolve_fixed", "ga.credit=optimistic")
    result = run(cfg)
    for m in range(1, cfg.ga.generations):
        fitness = result.trials.query(f"generation == {m}")["fitness"].to_numpy()
        members = members_of(result, m)
        for b in range(5):
            got = spies["breed"][5 * (m - 1) + b]
            assert np.array_equal(got, optimistic_fitness(members[:, b], fitness, 4))
        assert spies["evaluate"][m - 1]["kw"]["credit_window"] is None


@pytest.mark.parametrize("search", ["stochastic", "exact"])
@pytest.mark.parametrize("case", ["evolve_learn", "hand_learn"])
def test_newborns_start_from_the_inherited_prior(spies, search, case):
    cfg = small_config(
        case,
        "structure.prior=inherited",
        "structure.prior_weight=0.5",
        f"structure.search={search}",
    )
    result = run(cfg)
    perms = permutations(5)
    calls = spies["evaluate"]
    assert calls[0]["kw"]["prior"] is None  # generation 1: zeros, as in the paper
    for m in range(2, cfg.ga.generations + 1):
        before = calls[m - 2]
        fitness = result.trials.query(f"generation == {m - 1}")["fitness"].to_numpy()
        table = inherited_prior(before["life"].values, fitness)
        prior = calls[m - 1]["kw"]["prior"]
        assert prior.shape == (8, 3, 5, 5)
        assert np.allclose(prior, 0.5 * table) and np.abs(table).sum() > 0
        fresh = generation_streams(cfg.seed, m)["search"].integers(0, 120, (8, 4, 3, 20))
        cand = calls[m - 1]["draws"].candidates
        if search == "stochastic":
            assert (cand[..., 0] == prior_structure(table, perms)).all()
            assert np.array_equal(cand[..., 1:], fresh[..., 1:])
        else:  # the exact search tries every structure: no candidates are drawn
            assert cand.size == 0
        # the robots' first structures are the prior's best (the exact search breaks its ties)
        first = calls[m - 1]["life"].structures[:, 0, :]
        values = table[np.arange(5), perms].sum(axis=1)
        assert np.allclose(values[first], values.max())
        if search == "stochastic":
            assert (first == prior_structure(table, perms)).all()


def test_the_prior_changes_the_numbers_and_is_reproducible():
    base = run(small_config("hand_learn"))
    prior = run(small_config("hand_learn", "structure.prior=inherited"))
    again = run(small_config("hand_learn", "structure.prior=inherited"), threads=1)
    g1 = "generation == 1"
    pd.testing.assert_frame_equal(base.trials.query(g1), prior.trials.query(g1))
    assert not base.trials["fitness"].equals(prior.trials["fitness"])
    pd.testing.assert_frame_equal(
        prior.generations.drop(columns=TIMING), again.generations.drop(columns=TIMING)
    )
    pd.testing.assert_frame_equal(prior.trials, again.trials)


def test_options_are_ignored_where_they_cannot_act(spies):
    """A prior in a fixed case, a credit in a hand case: the same numbers as without."""
    pairs = [
        ("evolve_fixed", "structure.prior=inherited"),
        ("hand_fixed", "structure.prior=inherited"),
        ("hand_learn", "ga.credit=lifetime"),
        ("hand_fixed", "ga.credit=optimistic"),
    ]
    for case, option in pairs:
        a, b = run(small_config(case)), run(small_config(case, option))
        pd.testing.assert_frame_equal(a.trials, b.trials)
    assert all(c["kw"]["prior"] is None for c in spies["evaluate"])
    assert all(c["kw"]["credit_window"] is None for c in spies["evaluate"])


@pytest.mark.parametrize(
    "options",
    [
        ["ga.credit=lifetime", "ga.credit_weight=0.3"],
        ["ga.credit=optimistic"],
        ["structure.prior=inherited", "structure.search=exact"],
        ["structure.prior=inherited", "ga.credit=lifetime"],
    ],
)
def test_the_options_run_from_the_command_line(tmp_path, small_overrides, options):
    r = CliRunner().invoke(
        app, ["run", "case=evolve_learn", *small_overrides, *options, "--out", str(tmp_path), "-q"]
    )
    assert r.exit_code == 0, r.output
    (folder,) = tmp_path.glob("evolve_learn/*/seed=0")
    config = yaml.safe_load((folder / "config.yaml").read_text())
    for option in options:
        key, value = option.split("=")
        group, name = key.split(".")
        assert str(config[group][name]) == value
    assert (folder / "manifest.json").exists()


def test_bad_option_values_are_one_line_exit_2(tmp_path):
    for bad in ("ga.credit=mean", "structure.prior_weight=-2", "ga.credit_weight=7"):
        r = CliRunner().invoke(app, ["run", bad, "--out", str(tmp_path)])
        assert r.exit_code == 2 and "Traceback" not in r.output
        assert len(r.stderr.strip().splitlines()) == 1
    assert not tmp_path.exists() or not any(tmp_path.iterdir())
