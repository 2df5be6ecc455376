"""Run folders: deterministic names, status from the manifest, atomic writes."""

from __future__ import annotations

from pathlib import Path

import pytest

from coevo import code_digest, results
from coevo.config import compose, config_hash, to_dict


def test_folders_are_named_from_the_resolved_config():
    default = to_dict(compose(["case=evolve_learn"]))
    assert results.variant(default, default) is None
    assert results.run_dir("out", "hand_fixed", 3) == Path("out/hand_fixed/seed=3")
    # an override that restates a default names no variant; the order of overrides is irrelevant
    same = to_dict(compose(["ga.generations=40", "seed=4"]))
    assert results.variant(same, default) is None
    a = to_dict(compose(["ga.trials=5", "structure.search=exact"]))
    b = to_dict(compose(["structure.search=exact", "ga.trials=0005"]))
    assert results.variant(a, default) == results.variant(b, default)
    assert results.variant(a, default) == "ga.trials=5,structure.search=exact"
    order = to_dict(compose(["structure.order=[PushMore,Stop,SlowDown,HurryUp,DontGoFast]"]))
    assert results.variant(order, default) == (
        "structure.order=[PushMore,Stop,SlowDown,HurryUp,DontGoFast]"
    )
    many = [
        "ga.adapt.eta=0.5",
        "ga.trials=7",
        "ga.elites=1",
        "ga.p_hard=0.01",
        "ga.p_soft=0.02",
        "structure.candidates=7",
        "structure.alpha0=0.05",
        "ga.soft_scale=0.2",
        "seed=1",
    ]
    long = to_dict(compose(many))
    name = results.variant(long, default)
    assert len(name) <= 120 and "/" not in name and ".." in name  # a readable head and a hash


def test_status_follows_the_manifest(tmp_path):
    cfg = to_dict(compose(["ga.generations=2"]))
    h = config_hash(cfg)
    path = tmp_path / "run"
    assert results.status(path, h) == "absent"
    results.prepare(path, cfg, ["ga.generations=2"])
    assert results.status(path, h) == "incomplete"
    assert results.status(path, "another") == "mismatch"  # config.yaml says otherwise
    results.mark_failed(path, "boom", [])
    assert results.status(path, h) == "failed"
    manifest = {"status": "complete", "config_hash": h, "code_digest": code_digest()}
    results.write_json(path / results.MANIFEST, manifest)
    assert results.status(path, h) == "complete"
    assert results.status(path, "another") == "mismatch"
    # the same config made by other coevo code is stale: its numbers may differ, so it is redone
    results.write_json(path / results.MANIFEST, {**manifest, "code_digest": "0" * 12})
    assert results.status(path, h) == "stale"
    results.prepare(path, cfg, [])  # claiming the folder again removes the old markers
    assert results.status(path, h) == "incomplete"
    assert not (path / results.FAILED).exists()


def test_atomic_write_leaves_no_temporary_file(tmp_path):
    results.write_text(tmp_path / "a.txt", "hello")
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]
    (tmp_path / ".trials.parquet.tmp-123").write_text("half")
    results.prepare(tmp_path, {"case": "x"}, [])
    assert not list(tmp_path.glob(".*.tmp-*"))


def test_find_runs_separates_complete_from_others(tmp_path):
    for name, complete in (("a/seed=0", True), ("a/seed=1", False), ("b/x/seed=0", True)):
        path = tmp_path / name
        results.prepare(path, {"case": name[0], "seed": 0}, [])
        if complete:
            results.write_json(path / results.MANIFEST, {"status": "complete", "config_hash": "h"})
    complete, other = results.find_runs(tmp_path)
    assert [r.path.relative_to(tmp_path).as_posix() for r in complete] == ["a/seed=0", "b/x/seed=0"]
    assert [p.relative_to(tmp_path).as_posix() for p in other] == ["a/seed=1"]


def test_check_writable_creates_nothing(tmp_path):
    results.check_writable(tmp_path / "a" / "b")
    assert list(tmp_path.iterdir()) == []
    (tmp_path / "file").write_text("x")
    with pytest.raises(results.ResultsError, match="is not a folder"):
        results.check_writable(tmp_path / "file" / "out")
