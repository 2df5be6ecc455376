"""The figures of coevo.analysis draw the Parquet numbers: Fig. 3 (single axis and small
multiples), the final-fitness figure, the learned structures (any number of behaviours, wrapped),
the mutation rates; legends outside the axes, fixed case colours, the runs' own settings."""

from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from synthetic_runs import MEANS, OFF, G, K, best, build_figures, make_run, make_tree, rates

from coevo.analysis.cases import CASE_COLOURS
from coevo.analysis.fig_final import final_figure
from coevo.analysis.fig_fitness import fitness_figure
from coevo.analysis.fig_mutation import mutation_figure
from coevo.analysis.fig_structures import structures_figure
from coevo.analysis.groups import make_groups
from coevo.analysis.load import load
from coevo.analysis.plot import analyse
from coevo.analysis.stats import bootstrap_ci
from coevo.tasks import lifting
from coevo.tasks.contract import Presentation

HAND = list(lifting.HAND_ORDER)


@pytest.fixture(scope="module")
def tree(tmp_path_factory) -> Path:
    return make_tree(tmp_path_factory.mktemp("results"))


@pytest.fixture(scope="module")
def variants(tmp_path_factory) -> Path:
    """The tree plus two variants: evolve_learn with the exact search (3 seeds, fitness + 0.2)
    and hand_learn with 5 candidates (one run)."""
    root = make_tree(tmp_path_factory.mktemp("variants"))
    for seed in range(3):
        make_run(root, "evolve_learn", seed, {"structure.search": "exact"}, shift=0.2)
    make_run(root, "hand_learn", 0, {"structure.candidates": 5}, shift=0.1)
    return root


@pytest.fixture(scope="module")
def groups(tree: Path):
    return analyse(tree).groups


def _by_gid(artists, gid: str):
    found = [a for a in artists if a.get_gid() == gid]
    assert len(found) == 1, f"{gid}: {[a.get_gid() for a in artists]}"
    return found[0]


def _lines(fig):
    return [line for ax in fig.axes for line in ax.get_lines()]


def _collections(fig):
    return [c for ax in fig.axes for c in ax.collections]


def _matrix(case: str, column: str = "fitness_mean", shift: float = 0.0) -> np.ndarray:
    seeds = sorted(MEANS[case])
    if column == "fitness_mean":
        return np.array([MEANS[case][s] for s in seeds]) + shift
    if column == "fitness_best":
        return np.array([best(case, s) for s in seeds])
    return np.array([rates(case, s)[0 if column == "p_hard" else 1] for s in seeds])


def _band_at(band, x: float) -> tuple[float, float]:
    verts = band.get_paths()[0].vertices
    ys = verts[np.isclose(verts[:, 0], x), 1]
    return ys.min(), ys.max()


def _key(groups, case: str) -> str:
    return next(g.key for g in groups if g.case == case)


def _no_overlap(fig) -> None:
    """The legend's box does not meet any visible axes' box (nor its labels)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    for legend in fig.legends:
        box = legend.get_window_extent(renderer)
        for ax in fig.axes:
            if ax.get_visible():
                assert not box.overlaps(ax.get_tightbbox(renderer)), ax.get_title()


# --------------------------------------------------------------------------- Fig. 3


def test_fig3_draws_the_parquet_numbers(groups) -> None:
    fig = fitness_figure(groups)
    assert len([ax for ax in fig.axes if ax.get_visible()]) == 1  # one variant: one axis
    lines, bands = _lines(fig), _collections(fig)
    gens = np.arange(1, G + 1)
    for case in MEANS:
        mean = _matrix(case)
        key = _key(groups, case)
        line = _by_gid(lines, f"mean:{key}")
        np.testing.assert_array_equal(line.get_xdata(), gens)
        np.testing.assert_allclose(line.get_ydata(), mean.mean(axis=0))
        assert line.get_color() == CASE_COLOURS[case]
        dotted = _by_gid(lines, f"best:{key}")
        assert dotted.get_linestyle() == ":" and dotted.get_color() == line.get_color()
        np.testing.assert_allclose(dotted.get_ydata(), _matrix(case, "fitness_best").mean(axis=0))
        low, high = bootstrap_ci(mean)
        band = _by_gid(bands, f"band:{key}")
        for g, lo, hi in zip(gens, low, high, strict=True):
            assert _band_at(band, g) == pytest.approx((lo, hi))
    off = _by_gid(lines, f"mutation_off:{OFF}")  # from the runs' ga.mutation_off_after
    np.testing.assert_allclose(off.get_xdata(), [OFF + 0.5, OFF + 0.5])
    ax = fig.axes[0]
    assert f"last {K} episodes" in ax.get_ylabel()  # the runs' ga.fitness_episodes
    assert ax.get_xlabel() == "generation"
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "1) beh. evolution & str. learning" in legend and "mean best trial" in legend
    assert any("95 % bootstrap CI" in t for t in legend)
    assert f"mutation off after generation {OFF} (ga.mutation_off_after)" in legend
    assert ax.get_title() == "n = 3 seeds per line; 3) hand_learn: 2"
    assert "all runs: ga.generations=8" in fig._suptitle.get_text()  # common, not in labels
    _no_overlap(fig)


def test_fig3_std_band(groups) -> None:
    fig = fitness_figure(groups, band="std")
    band = _by_gid(_collections(fig), f"band:{_key(groups, 'evolve_learn')}")
    assert _band_at(band, G) == pytest.approx((0.4, 0.6))


def test_fig3_small_multiples_per_variant(variants: Path) -> None:
    groups = analyse(variants).groups
    fig = fitness_figure(groups)
    visible = [ax for ax in fig.axes if ax.get_visible()]
    titles = [ax.get_title() for ax in visible]
    assert len(visible) == 3
    assert titles[0].startswith("defaults")
    assert titles[1].startswith("structure.search=exact")
    assert titles[2].startswith("structure.candidates=5")
    assert titles[2].endswith("3) hand_learn: 1 run, no band")  # beside its 3-seed controls
    lines, bands = _lines(fig), _collections(fig)
    key = next(g.key for g in groups if g.label == "structure.search=exact")
    np.testing.assert_allclose(
        _by_gid(lines, f"mean:{key}").get_ydata(), _matrix("evolve_learn", shift=0.2).mean(axis=0)
    )
    one = next(g for g in groups if g.n == 1)
    assert not [b for b in bands if b.get_gid() == f"band:{one.key}"]  # one run: no band
    assert _by_gid(lines, f"mean:{one.key}").get_color() == CASE_COLOURS["hand_learn"]
    colours = {line.get_gid(): line.get_color() for line in lines if line.get_gid()}
    for gid, colour in colours.items():  # every case keeps its colour in every panel
        if gid.startswith("mean:"):
            assert colour == CASE_COLOURS[gid.split(":")[1].split(" ")[0]]
    _no_overlap(fig)


def test_fig3_by_case_tells_variants_apart_by_style(variants: Path) -> None:
    groups = analyse(variants, by="case").groups
    fig = fitness_figure(groups, by="case")
    visible = [ax for ax in fig.axes if ax.get_visible()]
    assert len(visible) == 3  # evolve_learn, hand_learn, hand_fixed
    evolve = [line for line in visible[0].get_lines() if str(line.get_gid()).startswith("mean:")]
    assert len(evolve) == 2 and evolve[0].get_linestyle() != evolve[1].get_linestyle()
    assert not [line for line in _lines(fig) if str(line.get_gid()).startswith("best:")]
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "structure.search=exact" in legend and "defaults" in legend
    _no_overlap(fig)


def test_many_variants_stay_readable(tmp_path: Path) -> None:
    """16 variants of one case: small multiples of at most 4 a row, a bounded figure."""
    for i, seed in itertools.product(range(16), range(2)):
        make_run(tmp_path, "hand_fixed", seed, {"structure.candidates": 21 + i}, shift=0.01 * i)
    groups = make_groups(load(tmp_path), [])
    fig = fitness_figure(groups)
    assert len([ax for ax in fig.axes if ax.get_visible()]) == 16
    assert fig.get_figwidth() <= 20 and len({ax.get_position().x0 for ax in fig.axes}) <= 4
    _no_overlap(fig)


# --------------------------------------------------------------------------- final fitness


def test_final_figure_draws_every_seed_and_the_interval(variants: Path) -> None:
    groups = analyse(variants).groups
    fig = final_figure(groups)
    ax = fig.axes[0]
    for g in groups:
        dots = _by_gid(ax.collections, f"seeds:{g.key}")
        np.testing.assert_allclose(np.sort(dots.get_offsets()[:, 0]), np.sort(g.final()))
        mean = _by_gid(ax.get_lines(), f"mean:{g.key}")
        assert mean.get_xdata()[0] == pytest.approx(g.final().mean())
        assert mean.get_color() == CASE_COLOURS[g.case]
        ci = [line for line in ax.get_lines() if line.get_gid() == f"ci:{g.key}"]
        if g.n == 1:
            assert not ci
        else:
            np.testing.assert_allclose(ci[0].get_xdata(), bootstrap_ci(g.final()))
    texts = [t.get_text() for t in ax.texts]
    assert any("(1 run: no CI)" in t for t in texts)
    _no_overlap(fig)


# --------------------------------------------------------------------------- structures


def test_structures_heatmap_counts_final_generation_robots(groups) -> None:
    fig = structures_figure(groups, lifting.TASK)
    panels = {ax.get_gid(): ax for ax in fig.axes if ax.get_gid()}
    el, hl = _key(groups, "evolve_learn"), _key(groups, "hand_learn")
    assert set(panels) == {f"structure:{el}", f"structure:{hl}", "structure:hand"}
    panels["structure:evolve_learn"] = panels[f"structure:{el}"]
    # evolve_learn: 3 seeds x 2 trials x 3 robots = 18 final structures, 3 of them SWAP.
    expected = np.eye(5)
    expected[:2, :2] = [[15 / 18, 3 / 18], [3 / 18, 15 / 18]]
    np.testing.assert_allclose(panels["structure:evolve_learn"].images[0].get_array(), expected)
    np.testing.assert_allclose(panels["structure:hand"].images[0].get_array(), np.eye(5))
    assert [t.get_text() for t in panels["structure:hand"].get_xticklabels()] == HAND
    assert "most common (83 %): St>SD>HU>DGF>PM" in panels["structure:evolve_learn"].get_title()


def test_structures_for_any_number_of_behaviours_wrap_into_rows(groups) -> None:
    """A task of 7 behaviours: columns in its hand order, at most 4 panels a row."""
    names = ("A", "B", "C", "D", "E", "F", "Gee")
    task = dataclasses.replace(
        lifting.TASK, behaviours=names, hand_order=names[::-1], presentation=Presentation()
    )
    template = groups[0]
    many = []
    for i in range(8):
        g = dataclasses.replace(template, variant=f"v{i}", label=f"v{i}", same_as=None)
        order = list(names)
        order[0], order[i % 7] = order[i % 7], order[0]
        g.structures = pd.Series({">".join(order): 10, ">".join(names[::-1]): 30})
        many.append(g)
    fig = structures_figure(many, task)
    panels = [ax for ax in fig.axes if str(ax.get_gid()).startswith("structure:")]
    assert len(panels) == 9
    assert [t.get_text() for t in panels[-1].get_xticklabels()] == list(names[::-1])
    assert len({round(ax.get_position().x0, 3) for ax in panels}) <= 4
    assert len({round(ax.get_position().y0, 3) for ax in panels}) == 3  # 4 + 4 + 1
    assert fig.get_figwidth() < 30
    share = panels[0].images[0].get_array()
    assert share.shape == (7, 7) and share[:, 0].sum() == pytest.approx(1.0)
    # v0: 10 robots A>B>...>Gee, 30 robots Gee>...>A; columns in the hand order Gee, F, ..., A
    assert share[0, 0] == pytest.approx(0.75) and share[0, 6] == pytest.approx(0.25)


# --------------------------------------------------------------------------- mutation


def test_mutation_rates_only_for_evolving_cases(groups) -> None:
    fig = mutation_figure(groups)
    for ax, column in zip(fig.axes[:2], ("p_hard", "p_soft"), strict=True):
        el = _key(groups, "evolve_learn")
        gids = {line.get_gid() for line in ax.get_lines()}
        assert gids == {f"{column}:{el}", f"mutation_off:{OFF}"}
        line = _by_gid(ax.get_lines(), f"{column}:{el}")
        np.testing.assert_allclose(line.get_ydata(), _matrix("evolve_learn", column).mean(axis=0))
    _no_overlap(fig)


# --------------------------------------------------------------------------- saving


@pytest.mark.parametrize("which", ["tree", "variants"])
def test_saving_lays_out_once_as_savefig_tight_does(which: str, request, tmp_path: Path) -> None:
    """draw.save and draw.png_bytes solve the layout once (draw.lay_out) and save with that
    bounding box: the PNG is, byte for byte, what savefig(bbox_inches="tight") writes of the
    same figure; the SVG has the same texts and shapes, the layout engine is gone after it."""
    import io
    import re

    import matplotlib

    from coevo.analysis import draw

    analysis = analyse(request.getfixturevalue(which))
    ours, theirs = build_figures(analysis), build_figures(analysis)
    for (name, _, fig), (_, _, same) in zip(ours, theirs, strict=True):
        draw.save(fig, tmp_path, name, dpi=40)
        assert fig.get_layout_engine() is None
        reference = io.BytesIO()
        same.savefig(reference, format="png", dpi=40, bbox_inches="tight", **draw.PNG)
        assert (tmp_path / f"{name}.png").read_bytes() == reference.getvalue(), name
        svg = io.BytesIO()
        with matplotlib.rc_context({"svg.hashsalt": "coevo", "svg.fonttype": "none"}):
            same.savefig(svg, format="svg", metadata={"Date": None}, bbox_inches="tight")

        def content(text: str) -> list[str]:  # the elements and every text, not positions
            return re.findall(r"<(\w+)", text) + re.findall(r">([^<]+)</text>", text)

        assert content((tmp_path / f"{name}.svg").read_text()) == content(svg.getvalue().decode())
        again = build_figures(analysis)[[n for n, _, _ in ours].index(name)][2]
        assert draw.png_bytes(again, dpi=40) == reference.getvalue(), name
