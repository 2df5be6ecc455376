"""Config composition (Hydra) and validation: defaults are the paper's, bad input is one line."""

from __future__ import annotations

import re

import pytest

from coevo.config import ConfigError, compose, conf_dir, config_hash, groups, to_config, to_dict


def test_defaults_are_spec_section_8():
    c = to_config(compose([]))
    assert c.seed == 0 and c.case == "evolve_learn"
    s = c.simulator
    assert (s.side, s.dt, s.z_goal, list(s.z_init), s.v_max, s.dv, s.tau0, s.steps) == (
        1.0,
        0.005,
        3.0,
        [2.0, 3.0],
        5,
        1,
        5.0,
        100,
    )
    st = c.structure
    assert (st.mode, st.search, st.candidates, st.epsilon) == ("learned", "stochastic", 20, 0.0)
    assert (st.alpha0, st.alpha_decay) == (0.1, 0.99)
    assert list(st.order) == ["Stop", "SlowDown", "HurryUp", "DontGoFast", "PushMore"]
    g = c.ga
    assert (g.generations, g.population, g.trials, g.episodes, g.fitness_episodes) == (
        40,
        20,
        100,
        20,
        6,
    )
    assert (g.elites, g.p_crossover, g.p_hard, g.p_soft, g.soft_scale, g.init_sigma) == (
        2,
        0.8,
        0.2,
        0.5,
        0.1,
        1.0,
    )
    assert (g.sampling, g.mutation_off_after) == ("random", 34)
    a = g.adapt
    assert (a.eta, a.theta, a.kappa, a.gamma, a.l1, a.l2) == (0.95, 0.2, 1.06, 0.01, 5, 9)


@pytest.mark.parametrize(
    "case, kind, mode",
    [
        ("evolve_learn", "evolved", "learned"),
        ("evolve_fixed", "evolved", "fixed"),
        ("hand_learn", "hand", "learned"),
        ("hand_fixed", "hand", "fixed"),
    ],
)
def test_cases_pick_behaviours_and_structure(case, kind, mode):
    c = to_config(compose([f"case={case}"]))
    assert (c.case, c.behaviours.kind, c.structure.mode) == (case, kind, mode)


def test_overrides_and_hash():
    d = compose(["seed=3", "ga.generations=10", "structure.search=exact"])
    assert (d["seed"], d["ga"]["generations"], d["structure"]["search"]) == (3, 10, "exact")
    assert isinstance(d["structure"]["search"], str)  # a plain dict: enums as strings
    assert config_hash(d) == config_hash(to_config(d)) == config_hash(to_dict(to_config(d)))
    assert config_hash(compose(["seed=4"])) != config_hash(compose(["seed=3"]))


def test_groups_are_listed():
    g = groups()
    paper = ["evolve_learn", "evolve_fixed", "hand_learn", "hand_fixed"]  # the paper's order
    # then docs/method.md §9's, then §10's
    assert g["case"] == [*paper, "evolve_evolve", "hand_evolve", "learn_fixed", "learn_learn"]
    assert sorted(g["structure"]) == ["evolved", "fixed", "learned"]
    assert sorted(g["behaviours"]) == ["evolved", "hand", "learned"]
    assert {"lifting", "navigation"} <= set(g["simulator"])
    assert not any(o.endswith("_schema") for opts in g.values() for o in opts)
    assert set(g) == {"behaviours", "case", "ga", "simulator", "structure"}
    assert (conf_dir() / "config.yaml").is_file()


@pytest.mark.parametrize(
    "override, message",
    [
        ("case=nope", "unknown option 'nope' for case; choose one of: evolve_evolve, evolve_fixed"),
        ("ga.foo=1", "unknown key 'ga.foo'"),
        ("ga.generations=abc", "ga.generations"),
        ("structure.search=greedy", "structure.search"),
        ("ga.p_hard=1.5", "ga.p_hard=1.5 is out of range: a probability must be in [0, 1]"),
        ("ga.p_crossover=-0.1", "a probability must be in [0, 1]"),
        ("structure.epsilon=2", "structure.epsilon"),
        ("ga.elites=20", "ga.elites=20 is out of range: must be in [0, ga.population=20)"),
        ("ga.fitness_episodes=30", "must be in [1, ga.episodes=20]"),
        ("ga.generations=0", "ga.generations=0 is out of range"),
        ("ga.trials=-5", "ga.trials=-5"),
        ("simulator.steps=0", "simulator.steps"),
        ("simulator.z_init=[3,2]", "simulator.z_init"),
        ("structure.order=[Stop,Stop,HurryUp,DontGoFast,PushMore]", "structure.order"),
        ("ga.adapt.l2=3", "ga.adapt.l2"),
        ("seed=-1", "seed=-1"),
        ("seed=9223372036854775808", "must be in [0, 9223372036854775807] (int64)"),
        ("hydra.run.dir=elsewhere", "hydra settings have no effect; the results folder is --out"),
        ("hydra.job.chdir=True", "hydra settings have no effect"),
        ("hydra.nonexistent=1", "hydra settings have no effect"),
        ("hydra/launcher=basic", "hydra settings have no effect"),
        ("structure.order.0=Stop", "structure.order is not a list here"),
        ("structure.mode=fixed", "case=evolve_learn means"),
        ("behaviours.discount=1", "behaviours.discount=1.0 is out of range: must be in [0, 1)"),
        ("behaviours.rule=sarsa", "behaviours.rule"),
        ("behaviours.tables=fleet", "behaviours.tables"),
    ],
)
def test_bad_input_is_one_clear_line(override, message):
    with pytest.raises(ConfigError) as err:
        compose([override])
    text = str(err.value)
    assert message in text
    assert "\n" not in text


def test_to_config_from_a_plain_dict_checks_keys_and_types():
    d = to_dict(compose(["case=hand_learn", "seed=5"]))
    c = to_config(d)
    assert c.case == "hand_learn" and c.seed == 5 and c.structure.search == "stochastic"
    assert isinstance(c.simulator.side, float) and isinstance(c.ga.trials, int)
    assert to_config({"seed": 2, "ga": {"generations": 3}}).ga.population == 20  # defaults
    for bad, message in [
        ({"ga": {"foo": 1}}, "unknown key 'ga.foo'"),
        ({"ga": {"trials": "many"}}, "ga.trials='many' must be of type int"),
        ({"ga": {"trials": True}}, "ga.trials=True must be of type int"),
        ({"structure": {"search": "greedy"}}, "choose one of: stochastic, exact"),
        ({"ga": 3}, "ga must be a mapping"),
        ({"structure": {"order": "Stop"}}, "structure.order=Stop must be a list"),
        ({"ga": {"elites": 50}}, "ga.elites=50 is out of range"),
        ([1], "the config must be a mapping"),  # not a dict, not a DictConfig either
        ("x", "the config must be a mapping"),
    ]:
        with pytest.raises(ConfigError, match=re.escape(message)):
            to_config(bad)
