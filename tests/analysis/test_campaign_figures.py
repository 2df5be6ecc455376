"""coevo.analysis.campaign_figures on a synthetic campaign (12 methods, 2 tasks, 5 seeds): the
PNGs are written, a task without a ceiling has no percentage view, and the numbers drawn are
those of claims_stats (fixed_target_ecdf, performance_profile) and of hand computation."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from PIL import Image

from coevo.analysis import campaign_figures as cf
from coevo.analysis import claims_stats as cs

METHODS = [f"method_{m:02d}" for m in range(12)]
NO_BEST = "method_03"  # a method without best_so_far


@pytest.fixture(scope="module")
def frame() -> pd.DataFrame:
    rng = np.random.default_rng(0)
    rows = []
    for task, scale in (("lifting", 1.0), ("navigation", 2.0)):
        for m, method in enumerate(METHODS):
            for seed in range(5):
                best = -np.inf
                for g in range(1, 11):
                    f = scale * (1 - np.exp(-g * (0.1 + 0.03 * m))) + rng.normal(0, 0.03)
                    best = max(best, f)
                    rows.append(
                        {"task": task, "method": method, "seed": seed, "generation": g}
                        | {"robot_steps": g * (100 + 10 * m), "fitness_mean": f}
                        | {"best_so_far": np.nan if method == NO_BEST else best}
                    )
    return pd.DataFrame(rows)


@pytest.fixture(scope="module")
def final(frame) -> pd.DataFrame:
    last = frame[frame["generation"] == frame["generation"].max()]
    return last[["task", "method", "seed"]].assign(score=last["fitness_mean"].to_numpy())


def _png(path) -> tuple[int, int]:
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with Image.open(path) as image:
        image.verify()
    with Image.open(path) as image:
        return image.size


def _lines(fig) -> dict:
    return {line.get_gid(): line for ax in fig.axes for line in ax.get_lines() if line.get_gid()}


def test_every_view_writes_a_png(frame, final, tmp_path):
    ceiling = {"lifting": 1.0, "navigation": 2.0}
    written = [
        cf.curves(frame, tmp_path / "curves.png"),
        cf.curves(frame, tmp_path / "best" / "curves.png", statistic="best_so_far"),
        cf.fixed_target(frame, ceiling, tmp_path / "fixed_target.png"),
        cf.profiles(final, ceiling, tmp_path / "profiles.png"),
    ]
    assert written == [
        tmp_path / "curves.png",
        tmp_path / "best" / "curves.png",
        tmp_path / "fixed_target.png",
        tmp_path / "profiles.png",
    ]
    for path in written:
        width, height = _png(path)
        assert width > 500 and height > 300
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "best", "curves.png", "fixed_target.png", "profiles.png"
    ]  # fmt: skip


def test_a_task_without_a_ceiling_has_no_percentage_view(frame, final, tmp_path):
    ceiling = {"lifting": 1.0}  # navigation has none
    data = cf.fixed_target_data(frame, ceiling)
    assert set(data["task"]) == {"lifting"}
    assert set(cf.profiles_data(final, ceiling)["task"]) == {"lifting"}
    fig = cf.fixed_target_figure(data, ["lifting"], METHODS, "fitness_mean")
    assert {ax.get_title().split(":")[0] for ax in fig.axes} == {"lifting"}
    assert len(fig.axes) == len(cf.FRACTIONS)
    _png(cf.fixed_target(frame, ceiling, tmp_path / "ft.png"))
    _png(cf.profiles(final, ceiling, tmp_path / "profiles.png"))
    for none in ({}, {"lifting": 0.0, "navigation": float("nan")}):  # no usable ceiling at all
        assert cf.fixed_target_data(frame, none).empty
        assert cf.profiles_data(final, none).empty
        _png(cf.fixed_target(frame, none, tmp_path / "ft_none.png"))
        _png(cf.profiles(final, none, tmp_path / "profiles_none.png"))


def _tiny() -> pd.DataFrame:
    """Task t, ceiling 1, target 0.9: m1 reaches it at 20 (seed 0), 10 (seed 1), never (seed 2);
    m2 at 25 (seed 0) and 15 (seed 1)."""
    curves = {
        ("m1", 0): ([10, 20, 30], [0.5, 0.9, 1.0]),
        ("m1", 1): ([10, 20, 30], [0.95, 0.8, 0.99]),
        ("m1", 2): ([10, 20, 30], [0.1, 0.2, 0.3]),
        ("m2", 0): ([15, 25, 35], [0.2, 0.91, 0.5]),
        ("m2", 1): ([15, 25, 35], [0.9, 0.9, 0.9]),
    }
    rows = [
        {"task": "t", "method": m, "seed": s, "generation": g + 1, "robot_steps": steps[g]}
        | {"fitness_mean": values[g], "best_so_far": np.nan}
        for (m, s), (steps, values) in curves.items()
        for g in range(3)
    ]
    return pd.DataFrame(rows)


def test_the_fixed_target_ecdf_by_hand():
    data = cf.fixed_target_data(_tiny(), {"t": 1.0}, fractions=(0.9,))
    by = {m: d for m, d in data.groupby("method")}
    budgets = [10, 15, 20, 25, 30, 35]  # every robot-steps count of the task
    np.testing.assert_array_equal(by["m1"]["budget"], budgets)
    np.testing.assert_allclose(by["m1"]["ecdf"], [1 / 3, 1 / 3, 2 / 3, 2 / 3, 2 / 3, 2 / 3])
    np.testing.assert_allclose(by["m2"]["ecdf"], [0, 1 / 2, 1 / 2, 1, 1, 1])
    assert set(data["target"]) == {0.9}


def test_the_ecdf_drawn_is_fixed_target_ecdf_of_steps_to_target(frame):
    ceiling = {"lifting": 1.0, "navigation": 2.0}
    fractions = (0.9, 0.98)
    data = cf.fixed_target_data(frame, ceiling, fractions)
    lines = _lines(cf.fixed_target_figure(data, list(ceiling), METHODS, "fitness_mean"))
    assert len(lines) == 2 * len(fractions) * len(METHODS)
    reached = set()
    for task, top in ceiling.items():
        mine = frame[frame["task"] == task]
        budgets = np.unique(mine["robot_steps"])
        for fraction in fractions:
            for method in METHODS:
                runs = mine[mine["method"] == method].sort_values(["seed", "generation"])
                steps = [
                    cs.steps_to_target(r["fitness_mean"], r["robot_steps"], fraction * top)
                    for _, r in runs.groupby("seed")
                ]
                expected = cs.fixed_target_ecdf(steps, budgets)
                line = lines[f"ecdf:{task}:{fraction}:{method}"]
                np.testing.assert_array_equal(line.get_xdata(), budgets)
                np.testing.assert_array_equal(line.get_ydata(), expected)
                assert line.get_drawstyle() == "steps-post"
                reached.add(expected[-1])
    assert 0 in reached and 1 in reached and len(reached) > 2  # the test sees real curves


def test_curves_on_a_common_grid_by_hand():
    # seed 0 spends 100 steps a generation, seed 1 starts at 150: on 150 .. 300 every seed holds
    # the value of its last generation at or below the count
    rows = [
        {"task": "t", "method": "m", "seed": s, "generation": g + 1, "robot_steps": steps[g]}
        | {"fitness_mean": values[g], "best_so_far": np.nan}
        for s, steps, values in (
            (0, [100, 200, 300], [1, 2, 3]),
            (1, [150, 250, 350], [10, 20, 30]),
        )
        for g in range(3)
    ]
    data = cf.curves_data(pd.DataFrame(rows))
    np.testing.assert_array_equal(data["robot_steps"], [150, 200, 250, 300])
    np.testing.assert_allclose(data["mean"], [5.5, 6, 11, 11.5])
    assert set(data["seeds"]) == {2}
    assert cf.curves_data(pd.DataFrame(rows), statistic="best_so_far").empty


def test_the_curves_drawn_are_the_means_over_seeds(frame):
    data = cf.curves_data(frame)
    tasks = ["lifting", "navigation"]
    fig = cf.curves_figure(data, tasks, METHODS, "fitness_mean")
    lines = _lines(fig)
    bands = {c.get_gid() for ax in fig.axes for c in ax.collections if c.get_gid()}
    assert len(fig.axes) == 24 and len(lines) == len(bands) == 24
    for task in tasks:
        for method in METHODS:
            runs = frame[(frame["task"] == task) & (frame["method"] == method)]
            by_generation = runs.groupby("generation")
            line = lines[f"mean:{task}:{method}"]
            np.testing.assert_array_equal(line.get_xdata(), by_generation["robot_steps"].first())
            np.testing.assert_allclose(line.get_ydata(), by_generation["fitness_mean"].mean())
    titles = [ax.get_title() for ax in fig.axes]
    assert titles[:12] == [f"{m} (n = 5)" for m in METHODS]
    best = cf.curves_figure(cf.curves_data(frame, "best_so_far"), tasks, METHODS, "best_so_far")
    assert f"mean:lifting:{NO_BEST}" not in _lines(best)
    assert [ax.get_title() for ax in best.axes][3] == NO_BEST  # its panel says why it is empty
    assert "no best_so_far" in [t.get_text() for t in best.axes[3].texts]


def test_the_profiles_drawn_are_performance_profile(final):
    ceiling = {"lifting": 1.0, "navigation": 2.0}
    data = cf.profiles_data(final, ceiling)
    lines = _lines(cf.profiles_figure(data, list(ceiling), METHODS))
    assert len(lines) == 2 * len(METHODS)
    for task, top in ceiling.items():
        mine = final[final["task"] == task]
        share = mine["score"].to_numpy() / top
        for method in METHODS:
            line = lines[f"profile:{task}:{method}"]
            taus = line.get_xdata()
            assert taus[0] == min(0.0, share.min()) and taus[-1] == max(1.0, share.max())
            assert set(share) <= set(taus)  # every step of the profile is on the grid
            scores = mine[mine["method"] == method]["score"].to_numpy() / top
            np.testing.assert_array_equal(line.get_ydata(), cs.performance_profile(scores, taus))


def test_a_profile_by_hand():
    scores = pd.DataFrame({"task": "t", "method": "m", "seed": [0, 1], "score": [0.5, 1.0]})
    data = cf.profiles_data(scores, {"t": 2.0})  # shares 0.25 and 0.5
    at = dict(zip(data["tau"], data["profile"], strict=True))
    assert (at[0.0], at[0.25], at[0.5], at[1.0]) == (1.0, 0.5, 0.0, 0.0)


@pytest.mark.parametrize(
    ("call", "says"),
    [
        (lambda f: cf.curves_data(f.drop(columns="robot_steps")), "lacks the columns"),
        (lambda f: cf.curves_data(f, statistic="fitness"), "statistic must be one of"),
        (lambda f: cf.fixed_target_data(f, {"lifting": 1.0}, statistic="x"), "statistic"),
        (lambda f: cf.profiles_data(f, {"lifting": 1.0}), "lacks the columns \\['score'\\]"),
        (lambda f: cf.curves_data(f.iloc[:0]), "no rows"),
        (lambda f: cf.curves_data(f.assign(robot_steps=-f["robot_steps"])), "must not fall"),
        (
            lambda f: cf.profiles_data(
                f.rename(columns={"fitness_mean": "score"}).assign(score=np.nan), {"lifting": 1}
            ),
            "task 'lifting' hold NaN or inf",
        ),
    ],
)
def test_bad_input_is_one_value_error_line(frame, call, says):
    with pytest.raises(ValueError, match=says) as info:
        call(frame)
    assert "\n" not in str(info.value)
