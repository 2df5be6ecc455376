"""``coevo optimum --every-structure``: every controller of every structure counted against the
single-structure classes, the race against the exhaustive screen (a synthetic case where a
reckless race is caught, and the corridor example task, where it is also checked against the
single-structure optimum of all 24 structures), and the command line."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from typer.testing import CliRunner

from coevo import optimum
from coevo.agent.structure import permutations
from coevo.agent.subsumption import controller_codes
from coevo.cli import app
from coevo.config import compose, to_config
from coevo.optimum import ceiling, controllers, race, sets

SMALL = optimum.Procedure(refine=8, refine_trials=16, top=4, select_trials=64, target_se=0.003)


def fixed_config(task: str, *extra):
    return to_config(compose([f"simulator={task}", "case=evolve_fixed", *extra]))


def controller_rows(ctx, structures, packed) -> np.ndarray:
    """The controlling behaviour (-1: none) at every percept of each (structure, set)."""
    codes = controller_codes(ctx.task.n)[structures[:, None], sets.set_masks(ctx, packed)]
    return np.where(codes < 0, -1, codes & 15)


@pytest.mark.parametrize("task", ["corridor", "navigation"])
def test_every_controller_is_every_class_of_every_structure_once(corridor, task):
    """Each structure reaches as many controllers as its single-structure classes (found by
    hashing every set), and the pool holds each controller of any structure exactly once."""
    ctx = sets.context(fixed_config(task))
    structures, packed, reached = controllers.every_controller(ctx)
    perms = permutations(ctx.task.n)
    union = set()
    for q, order in enumerate(perms):
        names = ",".join(ctx.task.behaviours[b] for b in order)
        one = sets.context(fixed_config(task, f"structure.order=[{names}]"))
        reps, _, _, _ = sets.enumerate_sets(one, optimum.Procedure(), 0, None)
        assert reached[q] == reps.shape[0]
        rows = controller_rows(one, np.full(reps.shape[0], q), reps)
        union |= {r.tobytes() for r in rows}
    pool = controller_rows(ctx, structures, packed)
    assert len({r.tobytes() for r in pool}) == len(pool) == len(union)
    assert {r.tobytes() for r in pool} == union
    if task == "navigation":
        assert (len(pool), reached.sum()) == (177_761, 468_032)


def test_the_structures_that_share_a_controller(corridor):
    """Dash far ahead, Back behind and Hold at the goal, Forward never: no percept has two
    active, so all 24 orders give that controller. The hand set has Dash and Forward both active
    far ahead (its only such percept), so the 12 orders with Forward above Dash share its."""
    ctx = sets.context(fixed_config("corridor"))
    alone = sets.pack(ctx, np.array([[[0, 1], [0, 0], [0, 1], [0, 1]]], dtype=np.uint8))
    assert controllers.structures_of(ctx, alone[0], 0) == list(range(24))
    hand = sets.pack(ctx, np.asarray(ctx.task.hand_activity(ctx.cfg.simulator))[None])
    shared = controllers.structures_of(ctx, hand[0], ctx.fixed)
    perms = permutations(4)
    forward_above_dash = [q for q, o in enumerate(perms) if list(o).index(1) < list(o).index(0)]
    assert ctx.fixed in shared and shared == forward_above_dash and len(shared) == 12


# --- the race against the exhaustive screen ---------------------------------------------------


def synthetic(n: int = 3000, trials: int = 8, seed: int = 5):
    """Candidates with common random numbers: trial j of candidate i is ``mu_i + 0.1 * common_j
    + 0.05 * own_ij``; a flat top of 40 near 0.6 above the rest, and the winner (the last) at 0.75
    with an unlucky first trial (own noise -10 there: 0.5 below its mean, below the 30th best but
    within the race's margin of it, and more than the margin below the leader)."""
    rng = np.random.default_rng(seed)
    mu = np.concatenate([rng.normal(-0.5, 0.2, n - 41), 0.6 + rng.normal(0.0, 0.03, 40), [0.75]])
    own = rng.normal(size=(n, trials))
    own[-1, 0] = -10.0
    values = mu[:, None] + 0.1 * rng.normal(size=trials) + 0.05 * own
    calls = []

    def evaluate(rows, lo, hi, label):
        calls.append((rows.size, lo, hi))
        return values[rows, lo:hi]

    return values, evaluate, calls


def exhaustive_top(values: np.ndarray, keep: int) -> np.ndarray:
    return np.argsort(-values.mean(axis=1), kind="stable")[:keep]


def raced_top(values, evaluate, keep: int, rule: race.Race, calls=None) -> np.ndarray:
    alive, got, log, spent = race.race(evaluate, values.shape[0], values.shape[1], keep, rule)
    assert np.array_equal(got, values[alive])  # every survivor's trials, bit for bit
    assert [cut["trials"] for cut in log] == list(rule.rounds)
    if calls is not None:
        assert spent == sum(rows * (hi - lo) for rows, lo, hi in calls)
    return alive[np.argsort(-got.mean(axis=1), kind="stable")[:keep]]


def test_the_race_keeps_the_exhaustive_screens_best_and_costs_less():
    values, evaluate, calls = synthetic()
    keep = 30
    want = exhaustive_top(values, keep)
    got = raced_top(values, evaluate, keep, race.Race(), calls)
    assert np.array_equal(got, want)  # the same candidates, in the same order
    assert sum(rows * (hi - lo) for rows, lo, hi in calls) < values.size / 3
    calls.clear()
    assert np.array_equal(raced_top(values, evaluate, keep, race.Race(rounds=())), want)
    assert calls == [(values.shape[0], 0, values.shape[1])]  # no race: every trial at once


def test_a_reckless_race_drops_the_winner_and_is_caught():
    """The same comparison bites: cutting at the cut itself (z near 0) after one trial drops the
    winner, whose first trial was unlucky."""
    values, evaluate, _ = synthetic()
    keep = 30
    want = exhaustive_top(values, keep)
    assert want[0] == values.shape[0] - 1  # the winner, for all its unlucky first trial
    got = raced_top(values, evaluate, keep, race.Race(rounds=(1,), z=1e-6))
    assert not np.array_equal(got, want) and want[0] not in got


def test_the_margin_is_the_spread_of_the_rest():
    """delta_t = z sigma sqrt((S - t) / (S t)): at t = 1 of 8, 4 * 0.1 * sqrt(7/8)."""
    assert race.margin(4.0, 0.1, 1, 8) == pytest.approx(0.4 * (7 / 8) ** 0.5)
    assert race.margin(4.0, 0.1, 8, 8) == 0.0


# --- the ceiling of the corridor ----------------------------------------------------------------


def test_the_raced_ceiling_is_the_exhaustive_one(corridor):
    cfg = fixed_config("corridor", "ga.fitness_episodes=2")
    raced = ceiling.every_structure(cfg, SMALL)
    full = ceiling.every_structure(cfg, SMALL, race.Race(rounds=()))
    assert raced["race"] and raced["stage_trials"]["screen"] < full["stage_trials"]["screen"]
    for key in ("screen_best", "best_fitness", "best_se", "best_trials", "best_structure",
                "best_behaviours", "runner_ups", "hand_fitness"):  # fmt: skip
        assert raced[key] == full[key], key
    assert full["controllers"] == 105 and full["structures"] == 24


def test_the_ceiling_is_the_best_single_structure_optimum(corridor):
    """Every controller through the select stage, pooled or one structure at a time (the
    single-structure optimum of each of the 24 orders): the same best select-stage value,
    and the ceiling's confirmed value is that of the structure whose winner it shares."""
    everything = optimum.Procedure(refine=128, refine_trials=8, top=128, select_trials=64,
                                   target_se=0.003)  # fmt: skip
    cfg = fixed_config("corridor", "ga.fitness_episodes=2")
    pooled = ceiling.every_structure(cfg, everything)
    singles = []
    for order in permutations(4):
        names = ",".join(corridor.behaviours[b] for b in order)
        one = fixed_config("corridor", "ga.fitness_episodes=2", f"structure.order=[{names}]")
        singles.append(optimum.search(one, everything).summary)
    best = max(s["runner_ups"][0]["select_fitness"] for s in singles)
    assert pooled["runner_ups"][0]["select_fitness"] == best
    ctx = sets.context(cfg)
    same = [
        s for s in singles
        if s["runner_ups"][0]["select_fitness"] == best
        and s["structure"] in pooled["best_structures"]
        and controller_of(ctx, s) == controller_of(ctx, pooled)
    ]  # fmt: skip
    assert same and all(s["best_fitness"] == pooled["best_fitness"] for s in same)
    assert pooled["best_fitness"] >= max(s["best_fitness"] for s in singles) - 3 * 0.003
    # the hand structure's best, confirmed beside the winner: its select value is the one the
    # single-structure optimum of the hand structure chose
    hand = pooled["hand_structure_best"]
    (single,) = [s for s in singles if s["structure"] == list(corridor.hand_order)]
    rank = hand["select_rank"]
    assert pooled["runner_ups"][rank - 1]["select_fitness"] == single["runner_ups"][0][
        "select_fitness"]  # fmt: skip
    assert hand["best_minus_this"] == pytest.approx(pooled["best_fitness"] - hand["fitness"])


def controller_of(ctx, summary: dict) -> bytes:
    order = summary.get("structure") or summary["best_structure"]
    q = int(np.flatnonzero((permutations(4) == ctx.task.index(order)).all(axis=1))[0])
    tables = np.zeros((1, 4, 2), np.uint8)
    tables[0] = [summary["best_behaviours"][name] for name in ctx.task.behaviours]
    return controller_rows(ctx, np.array([q]), sets.pack(ctx, tables))[0].tobytes()


# --- the command line -----------------------------------------------------------------------------

TINY = ["simulator=navigation", "case=evolve_fixed", "simulator.steps=4", "ga.fitness_episodes=1"]
QUICK = ["--refine", "16", "--refine-trials", "8", "--top", "4", "--select-trials", "16",
         "--target-se", "0.01", "-q"]  # fmt: skip


def invoke(*args):
    return CliRunner().invoke(app, ["optimum", *args])


def test_the_ceiling_from_the_command_line(tmp_path):
    out, table = tmp_path / "ceiling", tmp_path / "docs" / "ceiling_navigation.csv"
    r = invoke(*TINY, "--every-structure", "--out", str(out), "--table", str(table), *QUICK)
    assert r.exit_code == 0, r.output
    s = json.loads((out / "ceiling.json").read_text())
    assert s["controllers"] == 177_761 and s["structures"] == 24
    assert s["procedure"]["race_rounds"] == [1, 2, 4] and s["procedure"]["race_z"] == 4.0
    assert s["ci_low"] < s["best_fitness"] < s["ci_high"]
    assert s["ci_high"] - s["best_fitness"] == pytest.approx(1.959964 * s["best_se"])
    assert f"{s['best_fitness']:+.4f}" in r.stdout
    assert not (out / "optimum.json").exists()  # no single-structure optimum: find_optimum skips it
    for path in (out / "ceiling.csv", table):
        (row,) = list(csv.DictReader(path.open()))
        assert tuple(row) == ceiling.COLUMNS
        assert row["task"] == "navigation" and float(row["value"]) == round(s["best_fitness"], 6)
        assert row["structure"] == " > ".join(s["best_structure"])
        assert int(row["trials"]) == s["best_trials"] and "race after 1,2,4" in row["procedure"]
    again = invoke(*TINY, "--every-structure", "--out", str(out), *QUICK)
    assert again.exit_code == 0 and "already complete" in again.stdout
    other = invoke(*TINY, "--every-structure", "--out", str(out), "--race-z", "3", *QUICK)
    assert other.exit_code == 2 and "other options" in other.stderr


@pytest.mark.parametrize(
    "args, message",
    [
        (["--every-structure", "--race-rounds", "1,8"], "--race-rounds 1,8 is out of range"),
        (["--every-structure", "--race-rounds", "2,1"], "--race-rounds 2,1 is out of range"),
        (["--every-structure", "--race-rounds", "one"], "--race-rounds one is not a list"),
        (["--every-structure", "--race-z", "0"], "--race-z 0.0 is out of range"),
        (["--race-z", "3"], "--race-z is an option of --every-structure"),
        (["--table", "t.csv"], "--table is an option of --every-structure"),
        (["case=evolve_learn", "--every-structure"], "searches fixed structures"),
    ],
)
def test_bad_ceiling_input_is_one_line_exit_2(tmp_path, args, message):
    words = [a for a in TINY if not a.startswith("case=")] + args
    words = words if any(a.startswith("case=") for a in args) else ["case=evolve_fixed", *words]
    r = invoke(*words, "--out", str(tmp_path / "o"))
    assert r.exit_code == 2, r.output
    assert message in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()
