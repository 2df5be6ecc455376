"""Results any Parquet reader can trust without coevo (docs/results.md): a glob over the tree never
meets a run outside its folder, at any step of writing a new run or swapping in a redo; the
DuckDB and polars queries of the docs give the numbers of ``coevo plot``'s summary."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from coevo.cli import app
from coevo.results import durable, state

runner = CliRunner()
TINY = ["ga.generations=3", "ga.trials=6", "ga.population=4", "ga.episodes=3",
        "ga.fitness_episodes=2", "simulator.steps=15"]  # fmt: skip
DOCS = Path(__file__).resolve().parents[2] / "docs" / "results.md"


def invoke(*args) -> None:
    r = runner.invoke(app, [str(a) for a in args])
    assert r.exit_code == 0, r.output


def visible(out: Path) -> list[str]:
    """What ``**/*.parquet`` matches below ``out`` (DuckDB's and polars' globs enter hidden
    folders too), relative."""
    return sorted(p.relative_to(out).as_posix() for p in out.rglob("*.parquet"))


@pytest.mark.parametrize("exchange", [True, False], ids=["rename-exchange", "two-renames"])
def test_no_glob_meets_a_run_outside_its_folder_at_any_step(tmp_path, monkeypatch, exchange):
    """After every rename of a new run and of a redo, every table a glob finds is in a run folder
    (no hidden segment) and no run folder shows a table twice."""
    if not exchange:
        monkeypatch.setattr(durable, "_exchange", lambda a, b: False)  # e.g. NFS
    seen: list[list[str]] = []
    for name in ("rename", "replace"):
        real = getattr(os, name)

        def spy(a, b, *rest, real=real, **kw):
            real(a, b, *rest, **kw)
            seen.append(visible(tmp_path))

        monkeypatch.setattr(os, name, spy)
    invoke("run", "case=hand_fixed", *TINY, "--out", tmp_path, "-q")
    invoke("run", "case=hand_fixed", *TINY, "--out", tmp_path, "-q", "--force")  # a redo
    monkeypatch.undo()
    assert seen and [f.split("/")[-1] for f in seen[-1]] == [
        f"{t}.parquet" for t in ("generations", "trajectory", "trials")
    ]
    for files in seen:
        assert all(not re.search(r"(^|/)\.", f) for f in files), files
        assert len(files) == len(set(files)) <= 3, files


def test_a_crash_between_the_swap_and_the_naming_is_mended(tmp_path):
    invoke("run", "case=hand_fixed", *TINY, "--out", tmp_path, "-q")
    (folder,) = [m.parent for m in tmp_path.rglob("manifest.json")]
    state.hide(folder)  # as a crash right after the swap leaves it
    assert visible(tmp_path) == []
    state.recover(folder, tmp_path / ".coevo" / "staging" / "none")
    assert len(visible(tmp_path)) == 3


# --------------------------------------------------------------------------- the docs' queries


@pytest.fixture(scope="module")
def tree(tmp_path_factory) -> Path:
    """Two tasks, the four cases, a variant; plotted. A leftover staging folder holds a run that
    is not finished."""
    out = tmp_path_factory.mktemp("readers")
    invoke("sweep", "seeds=0-1", *TINY, "--out", out, "-q", "-j", "1")
    invoke("sweep", "case=evolve_learn", "seeds=0-1", "structure.search=exact", *TINY,
           "--out", out, "-q", "-j", "1")  # fmt: skip
    invoke("sweep", "simulator=navigation", "case=hand_fixed,evolve_fixed", "seeds=0-1", *TINY,
           "--out", out, "-q", "-j", "1")  # fmt: skip
    invoke("plot", out)
    unfinished = out / ".coevo" / "staging" / "0123456789abcdef0123"
    unfinished.mkdir(parents=True)
    any_run = next(out.rglob("generations.parquet"))
    (unfinished / "generations.parquet.part").write_bytes(any_run.read_bytes())
    return out


def query(language: str) -> str:
    """The query of the docs page in a fenced block tagged ``<language> fig3-final``."""
    text = DOCS.read_text()
    found = re.search(rf"```{language} fig3-final\n(.*?)```", text, re.S)
    assert found, f"no ```{language} fig3-final block in {DOCS}"
    return found.group(1)


def summary(tree: Path) -> pd.DataFrame:
    table = pd.read_csv(tree / "figures" / "summary.csv", keep_default_na=False)
    return table.set_index(["task", "case", "variant"])[["seeds", "final_mean"]].sort_index()


def test_duckdb_gives_the_final_fitness_of_the_summary(tree: Path) -> None:
    duckdb = pytest.importorskip("duckdb")
    sql = query("sql").replace("'outputs/", f"'{tree.as_posix()}/")
    got = duckdb.sql(sql).df().set_index(["task", "case", "variant"]).sort_index()
    want = summary(tree)
    assert list(got.index) == list(want.index)
    assert (got["seeds"].to_numpy() == want["seeds"].to_numpy()).all()
    pd.testing.assert_series_equal(got["final_mean"], want["final_mean"], rtol=1e-12)


def test_polars_gives_the_final_fitness_of_the_summary(tree: Path) -> None:
    pl = pytest.importorskip("polars")
    code = query("python").replace('"outputs/', f'"{tree.as_posix()}/')
    scope: dict = {}
    exec(code, scope)  # the docs' snippet, as written, defines `final`
    got = scope["final"].to_pandas().set_index(["task", "case", "variant"]).sort_index()
    assert isinstance(scope["final"], pl.DataFrame)
    want = summary(tree)
    assert list(got.index) == list(want.index)
    pd.testing.assert_series_equal(got["final_mean"], want["final_mean"], rtol=1e-12)


def test_every_table_has_one_type_for_each_identity_column(tree: Path) -> None:
    import pyarrow.parquet as pq

    for name in ("generations", "trials", "trajectory"):
        types = {
            json.dumps([str(f.type) for f in pq.read_schema(p) if f.name in IDENTITY])
            for p in tree.rglob(f"{name}.parquet")
        }
        assert len(types) == 1, (name, types)
        text = ["large_string"] * 3  # Arrow's string with 64-bit offsets (VARCHAR in DuckDB)
        assert json.loads(types.pop()) == [*text, "int64", *text[:2]]


IDENTITY = ("task", "case", "variant", "seed", "group_hash", "config_hash")
