"""The effective config (coevo.config.effective): folding is proven, not assumed. Every key folded
in a case is changed there and the run is made *without* folding: its tables equal the default
run's.
And every such key does change the numbers where it is not folded, so the proof is not vacuous."""

from __future__ import annotations

import copy
import json

import pandas as pd
import pytest
from conftest import SMALL

from coevo.config import compose, to_config, to_dict
from coevo.config.effective import fold, ignored
from coevo.experiment import run

# Six generations and a short adaptation window, so that the rate adaptation (eqs 26, 27) and the
# switch-off of mutation would act if they mattered.
BASE = [*SMALL, "ga.generations=6", "ga.adapt.l1=1", "ga.adapt.l2=3", "ga.mutation_off_after=5"]
ALTERNATIVE = {  # a value for every foldable key that differs from BASE's
    "ga.method": "joint",
    "ga.population": 6,
    "ga.elites": 0,
    "ga.p_crossover": 0.1,
    "ga.p_hard": 0.9,
    "ga.p_soft": 0.0,
    "ga.soft_scale": 1.0,
    "ga.init_sigma": 3.0,
    "ga.sampling": "balanced",
    "ga.mutation_off_after": 1,
    "ga.adapt.eta": 0.5,
    "ga.adapt.theta": 3.5,
    "ga.adapt.kappa": 2.0,
    "ga.adapt.gamma": 5.0,
    "ga.adapt.l1": 2,
    "ga.adapt.l2": 2,
    "structure.search": "exact",
    "structure.candidates": 3,
    "structure.epsilon": 0.5,
    "structure.alpha0": 0.9,
    "structure.alpha_decay": 0.5,
    "structure.order": "[PushMore,Stop,SlowDown,HurryUp,DontGoFast]",
    "ga.credit": "lifetime",
    "ga.credit_weight": 0.25,
    "structure.prior": "inherited",
    "structure.prior_weight": 0.5,
    "behaviours.alpha": 0.5,
    "behaviours.epsilon": 0.0,
    "behaviours.epsilon_decay": 0.5,
    "ga.incumbent": "best_trial",
    "behaviours.rule": "q_learning",
    "behaviours.discount": 0.5,
    "behaviours.tables": "team",
}
SETTINGS = [  # (case, extra overrides): every rule of coevo.config.effective.ignored is met once
    ("hand_fixed", []),
    ("hand_learn", []),
    ("evolve_fixed", []),
    ("evolve_learn", []),
    ("evolve_learn", ["structure.search=exact"]),
    ("evolve_learn", ["structure.epsilon=1.0"]),
    ("evolve_fixed", ["ga.mutation_off_after=0"]),
    # the options beyond the paper, where only the case folds their weight
    ("hand_learn", ["ga.credit=lifetime"]),
    ("evolve_fixed", ["structure.prior=inherited"]),
    # the alternatives of ga.method (docs/method.md §8)
    ("evolve_learn", ["ga.method=random"]),
    ("evolve_fixed", ["ga.method=joint"]),
    # an evolved structure (docs/method.md §9): nothing is learned; with the hand behaviours only
    # the structure pool's keys count
    ("evolve_evolve", []),
    ("hand_evolve", []),
    ("hand_evolve", ["ga.mutation_off_after=0"]),
    ("evolve_evolve", ["ga.method=random"]),
    # learned behaviours (docs/method.md §10): nothing evolves, the robots keep their own tables
    ("learn_fixed", []),
    ("learn_learn", []),
    ("learn_fixed", ["behaviours.epsilon=0.0"]),
    ("learn_learn", ["behaviours.rule=q_learning"]),  # where behaviours.discount counts
]
TIMING = ["seconds", "robot_steps_per_s"]
# Where a rate-adaptation key acts at all (eq 27 takes a branch only past its thresholds): gamma
# large makes the stagnation branch the fallback, so eta, theta, kappa, l1 and l2 each pick a
# branch. (Found by running; each adaptation key then changes the numbers here.)
WHERE_IT_COUNTS = {
    "ga.adapt.eta": ["ga.adapt.gamma=100"],
    "ga.adapt.theta": ["ga.adapt.gamma=100"],
    "ga.adapt.gamma": ["ga.adapt.theta=10.0"],
    "ga.adapt.kappa": ["simulator=navigation", "ga.adapt.gamma=100"],
    "ga.adapt.l1": ["ga.adapt.gamma=100", "ga.adapt.theta=1.0"],
    "ga.adapt.l2": ["ga.adapt.gamma=100"],
    "structure.alpha_decay": ["structure.search=exact"],
    "ga.credit_weight": ["ga.credit=lifetime"],
    "structure.prior_weight": ["structure.prior=inherited"],
    "ga.incumbent": ["ga.assess=3"],
    "behaviours.discount": ["behaviours.rule=q_learning"],
}


def overrides(case, extra):
    return [f"case={case}", *BASE, *extra]


def tables(result):
    return result.generations.drop(columns=TIMING), result.trials, result.trajectory


def assert_same(a, b):
    for x, y in zip(tables(a), tables(b), strict=True):
        pd.testing.assert_frame_equal(x, y)
    assert a.champion == b.champion


def differs(a, b) -> bool:
    """Some table or the champion differs. (ga.init_sigma changes no fitness: greedy choice,
    crossover and norm-scaled soft mutation are blind to the scale of the Q-tables; it shows only
    in the champion's Q values.)"""
    same = all(x.equals(y) for x, y in zip(tables(a), tables(b), strict=True))
    return not same or a.champion != b.champion


@pytest.fixture(scope="module")
def base_runs():
    return {(c, tuple(e)): run(to_config(compose(overrides(c, e)))) for c, e in SETTINGS}


def _alt(key):
    return f"{key}={ALTERNATIVE[key]}"


@pytest.mark.parametrize("case, extra", SETTINGS, ids=lambda v: v if isinstance(v, str) else "")
def test_folded_keys_cannot_change_the_numbers(base_runs, case, extra):
    config = to_dict(compose(overrides(case, extra)))
    keys = ignored(config)
    assert keys, "every setting folds something"
    base = base_runs[(case, tuple(extra))]
    for key in keys:
        if key in " ".join(extra):
            continue  # the setting itself
        changed = to_config(compose([*overrides(case, extra), _alt(key)]))  # no folding here
        assert_same(run(changed), base)


@pytest.mark.parametrize("key", sorted(ALTERNATIVE))
def test_each_foldable_key_changes_the_numbers_where_it_counts(base_runs, key):
    case = {"structure.order": "evolve_fixed"}.get(key, "evolve_learn")
    if key.startswith("behaviours."):
        case = "learn_learn"
    extra = WHERE_IT_COUNTS.get(key, [])
    base = base_runs.get((case, tuple(extra))) or run(to_config(compose(overrides(case, extra))))
    assert key not in ignored(to_dict(compose(overrides(case, extra))))
    changed = run(to_config(compose([*overrides(case, extra), _alt(key)])))
    assert differs(changed, base), f"{key} changes nothing in {case}"


def test_fold_sets_ignored_keys_to_the_case_defaults_with_a_note():
    reference = to_dict(compose(["case=hand_fixed"]))
    config = to_dict(compose(["case=hand_fixed", "ga.p_hard=0.5", "structure.candidates=5"]))
    folded, notes = fold(config, reference)
    assert folded == reference
    assert notes == [
        "ga.p_hard=0.5 is ignored: case hand_fixed runs the hand-designed behaviours: nothing "
        "evolves",
        "structure.candidates=5 is ignored: case hand_fixed has a fixed structure: nothing is "
        "learned",
    ]
    kept = to_dict(compose(["case=hand_fixed", "ga.trials=50"]))
    assert fold(kept, reference) == (kept, [])  # a key that counts stays


def test_a_sweep_runs_each_effective_run_once(tmp_path):
    from coevo.sweeps import plan

    jobs = plan(
        ["case=hand_learn,hand_fixed", "seed=0", "structure.candidates=5,20,80", *SMALL], tmp_path
    )
    assert sum(j.planned for j in jobs) == 6 and len(jobs) == 4  # hand_fixed: 3 -> 1
    (fixed,) = (j for j in jobs if j.config["case"] == "hand_fixed")
    assert fixed.planned == 3 and fixed.config["structure"]["candidates"] == 20
    assert any("structure.candidates=80 is ignored" in n for n in fixed.notes)


def test_methods_fold_what_they_ignore():
    """Random search keeps only the initial distribution of the co-evolution keys; the one pool
    of sets has no per-behaviour credit; the hand behaviours have no method."""
    from coevo.config.effective import EVOLUTION_KEYS

    random = ignored(to_dict(compose(["ga.method=random"])))
    assert set(EVOLUTION_KEYS) - set(random) == {"ga.method", "ga.init_sigma"}
    joint = ignored(to_dict(compose(["ga.method=joint"])))
    assert {"ga.credit", "ga.credit_weight"} <= set(joint) and "ga.p_hard" not in joint
    assert "ga.credit" not in ignored(to_dict(compose([])))
    reference = to_dict(compose(["case=hand_learn"]))
    folded, notes = fold(to_dict(compose(["case=hand_learn", "ga.method=random"])), reference)
    assert folded == reference and notes == [
        "ga.method=random is ignored: case hand_learn runs the hand-designed behaviours: nothing "
        "evolves"
    ]


@pytest.mark.parametrize("key", ["ga.population", "ga.elites", "ga.p_crossover", "ga.p_hard",
                                 "ga.sampling", "ga.mutation_off_after"])  # fmt: skip
def test_the_structure_pools_keys_count_with_the_hand_behaviours(base_runs, key):
    """hand_evolve breeds its structure pool with these keys (docs/method.md §9): not folded, and
    each changes the numbers."""
    from coevo.config.effective import STRUCTURE_POOL_KEYS

    assert key in STRUCTURE_POOL_KEYS
    assert key not in ignored(to_dict(compose(overrides("hand_evolve", []))))
    extra = ["ga.p_hard=0.9"] if key == "ga.mutation_off_after" else []
    base = run(to_config(compose(overrides("hand_evolve", extra))))
    changed = run(to_config(compose([*overrides("hand_evolve", extra), _alt(key)])))
    assert differs(changed, base), f"{key} changes nothing in hand_evolve"


def test_an_evolved_structure_folds_the_learning_keys_and_the_order():
    config = to_dict(compose(["case=hand_evolve", "structure.candidates=5", "ga.p_soft=0.1"]))
    folded, notes = fold(config, to_dict(compose(["case=hand_evolve"])))
    assert folded == to_dict(compose(["case=hand_evolve"]))
    assert notes == [
        "ga.p_soft=0.1 is ignored: case hand_evolve runs the hand-designed behaviours: nothing "
        "evolves",
        "structure.candidates=5 is ignored: case hand_evolve evolves its structure: nothing is "
        "learned",
    ]
    keys = ignored(to_dict(compose(["case=evolve_evolve"])))
    assert "structure.order" in keys and "structure.search" in keys and "ga.p_soft" not in keys


# Run folders and config hashes made by the code before ga.incumbent existed (commit ccc4059).
TINY = ["ga.generations=2", "ga.trials=6", "ga.population=4", "ga.episodes=3",
        "ga.fitness_episodes=2", "simulator.steps=15"]  # fmt: skip
BEFORE = {  # extra overrides: (the variant segment beyond TINY's keys, the config hash)
    (): ("", "fe7d54a3b83b0d84"),
    ("ga.assess=2",): ("ga.assess=2,", "8c8517812e37d0c5"),
    ("case=learn_learn", "ga.assess=2"): ("ga.assess=2,", "00d3640d932775a0"),
}


@pytest.mark.parametrize("extra", sorted(BEFORE), ids=lambda e: ",".join(e) or "defaults")
def test_todays_configs_keep_their_folder_and_hash(tmp_path, extra):
    """ga.incumbent at its default (or folded, with ga.assess=0) leaves a run's identity as it
    was: the same folder, the same config hash, also from a config.yaml written before the key."""
    from coevo.config import config_hash
    from coevo.job import make_job
    from coevo.results import layout

    segment, before = BEFORE[extra]
    case = next((e.split("=")[1] for e in extra if e.startswith("case=")), "evolve_learn")
    keys = "ga.episodes=3,ga.fitness_episodes=2,ga.generations=2,"
    keys += "" if case.startswith("learn") else "ga.population=4,"  # folded there
    folder = tmp_path / case / f"{segment}{keys}ga.trials=6,simulator.steps=15" / "seed=0"
    job = make_job(compose([*TINY, *extra]), [*TINY, *extra], tmp_path)
    assert (job.path, job.hash) == (folder, before)
    assert job.config["ga"]["incumbent"] == "assessed_outside_budget"
    old = copy.deepcopy(job.config)
    del old["ga"]["incumbent"]  # the config.yaml written before
    reference = to_dict(compose([f"case={case}"]))
    assert config_hash(old) == before and layout.variant(old, reference) == job.variant
    other = make_job(compose([*TINY, *extra, "ga.incumbent=best_trial"]), [], tmp_path)
    if "ga.assess=2" not in extra:  # ga.assess=0: the rule folds into today's run
        assert (other.path, other.hash) == (folder, before)
        assert other.notes == ["ga.incumbent=best_trial is ignored: ga.assess=0: no best-so-far "
                               "is kept"]  # fmt: skip
    else:  # with ga.assess > 0 it is a run of its own
        assert other.hash != before and other.path != folder
        assert "ga.incumbent=" in str(other.variant)  # (a long segment: its head, then a hash)


def test_a_default_run_lands_where_it_did(tmp_path):
    """coevo run of today's config writes the folder and the config hash it wrote before."""
    import coevo

    results = coevo.run([*TINY, "ga.assess=2"], tmp_path)
    folder = tmp_path / "evolve_learn" / (
        "ga.assess=2,ga.episodes=3,ga.fitness_episodes=2,ga.generations=2,ga.population=4,"
        "ga.trials=6,simulator.steps=15") / "seed=0"  # fmt: skip
    manifest = json.loads((folder / "manifest.json").read_text())
    assert manifest["config_hash"] == BEFORE[("ga.assess=2",)][1]
    assert set(results.runs.config_hash) == {manifest["config_hash"]}


def test_the_learning_rule_keys_fold_where_they_cannot_matter():
    """behaviours.rule, discount and tables only act on learned behaviours; the discount only
    under q_learning (the bandit is gamma = 0) (docs/method.md §10)."""
    new = {"behaviours.rule", "behaviours.discount", "behaviours.tables"}
    for case in ("hand_fixed", "evolve_learn", "hand_evolve"):
        assert new <= set(ignored(to_dict(compose([f"case={case}"]))))
    bandit = ignored(to_dict(compose(["case=learn_fixed"])))
    assert new & set(bandit) == {"behaviours.discount"}
    assert not new & set(
        ignored(to_dict(compose(["case=learn_learn", "behaviours.rule=q_learning"])))
    )
    reference = to_dict(compose(["case=learn_fixed"]))
    folded, notes = fold(
        to_dict(compose(["case=learn_fixed", "behaviours.discount=0.5"])), reference
    )
    assert folded == reference
    assert notes == [
        "behaviours.discount=0.5 is ignored: behaviours.rule=bandit has no discount (gamma = 0)"
    ]
