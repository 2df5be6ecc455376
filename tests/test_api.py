"""coevo.run and coevo.sweep, what the commands do from a notebook: the same overrides, what
coevo.load gives for the folder, the same resume decisions, errors raised and nothing printed."""

from __future__ import annotations

import pandas as pd
import pytest
from conftest import TINY

import coevo
from coevo.errors import CoevoError, ConfigError, SweepError


def test_run_returns_what_load_gives_and_a_second_call_computes_nothing(tmp_path, capsys):
    rows: list[dict] = []
    r = coevo.run(["case=hand_fixed", "seed=3", *TINY], out=tmp_path, on_generation=rows.append)
    assert len(rows) == len(r.generations) > 0
    assert len(r) == 1 and list(r.runs.seed) == [3] and list(r.runs.case) == ["hand_fixed"]
    loaded = coevo.load(r.runs.path[0])
    pd.testing.assert_frame_equal(r.generations, loaded.generations)
    rows.clear()
    again = coevo.run(["case=hand_fixed", "seed=3", *TINY], out=tmp_path, on_generation=rows.append)
    assert rows == []  # the same decision as coevo run: a complete run is kept, not computed
    pd.testing.assert_frame_equal(again.generations, r.generations)
    assert capsys.readouterr().out == ""


def test_sweep_returns_its_own_runs_and_resumes(tmp_path):
    other = coevo.run(["case=hand_fixed", "seed=9", *TINY], out=tmp_path)
    s = coevo.sweep(["case=hand_fixed,hand_learn", "seeds=0-1", *TINY], out=tmp_path, jobs=2)
    assert sorted(zip(s.runs.case, s.runs.seed, strict=True)) == [
        ("hand_fixed", 0),
        ("hand_fixed", 1),
        ("hand_learn", 0),
        ("hand_learn", 1),
    ]
    assert other.runs.path[0] not in set(s.runs.path)  # only the sweep's runs, not the folder's
    seen: list = []
    again = coevo.sweep(
        ["case=hand_fixed,hand_learn", "seeds=0-1", *TINY], out=tmp_path, on_outcome=seen.append
    )
    assert seen == []  # every run complete: no worker gets one
    pd.testing.assert_frame_equal(
        again.runs.sort_values("path").reset_index(drop=True)[["path", "seed"]],
        s.runs.sort_values("path").reset_index(drop=True)[["path", "seed"]],
    )


@pytest.mark.parametrize(
    ("call", "error"),
    [
        (lambda out: coevo.run(["case=hand_fixed", "ga.generatoins=3"], out=out), ConfigError),
        (lambda out: coevo.run(["case=no_such_case"], out=out), ConfigError),
        (lambda out: coevo.sweep(["case=hand_fixed", "seeds=3-1"], out=out), SweepError),
    ],
)
def test_bad_overrides_raise_one_line_errors_and_write_nothing(tmp_path, capsys, call, error):
    with pytest.raises(error) as info:
        call(tmp_path / "out")
    assert isinstance(info.value, CoevoError) and "\n" not in str(info.value)
    assert not (tmp_path / "out").exists()
    assert capsys.readouterr() == ("", "")
