"""A run process stays lean (issue 11): no pandas and no scipy.linalg (numba's BLAS probe) in
``coevo run``, one Hydra initialisation for a config and its case's defaults, tables written from
their columns with the schema and values pandas wrote."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from coevo import results
from coevo.config import compose_many, compose_with_defaults, to_dict


def test_a_run_imports_no_pandas_scipy_linalg_pydantic_or_omegaconf(
    tmp_path: Path, small_overrides
) -> None:
    """A run needs none of them: not pandas (tables from columns), not scipy.linalg (numba's
    BLAS probe), not pydantic (typer's coercion, coevo._typer), not OmegaConf (once its config
    is in the composition cache: the second run)."""
    code = (  # entry() leaves without the interpreter's teardown, after the atexit handlers
        "import atexit, sys\nfrom coevo.cli import entry\n"
        "heavy = ('pandas', 'scipy.linalg', 'pydantic', 'omegaconf')\n"
        "atexit.register(lambda: print([m for m in heavy if m in sys.modules]))\n"
        f"sys.argv = ['coevo', 'run', 'case=evolve_learn', *{list(small_overrides)!r}, "
        f"'--out', {str(tmp_path / 'out')!r}, '-q', '--force']\n"
        "entry()\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "COEVO_COMPOSE_CACHE"}  # the cache on
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    seen = []
    for _ in range(2):  # composed by Hydra and kept, then read from the cache
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
        assert done.returncode == 0, done.stderr
        seen.append(done.stdout.strip().splitlines()[-1])
    assert seen == ["['omegaconf']", "[]"], seen
    assert list(tmp_path.rglob("manifest.json"))


def test_the_defaults_come_with_the_configs() -> None:
    lists = [["case=hand_fixed", "seed=3"], ["case=evolve_learn", "ga.trials=7"]]
    configs, defaults = compose_with_defaults(lists)
    assert [to_dict(c) for c in configs] == [to_dict(c) for c in compose_many(lists)]
    want = compose_many([["case=hand_fixed"], ["case=evolve_learn"]])
    assert set(defaults) == {("hand_fixed", "lifting"), ("evolve_learn", "lifting")}
    got = defaults[("evolve_learn", "lifting")]
    assert got == to_dict(want[1]) and got["ga"]["trials"] != 7  # the case's, not the run's
    taken = defaults[("hand_fixed", "lifting")]  # reused from the run: all but the seed equal
    assert {**taken, "seed": 0} == to_dict(want[0])


def test_tables_are_written_as_pandas_wrote_them(tmp_path: Path) -> None:
    columns = {
        "case": np.full(3, "hand_fixed", dtype=object),
        "seed": np.array([0, 0, 0], np.int64),
        "name": np.array(["A>B", "é>Ω", ""]),
        "x": np.array([1.5, np.nan, -0.0]),
        "flag": np.array([True, False, True]),
        "small": np.array([1, -2, 3], np.int32),
        "episode_reward": np.arange(6, dtype=float).reshape(3, 2),
    }
    results.write_parquet(results.arrow_table(columns), tmp_path / "a.parquet")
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


def test_yaml_is_the_text_pyyaml_writes() -> None:
    import yaml

    configs = compose_many([["case=evolve_learn"], ["case=hand_fixed", "simulator=navigation"]])
    for data in [*(to_dict(c) for c in configs), ["ga.trials=7", "x='a: b'"], {"é": [1.5, None]}]:
        assert results.dump_yaml(data) == yaml.safe_dump(data, sort_keys=False)


def test_cached_compositions_equal_fresh_ones(tmp_path: Path, monkeypatch) -> None:
    from coevo import config

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.delenv("COEVO_COMPOSE_CACHE")  # the suite runs with it off
    lists = [
        ["case=hand_learn", "ga.trials=7"],
        ["case=evolve_fixed", "simulator=navigation", "seed=4"],
        ["structure.order=[Stop,SlowDown,HurryUp,DontGoFast,PushMore]", "case=evolve_fixed"],
    ]
    first, d1 = compose_with_defaults(lists)  # composed by Hydra, then kept
    assert len(list((tmp_path / "coevo" / "compose").glob("*.json"))) == len(lists) + 3
    monkeypatch.setattr("hydra.compose", None)  # a second call must not need Hydra
    again, d2 = compose_with_defaults(lists)
    assert [to_dict(c) for c in again] == [to_dict(c) for c in first] and d1 == d2
    plain, d3 = compose_with_defaults(lists, plain=True)  # as dicts, as `coevo run` takes them
    assert all(type(c) is dict for c in plain) and plain == [to_dict(c) for c in first]
    assert d3 == d1
    monkeypatch.setenv("COEVO_COMPOSE_CACHE", "0")  # off: composed again (and Hydra is gone)
    try:
        compose_with_defaults(lists)
    except Exception as exc:  # Hydra was replaced by None above
        assert "NoneType" in str(exc) or isinstance(exc, TypeError | ImportError)
    else:
        raise AssertionError("COEVO_COMPOSE_CACHE=0 still read the cache")
    monkeypatch.delenv("COEVO_COMPOSE_CACHE")
    assert config._entry(["ga.trials=${ga.episodes}"]) is None  # interpolations: never kept
    sweep_words = ["seeds=0-2", "case=hand_fixed,hand_learn"]
    from coevo.sweep import expand

    runs = expand(sweep_words)  # expanded by Hydra's parser, then kept
    assert expand(sweep_words) == runs and len(runs) == 6


def test_a_changed_conf_file_is_composed_again(tmp_path: Path, monkeypatch) -> None:
    import shutil

    from coevo import config

    conf = tmp_path / "conf"
    shutil.copytree(config.conf_dir(), conf)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.delenv("COEVO_COMPOSE_CACHE")
    monkeypatch.setattr(config, "conf_dir", lambda: conf)
    monkeypatch.setattr(config, "_SOURCES", None)
    assert to_dict(compose_many([["case=hand_fixed"]])[0])["ga"]["trials"] == 100
    yaml = conf / "ga" / "paper.yaml"
    yaml.write_text(yaml.read_text().replace("trials: 100", "trials: 90"))
    monkeypatch.setattr(config, "_SOURCES", None)  # a new process sees the new files
    assert to_dict(compose_many([["case=hand_fixed"]])[0])["ga"]["trials"] == 90


def test_the_console_script_stops_its_workers_and_runs_atexit(tmp_path: Path) -> None:
    """entry() leaves without the interpreter's teardown, but as the interpreter does the rest:
    joblib's executor stops its workers (threading's exit hooks; idle ones after a command that
    succeeded, at once), atexit handlers run, the exit code is the command's."""
    code = (
        "import atexit, os, sys\nfrom coevo.cli import entry\n"
        "def bye():\n"
        "    from joblib.externals.loky import process_executor as pe, reusable_executor as re\n"
        "    print('workers stopped' if pe._global_shutdown else 'workers left', flush=True)\n"
        "    print('killed' if re._executor._flags.kill_workers else 'waited', flush=True)\n"
        "atexit.register(bye)\n"
        "sys.argv = ['coevo', 'sweep', 'seeds=0-1', 'ga.generations=1', 'ga.trials=4',\n"
        "            'ga.population=4', 'ga.episodes=2', 'ga.fitness_episodes=1',\n"
        f"            'simulator.steps=5', '--jobs', '2', '-q', '--out', {str(tmp_path)!r}]\n"
        "entry()\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    # idle after a command that succeeded: stopped at once, not each left to tear down numba
    assert done.stdout.strip().splitlines()[-2:] == ["workers stopped", "killed"], done.stdout
    bad = subprocess.run(
        [sys.executable, "-c", "from coevo.cli import entry; import sys; "
         "sys.argv = ['coevo', 'run', 'case=nope']; entry()"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1, bad.stderr


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs Linux's /dev/full")
def test_output_to_a_full_disk_is_one_line_not_a_traceback() -> None:
    for args in (["--version"], ["run", "case=hand_fixed", "--cfg"]):
        with open("/dev/full", "w") as full:
            done = subprocess.run(
                [sys.executable, "-m", "coevo.cli", *args], stdout=full, stderr=subprocess.PIPE,
                text=True,
            )  # fmt: skip
        assert done.returncode == 1, done.stderr
        assert done.stderr.strip().splitlines() == ["error: cannot go on: No space left on device"]
