"""Run folders: deterministic names, the state a folder is in, atomic writes, finding runs."""

from __future__ import annotations

from pathlib import Path

import pytest

from coevo import results
from coevo.config import compose, config_hash
from coevo.errors import ResultsError
from coevo.results import layout, state


def test_folders_are_named_from_the_resolved_config():
    default = compose(["case=evolve_learn"])
    assert results.variant(default, default) is None
    assert results.run_dir("out", "hand_fixed", 3) == Path("out/hand_fixed/seed=3")
    # an override that restates a default names no variant; the order of overrides is irrelevant
    same = compose(["ga.generations=40", "seed=4"])
    assert results.variant(same, default) is None
    a = compose(["ga.trials=5", "structure.search=exact"])
    b = compose(["structure.search=exact", "ga.trials=0005"])
    assert results.variant(a, default) == results.variant(b, default)
    assert results.variant(a, default) == "ga.trials=5,structure.search=exact"
    order = compose(["structure.order=[PushMore,Stop,SlowDown,HurryUp,DontGoFast]"])
    assert results.variant(order, default) == (
        "structure.order=[PushMore,Stop,SlowDown,HurryUp,DontGoFast]"
    )
    many = [
        "ga.adapt.eta=0.5", "ga.trials=7", "ga.elites=1", "ga.p_hard=0.01", "ga.p_soft=0.02",
        "structure.candidates=7", "structure.alpha0=0.05", "ga.soft_scale=0.2", "seed=1",
    ]  # fmt: skip
    name = results.variant(compose(many), default)
    assert len(name) <= 120 and "/" not in name and ".." in name  # a readable head and a hash


def test_status_follows_the_manifest(tmp_path):
    cfg = compose(["ga.generations=2"])
    h, code = config_hash(cfg), "abc"
    path = tmp_path / "run"
    assert results.status(path, h, code) == "absent"
    state.prepare(path, cfg, ["ga.generations=2"])
    assert results.status(path, h, code) == "incomplete"
    assert results.status(path, "another", code) == "mismatch"  # config.yaml says otherwise
    state.mark_failed(path, "boom", [])
    assert results.status(path, h, code) == "failed"
    manifest = {"status": "complete", "config_hash": h, "code_digest": code}
    results.write_json(path / results.MANIFEST, manifest)
    assert results.status(path, h, code) == "complete"
    assert results.status(path, "another", code) == "mismatch"
    # the same config made by other coevo code is stale: its numbers may differ, so it is redone
    assert results.status(path, h, "other code") == "stale"
    state.prepare(path, cfg, [])  # claiming the folder again removes the old markers
    assert results.status(path, h, code) == "incomplete"
    assert not (path / results.FAILED).exists()


def test_atomic_write_leaves_no_temporary_file(tmp_path):
    results.write_text(tmp_path / "a.txt", "hello")
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_find_runs_separates_complete_from_others(tmp_path):
    for name, complete in (("a/seed=0", True), ("a/seed=1", False), ("b/x/seed=0", True)):
        path = tmp_path / name
        state.prepare(path, {"case": name[0], "seed": 0}, [])
        if complete:
            results.write_json(path / results.MANIFEST, {"status": "complete", "config_hash": "h"})
    (tmp_path / ".coevo" / "staging" / "x").mkdir(parents=True)  # never searched
    state.prepare(tmp_path / ".coevo" / "staging" / "x", {"case": "a", "seed": 1}, [])
    found = results.find_runs(tmp_path)
    paths = [r.path.relative_to(tmp_path).as_posix() for r in found.complete]
    assert paths == ["a/seed=0", "b/x/seed=0"]
    assert [p.relative_to(tmp_path).as_posix() for p in found.other] == ["a/seed=1"]


def test_find_runs_follows_a_symbolic_link_once(tmp_path):
    real = tmp_path / "real" / "a" / "seed=0"
    state.prepare(real, {"case": "a", "seed": 0}, [])
    results.write_json(real / results.MANIFEST, {"status": "complete", "config_hash": "h"})
    tree = tmp_path / "tree"
    tree.mkdir()
    (tree / "linked").symlink_to(tmp_path / "real", target_is_directory=True)
    (tmp_path / "real" / "loop").symlink_to(tmp_path / "real", target_is_directory=True)
    assert [r.path.name for r in results.find_runs(tree).complete] == ["seed=0"]


def test_check_writable_creates_nothing(tmp_path):
    results.check_writable(tmp_path / "a" / "b")
    assert list(tmp_path.iterdir()) == []
    (tmp_path / "file").write_text("x")
    with pytest.raises(ResultsError, match="is not a folder"):
        results.check_writable(tmp_path / "file" / "out")


def test_staging_folders_are_one_a_run_folder_inside_the_tree(tmp_path):
    a = layout.staging_dir(tmp_path, tmp_path / "hand_fixed" / "seed=0")
    b = layout.staging_dir(tmp_path, tmp_path / "hand_fixed" / "seed=1")
    assert a != b and a.parent == b.parent == tmp_path / ".coevo" / "staging"
    assert layout.staging_dir(tmp_path, tmp_path / "hand_fixed" / "seed=0") == a


def test_legacy_leftovers_are_read_from_one_listing():
    path = Path("/x/hand_fixed/seed=3")
    names = [".seed=3.new-12", ".seed=3.old-9", ".seed=30.new-1", ".seed=3.lock", "seed=3"]
    assert [p.name for p in layout.legacy_leftovers(path, names)] == [
        ".seed=3.new-12", ".seed=3.old-9",
    ]  # fmt: skip
