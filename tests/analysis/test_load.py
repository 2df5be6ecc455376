"""coevo.load: tidy frames of a tree (runs, lazily read tables with variant and config_hash),
what is skipped and why, --where filters, and a cheap ``import coevo``."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
import yaml
from synthetic_runs import BASE, MEANS, G, add_damage, make_run, make_tree

import coevo
from coevo.analysis import AnalysisError
from coevo.analysis.load import IDENTITY, load
from coevo.config import config_hash


@pytest.fixture(scope="module")
def tree(tmp_path_factory) -> Path:
    root = make_tree(tmp_path_factory.mktemp("results"))
    make_run(root, "hand_learn", 0, {"structure.search": "exact"}, shift=0.1)
    add_damage(root)
    return root


@pytest.fixture(scope="module")
def results(tree: Path):
    return load(tree)


def test_runs_frame_has_identity_config_and_manifest(results) -> None:
    runs = results.runs
    assert list(runs.columns[: len(IDENTITY)]) == list(IDENTITY)
    assert len(runs) == 9  # 8 at the defaults, 1 exact; the 3 damaged folders are skipped
    for key in ("simulator.name", "ga.p_hard", "ga.adapt.eta", "structure.search", "path"):
        assert key in runs.columns
    for key in ("code_digest", "coevo_version", "seconds", "kernel_seconds", "robot_steps"):
        assert key in runs.columns
    assert (runs["task"] == runs["simulator.name"]).all() and set(runs["task"]) == {"lifting"}
    assert runs["ga.generations"].unique().tolist() == [G]
    assert runs["structure.order"].iloc[0] == tuple(
        ["Stop", "SlowDown", "HurryUp", "DontGoFast", "PushMore"]
    )
    # sorted by case in the paper's order, defaults first, then seed
    assert runs["case"].tolist() == ["evolve_learn"] * 3 + ["hand_learn"] * 3 + ["hand_fixed"] * 3
    hand_learn = runs[runs["case"] == "hand_learn"]
    # the variant names what differs from the paper's defaults, as the run folder does
    assert hand_learn["variant"].tolist() == [BASE, BASE, f"{BASE},structure.search=exact"]
    assert hand_learn["seed"].tolist() == [0, 1, 0]


def test_variant_is_the_writers_folder_segment(results) -> None:
    """Derived from config.yaml as the writer names the folder (against the case's defaults), so
    every run's variant is its folder's name between case and seed."""
    for row in results.runs.itertuples(index=False):
        path = Path(row.path)
        assert path.name == f"seed={row.seed}" and path.parent.parent.name == row.case
        assert path.parent.name == row.variant


def test_config_hash_joins_tables_to_runs(results) -> None:
    gens = results.generations
    assert list(gens.columns[: len(IDENTITY)]) == list(IDENTITY)
    assert len(gens) == 9 * G
    assert not gens.duplicated(["config_hash", "generation"]).any()
    joined = gens.merge(results.runs[["config_hash", "structure.search"]], on="config_hash")
    exact = joined[joined["structure.search"] == "exact"]
    np.testing.assert_allclose(exact["fitness_mean"], np.array(MEANS["hand_learn"][0]) + 0.1)
    assert set(exact["variant"]) == {f"{BASE},structure.search=exact"}
    for row in results.runs.itertuples(index=False):
        run = results.config(row.config_hash)
        assert config_hash(run) == row.config_hash  # the manifest's hash is the config's
    traj = results.trajectory
    assert len(traj) == 9 * 15 and "controlling" in traj.columns
    small = results.table("trials", columns=["generation", "structure_r0"])
    assert list(small.columns) == [*IDENTITY, "label", "generation", "structure_r0"]


def test_the_runs_frame_names_every_tables_identity(tmp_path: Path) -> None:
    """A table whose file carries a wrong identity (a sweep of coevo before 0.2 wrote an empty
    variant) reads with the run's: groupby on the identity never merges two variants."""
    path = make_run(tmp_path, "hand_fixed", 0, {"structure.search": "exact"})
    gens = pd.read_parquet(path / "generations.parquet")
    gens.insert(2, "variant", "")
    gens.insert(3, "config_hash", "abc")
    gens.to_parquet(path / "generations.parquet", index=False)
    r = load(tmp_path)
    table = r.generations
    assert list(table.columns[: len(IDENTITY)]) == list(IDENTITY)
    assert set(table["variant"]) == set(r.runs["variant"]) != {""}
    assert set(table["config_hash"]) == set(r.runs["config_hash"])
    assert list(table.columns).count("variant") == 1 and table["seed"].dtype == np.int64


def test_manifest_variant_wins(tmp_path: Path) -> None:
    import json

    path = make_run(tmp_path, "hand_fixed", 0)
    manifest = json.loads((path / "manifest.json").read_text())
    (path / "manifest.json").write_text(json.dumps({**manifest, "variant": "folded"}))
    assert load(tmp_path).runs["variant"].tolist() == ["folded"]


def test_skipped_runs_one_line_each(results) -> None:
    text = "\n".join(results.warnings)
    assert len(results.warnings) == 3 and all("\n" not in w for w in results.warnings)
    assert "seed=7: trials.parquet is unreadable" in text
    assert "seed=8: incomplete (no manifest.json)" in text
    assert "seed=9: failed (RuntimeError: boom more)" in text


def test_duplicate_runs_in_two_sweeps_count_once(tmp_path: Path) -> None:
    make_run(tmp_path / "a", "hand_fixed", 0)
    make_run(tmp_path / "a", "hand_fixed", 1)
    make_run(tmp_path / "b", "hand_fixed", 0)
    res = load(tmp_path)
    assert res.runs["seed"].tolist() == [0, 1]
    assert len(res.warnings) == 1 and "duplicate of" in res.warnings[0]


def test_truncated_generations_are_skipped(tmp_path: Path) -> None:
    make_run(tmp_path, "hand_fixed", 0)
    short = make_run(tmp_path, "hand_fixed", 1)
    gens = pd.read_parquet(short / "generations.parquet")
    gens.iloc[:3].to_parquet(short / "generations.parquet", index=False)
    res = load(tmp_path)
    assert res.runs["seed"].tolist() == [0]
    assert "has 3 of 8 generations" in res.warnings[0]


@pytest.mark.parametrize(
    "make, message",
    [("missing", "does not exist"), ("empty", "no run folders"), ("corrupt", "no complete runs")],
)
def test_unusable_folders_are_one_line_errors(tmp_path: Path, make: str, message: str) -> None:
    root = tmp_path / "r"
    if make != "missing":
        root.mkdir()
    if make == "corrupt":
        run = make_run(root, "hand_fixed", 0)
        (run / "generations.parquet").write_bytes(b"PAR1 garbage")
    with pytest.raises(AnalysisError) as info:
        load(root)
    assert message in str(info.value) and "\n" not in str(info.value)
    if make == "corrupt":
        assert "generations.parquet is unreadable" in str(info.value)


def test_final_structures_of_the_last_generation(results) -> None:
    frame = results.final_structures()
    learning = results.runs[results.runs["structure.mode"] == "learned"]
    assert set(frame["config_hash"]) == set(learning["config_hash"])
    one = frame[frame["config_hash"] == learning["config_hash"].iloc[0]].set_index("structure")
    # 2 trials x 3 robots of generation 8: robot 0 of trial 1 has SWAP, the rest HAND
    assert one["robots"].to_dict() == {
        "SlowDown>Stop>HurryUp>DontGoFast>PushMore": 1,
        "Stop>SlowDown>HurryUp>DontGoFast>PushMore": 5,
    }


# --------------------------------------------------------------------------- --where


def test_where_filters_with_and(results) -> None:
    assert len(results.where("case=hand_learn")) == 3
    exact = results.where("case=hand_learn", "structure.search=exact")
    assert exact.runs["variant"].tolist() == [f"{BASE},structure.search=exact"]
    assert len(results.where("structure.candidates=20")) == 9  # an int written as in an override
    assert len(results.where("ga.p_hard=0.2", "seed=1")) == 3
    assert len(results.where("simulator.z_init=[2.0,3.0]")) == 9
    assert len(results.where("code_digest=synthetic", "task=lifting")) == 9
    assert len(results.where(f"variant={BASE}")) == 8
    sub = results.where("case=evolve_learn")
    assert len(sub.generations) == 3 * G  # tables follow the selection


@pytest.mark.parametrize(
    "condition, message",
    [
        ("structure.serch=exact", "unknown key 'structure.serch'; did you mean structure.search?"),
        ("nonsense=1", "unknown key 'nonsense'; keys: task, case"),
        ("structure.search", "--where takes KEY=VALUE"),
        ("structure.search=exakt", "matches no run (structure.search here: exact, stochastic)"),
    ],
)
def test_where_errors_are_one_line(results, condition: str, message: str) -> None:
    with pytest.raises(AnalysisError) as info:
        results.where(condition)
    assert message in str(info.value) and "\n" not in str(info.value)


# --------------------------------------------------------------------------- API


def test_coevo_load_is_lazy() -> None:
    code = (
        "import sys, coevo\n"
        "assert 'pandas' not in sys.modules and 'pyarrow' not in sys.modules\n"
        "from coevo.analysis.load import load\n"
        "assert coevo.load is load\n"
        "print('ok')\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.stdout.strip() == "ok", done.stderr
    with pytest.raises(AttributeError):
        coevo.nothing_here  # noqa: B018


def test_readme_analysis_runs(tree: Path) -> None:
    """The analysis lines of docs/results.md, on the synthetic tree."""
    r = coevo.load(tree)
    last = r.generations[r.generations["generation"] == r.generations["generation"].max()]
    final = last.merge(r.runs[["config_hash", "structure.search"]], on="config_hash")
    table = final.groupby(["case", "structure.search"])["fitness_mean"].agg(["mean", "count"])
    assert table.loc[("hand_learn", "exact"), "count"] == 1
    assert table.loc[("evolve_learn", "stochastic"), "mean"] == pytest.approx(0.5)
    assert pq.read_metadata(Path(r.runs["path"][0]) / "generations.parquet").num_rows == G
    config = yaml.safe_load((Path(r.runs["path"][0]) / "config.yaml").read_text())
    assert config["ga"]["fitness_episodes"] == 3


def test_run_columns_read_one_runs_numbers(tmp_path: Path) -> None:
    """Floats, integers as floats, nulls and a missing column as NaN; unreadable: one line."""
    from coevo.analysis.parquet import run_columns

    path = tmp_path / "t.parquet"
    pd.DataFrame({"a": [1.5, None, 2.5], "b": pd.array([1, None, 3], dtype="Int64")}).to_parquet(
        path, index=False
    )
    got = run_columns(path, ["a", "b", "c"])
    np.testing.assert_array_equal(got["a"], [1.5, np.nan, 2.5])
    np.testing.assert_array_equal(got["b"], [1.0, np.nan, 3.0])
    np.testing.assert_array_equal(got["c"], [np.nan] * 3)
    assert all(v.dtype == np.float64 for v in got.values())
    path.write_bytes(b"PAR1 garbage")
    with pytest.raises(AnalysisError, match=r"t\.parquet is unreadable"):
        run_columns(path, ["a"])


def test_group_structures_pool_the_runs_counts(tree: Path) -> None:
    """A group's structures are the sum over its runs of each run's final structures."""
    from coevo.analysis.parquet import final_structures
    from coevo.analysis.plot import analyse

    analysis = analyse(tree)
    learning = [g for g in analysis.groups if g.learn]
    assert learning
    for g in learning:
        runs = [final_structures(Path(p) / "trials.parquet", g.last) for p in g.runs["path"]]
        expected = pd.concat(runs).groupby(level=0).sum().sort_index()
        pd.testing.assert_series_equal(g.structures, expected, check_names=False)
        assert g.structures.sum() == sum(r.sum() for r in runs)
