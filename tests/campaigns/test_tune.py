"""Equal tuning (docs/campaigns.md, "Tuning"): the same number of configurations for every method,
the declared defaults first, seeded proposals, a study that resumes after a kill with the answer
an uninterrupted one gives."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from coevo.campaigns import spec, tune
from coevo.results.durable import load_yaml

WORDS = ["campaign=smoke", "tuning.trials=3"]


def fake(calls):
    """A cheap ``evaluate``: a smooth function of the override values, logged."""

    def evaluate(task, method, extra):
        calls.append((task, method, tuple(extra)))
        value = float(extra[0].split("=")[1])
        return -((value - 0.7) ** 2)

    return evaluate


def test_every_tuned_method_gets_the_same_trials_defaults_first(tmp_path):
    c = spec.load(WORDS)
    calls: list = []
    tuned = tune.tune(c, tmp_path, fake(calls))
    tuned_methods = [m for m, x in c.methods.items() if x.space]
    assert sorted(tuned["lifting"]) == sorted(tuned_methods)  # hand_fixed has nothing to tune
    for method in tuned_methods:
        mine = [e for _, m, e in calls if m == method]
        assert len(mine) == c.tuning.trials
        assert mine[0] == ("ga.p_crossover=0.8",)  # the method's own value first
        t = tuned["lifting"][method]
        assert t["trials"] == c.tuning.trials
        best = max(mine, key=lambda e: -((float(e[0].split("=")[1]) - 0.7) ** 2))
        assert t["overrides"] == list(best)
        assert t["default_value"] == pytest.approx(-0.01)
    assert load_yaml(tmp_path / "smoke" / tune.TUNED) == tuned


def test_proposals_are_seeded_and_resume_where_they_stopped(tmp_path):
    c = spec.load(WORDS)
    whole: list = []
    tune.tune(c, tmp_path / "a", fake(whole))
    again: list = []
    tune.tune(c, tmp_path / "b", fake(again))
    assert whole == again  # the same campaign and sampler seed: the same proposals

    # stop after two trials of the first method, then go on: the same proposals as in one go
    short = spec.load(["campaign=smoke", "tuning.trials=2"])
    first: list = []
    tune.tune(short, tmp_path / "c", fake(first))
    rest: list = []
    tune.tune(c, tmp_path / "c", fake(rest))
    evolve_learn = [e for _, m, e in first + rest if m == "evolve_learn"]
    assert evolve_learn == [e for _, m, e in whole if m == "evolve_learn"]
    other = spec.load([*WORDS, "tuning.sampler_seed=1"])
    seeded: list = []
    tune.tune(other, tmp_path / "d", fake(seeded))
    assert seeded != whole


def test_a_trial_killed_between_ask_and_tell_is_finished_with_its_own_values(tmp_path):
    import optuna

    c = spec.load(WORDS)
    storage = tune.storage_of(tmp_path, c, None)
    study = optuna.create_study(storage=storage, study_name="smoke/lifting/evolve_learn",
                                direction="maximize")  # fmt: skip
    study.enqueue_trial({"ga.p_crossover": 0.8})
    stale = study.ask(tune.distributions([spec.space("ga.p_crossover",
                                          {"low": 0.5, "high": 1.0}, "")]))  # fmt: skip
    calls: list = []
    tune.tune(c, tmp_path, fake(calls))
    assert calls[0] == ("lifting", "evolve_learn", ("ga.p_crossover=0.8",))
    states = [t.state.name for t in optuna.load_study(study_name=stale.study.study_name,
                                                      storage=storage).trials]  # fmt: skip
    assert states == ["COMPLETE"] * c.tuning.trials


def test_a_killed_tune_command_resumes_to_the_same_answer(tmp_path):
    env = {**os.environ, "COEVO_COMPOSE_CACHE": "0"}
    cmd = [sys.executable, "-m", "coevo.cli", "tune", *WORDS, "--jobs", "1"]
    whole = tmp_path / "whole"
    subprocess.run([*cmd, "--out", str(whole)], env=env, check=True, capture_output=True)
    killed = tmp_path / "killed"
    proc = subprocess.Popen([*cmd, "--out", str(killed)], env=env, stderr=subprocess.PIPE,
                            stdout=subprocess.DEVNULL, text=True)  # fmt: skip
    assert proc.stderr is not None
    deadline = time.monotonic() + 120
    for line in proc.stderr:  # the first finished trial, then a kill in the middle of the next
        if "trial 0" in line or time.monotonic() > deadline:
            break
    time.sleep(0.3)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not (killed / "smoke" / tune.TUNED).exists()
    subprocess.run([*cmd, "--out", str(killed)], env=env, check=True, capture_output=True)
    assert load_yaml(Path(killed, "smoke", tune.TUNED)) == load_yaml(whole / "smoke" / tune.TUNED)
