"""Run folders: deterministic names, status from the manifest, atomic writes."""

from __future__ import annotations

from pathlib import Path

from coevo import results
from coevo.config import compose, config_hash, to_dict


def test_run_dir_is_deterministic_and_readable():
    assert results.run_dir("out", "hand_fixed", 3) == Path("out/hand_fixed/seed=3")
    a = results.run_dir(
        "o",
        "evolve_learn",
        1,
        ["case=evolve_learn", "seed=1", "ga.trials=5", "structure.search=exact"],
    )
    b = results.run_dir("o", "evolve_learn", 1, ["structure.search=exact", "ga.trials=5"])
    assert a == b == Path("o/evolve_learn/ga.trials=5,structure.search=exact/seed=1")
    long = results.variant([f"structure.order=[{'Stop,' * 40}]"])
    assert len(long) <= 120 and "/" not in long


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
    results.write_json(path / results.MANIFEST, {"status": "complete", "config_hash": h})
    assert results.status(path, h) == "complete"
    assert results.status(path, "another") == "mismatch"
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
