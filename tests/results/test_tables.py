"""A run's tables as Parquet: the schema pandas writes, strings dictionary-encoded only, a value
that does not apply null, and the run's identity first in every table, one type a column."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
from conftest import TINY, numeric_versions

from coevo.cli import main
from coevo.config import compose, config_hash, group_hash
from coevo.results import dump_yaml, tables


def test_tables_are_written_as_pandas_writes_them(tmp_path: Path) -> None:
    columns = {
        "case": np.full(3, "hand_fixed", dtype=object),
        "seed": np.array([0, 0, 0], np.int64),
        "name": np.array(["A>B", "é>Ω", ""]),
        "x": np.array([1.5, 2.5, -0.0]),
        "flag": np.array([True, False, True]),
        "small": np.array([1, -2, 3], np.int32),
        "episode_reward": np.arange(6, dtype=float).reshape(3, 2),
    }
    tables.write_parquet(tables.arrow_table(columns), tmp_path / "a.parquet")
    frame = pd.DataFrame({k: list(v) if v.ndim == 2 else v for k, v in columns.items()})
    frame.to_parquet(tmp_path / "b.parquet", index=False)
    a, b = pd.read_parquet(tmp_path / "a.parquet"), pd.read_parquet(tmp_path / "b.parquet")
    pd.testing.assert_frame_equal(a, b)
    schema_a = pq.read_schema(tmp_path / "a.parquet").remove_metadata()
    assert schema_a.equals(pq.read_schema(tmp_path / "b.parquet").remove_metadata())
    assert [list(r) for r in a["episode_reward"]] == [[0.0, 1.0], [2.0, 3.0], [4.0, 5.0]]
    meta = pq.ParquetFile(tmp_path / "a.parquet").metadata.row_group(0)
    dictionary = {
        meta.column(i).path_in_schema: "RLE_DICTIONARY" in meta.column(i).encodings
        for i in range(meta.num_columns)
    }  # only the string columns are dictionary-encoded (trying the floats costs half a write)
    assert dictionary["case"] and dictionary["name"] and not dictionary["x"]
    assert not dictionary["seed"] and not dictionary["episode_reward.list.element"]


def test_a_value_that_does_not_apply_is_null_not_nan(tmp_path: Path) -> None:
    columns = {"p_hard": np.array([0.2, np.nan, np.nan]), "fitness": np.array([1.0, 2.0, 3.0])}
    tables.write_parquet(tables.arrow_table(columns), tmp_path / "t.parquet")
    read = pq.read_table(tmp_path / "t.parquet")
    assert read["p_hard"].null_count == 2 and read["fitness"].null_count == 0
    assert read["p_hard"].to_pylist() == [0.2, None, None]
    assert pd.read_parquet(tmp_path / "t.parquet")["p_hard"].isna().sum() == 2  # NaN in pandas


def test_every_table_starts_with_the_runs_identity() -> None:
    config = compose(["case=hand_learn", "seed=7", "ga.trials=5"])
    who = tables.identity(config, "ga.trials=5")
    assert who == ("lifting", "hand_learn", "ga.trials=5", 7, group_hash(config),
                   config_hash(config))  # fmt: skip
    assert group_hash(config) == group_hash({**config, "seed": 8}) != config_hash(config)
    table = tables.identify({"case": np.full(2, "stale"), "x": np.array([1.0, 2.0])}, who)
    assert list(table) == [*tables.IDENTITY, "x"]
    assert table["seed"].dtype == np.int64 and list(table["case"]) == ["hand_learn"] * 2
    assert tables.identity(config, None).variant == ""


def test_yaml_is_the_text_pyyaml_writes() -> None:
    import yaml

    configs = [compose(["case=evolve_learn"]), compose(["case=hand_fixed", "simulator=navigation"])]
    for data in [*configs, ["ga.trials=7", "x='a: b'"], {"é": [1.5, None]}]:
        assert dump_yaml(data) == yaml.safe_dump(data, sort_keys=False)


def test_the_manifest_records_the_versions_that_shape_the_numbers(tmp_path: Path) -> None:
    assert main(["run", "case=hand_fixed", *TINY, "--out", str(tmp_path), "-q"]) == 0
    (path,) = tmp_path.rglob("manifest.json")
    versions = json.loads(path.read_text())["versions"]
    assert versions == numeric_versions()
    assert list(versions) == ["python", "numpy", "numba", "llvmlite", "scipy", "pandas", "pyarrow"]
