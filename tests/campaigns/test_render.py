"""Claims as text (docs/campaigns.md, "Claims written from data"): the filters of the docs marks,
and sentences that say what their row says and no more."""

from __future__ import annotations

import pandas as pd
import pytest

from coevo.campaigns import render, spec


def rows() -> pd.DataFrame:
    base = {"task": "lifting", "statistic": "final_mean", "setting": "tuned", "method_b": "paper",
            "n": 30, "margin": 0.01, "ci_low": -0.01, "ci_high": 0.03, "mde": 0.021}  # fmt: skip
    return pd.DataFrame(
        [
            {**base, "method_a": "x", "estimate": 0.0123, "p_holm": 0.0004, "verdict": "a > b"},
            {
                **base,
                "method_a": "y",
                "estimate": -0.004,
                "p_holm": 0.61,
                "verdict": "no difference shown",
            },
            {
                **base,
                "method_a": "z",
                "estimate": 0.0001,
                "p_holm": 1.0,
                "verdict": "level",
                "task": "navigation",
            },
        ]
    )


def test_filters_select_equal_and_unequal_values():
    t = rows()
    assert list(render.select(t, "task=lifting").method_a) == ["x", "y"]
    assert list(render.select(t, "verdict!=no_difference_shown").method_a) == ["x", "z"]
    assert list(render.select(t, "task=lifting,verdict=a_>_b").method_a) == ["x"]
    assert render.select(t, None) is t
    with pytest.raises(ValueError, match="no column 'colour'"):
        render.select(t, "colour=red")


def test_sentences_say_the_verdict_and_only_the_rows_numbers():
    x, y, z = (render.sentence(r) for r in rows().itertuples())
    assert x.startswith("On lifting, tuned, `x` is above `paper` on the final mean fitness")
    assert "+0.012 [-0.010, +0.030], Holm p = 0.0004; 30 held-out seeds" in x
    assert "shows no difference from" in y and "a difference of 0.021 or more" in y
    assert "is level with" in z and "the 90 % CI is inside +-0.01" in z
    assert "detected" not in x and "level" not in y


def test_the_markdown_table_has_a_row_a_claim():
    text = render.markdown(rows())
    lines = text.splitlines()
    assert len(lines) == 2 + 3
    assert (
        "| lifting | final_mean | tuned | `x` | `paper` | +0.012 [-0.010, +0.030] | 0.0004 |"
        in text
    )


def test_the_methods_table_lists_each_method_of_the_campaign():
    c = spec.load(["campaign=smoke"])
    text = render.methods(c)
    assert text.count("\n") == 1 + len(c.methods)
    assert "| `hand_fixed` |" in text and "(nothing to tune)" in text
    assert "`ga.p_crossover`" in text


def test_the_summary_table_has_a_row_a_method_and_a_column_a_statistic():
    frame = pd.DataFrame(
        [
            {
                "method": "x",
                "seeds": 30,
                "statistic": "final_mean",
                "mean": 1.0,
                "iqm": 1.01,
                "iqm_low": 0.99,
                "iqm_high": 1.02,
            },
            {
                "method": "x",
                "seeds": 30,
                "statistic": "auc",
                "mean": 0.5,
                "iqm": 0.51,
                "iqm_low": 0.49,
                "iqm_high": 0.52,
            },
            {
                "method": "y",
                "seeds": 30,
                "statistic": "final_mean",
                "mean": 0.9,
                "iqm": 0.91,
                "iqm_low": 0.89,
                "iqm_high": 0.92,
            },
        ]
    )
    lines = render.summary(frame).splitlines()
    assert (
        lines[0]
        == "| method | seeds | final_mean: mean; IQM [95 % CI] | auc: mean; IQM [95 % CI] |"
    )
    assert lines[2] == "| `x` | 30 | 1.000; 1.010 [0.990, 1.020] | 0.500; 0.510 [0.490, 0.520] |"
    assert lines[3] == "| `y` | 30 | 0.900; 0.910 [0.890, 0.920] |  |"
