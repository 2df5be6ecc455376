"""Results are never lost: redo by swap, durable writes, damaged and unreadable folders, races,
mixed code versions, errors that used to trace back, a full disk, Ctrl-C (docs/reliability.md)."""

from __future__ import annotations

import errno
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from conftest import TINY
from typer.testing import CliRunner

from coevo import job as jobs
from coevo import results, sweeps
from coevo.cli import app
from coevo.config import ConfigError, compose
from coevo.errors import ResultsError
from coevo.identity import code_digest
from coevo.results import durable, layout, state

runner = CliRunner()
COEVO = [sys.executable, "-m", "coevo.cli"]


def invoke(*args: str):
    return runner.invoke(app, list(args))


def snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


def out_of(folder: Path) -> Path:
    """The results tree of a run folder (the one holding coevo's .coevo folder)."""
    return next(p for p in folder.parents if (p / layout.HOME).is_dir())


def hidden_beside(folder: Path) -> list[str]:
    """What a run left unfinished: hidden entries beside its folder other than its lock file,
    and its tree's staging folders."""
    staging = out_of(folder) / layout.HOME / "staging"
    return sorted(
        [p.name for p in folder.parent.iterdir() if p.name.startswith(".")
         and p.name != f".{folder.name}.lock"]
        + ([p.name for p in staging.iterdir()] if staging.is_dir() else [])
    )  # fmt: skip


def status(folder: Path, config_hash: str | None = None) -> str:
    """The state of a lifting run folder for its own config (or ``config_hash``)."""
    h = config_hash or results.folder_hash(folder)
    return results.status(folder, h, code_digest("lifting"))


def make_stale(folder: Path) -> None:
    """Make a complete run look as if older coevo code had made it."""
    manifest = json.loads((folder / "manifest.json").read_text())
    manifest["code_digest"] = "0" * 12
    (folder / "manifest.json").write_text(json.dumps(manifest))


def one_run(out: Path, *extra: str, case: str = "hand_fixed") -> Path:
    r = invoke("run", f"case={case}", *TINY, *extra, "--out", str(out), "-q")
    assert r.exit_code == 0, r.output
    (folder,) = [m.parent for m in out.rglob("manifest.json") if f"{case}/" in m.as_posix()]
    return folder


# --------------------------------------------------------------------------- 1. redo by swap


def test_a_failing_redo_keeps_the_old_run(tmp_path, monkeypatch):
    import coevo.experiment

    folder = one_run(tmp_path)
    make_stale(folder)
    before = snapshot(folder)
    real = coevo.experiment.run

    def crash(cfg, **kw):
        real(cfg, **kw)
        raise RuntimeError("simulated crash after the last generation")

    monkeypatch.setattr(coevo.experiment, "run", crash)
    r = invoke("run", "case=hand_fixed", *TINY, "--out", str(tmp_path), "-q")
    assert r.exit_code != 0
    assert snapshot(folder) == before  # the old run, every byte of it
    assert status(folder) == "stale"
    assert hidden_beside(folder) == []  # the half-built new run is gone


def test_a_killed_redo_keeps_the_old_run_and_the_next_attempt_cleans_up(tmp_path):
    args = [
        "run",
        "case=evolve_learn",
        "ga.generations=60",
        "--out",
        str(tmp_path),
        "-q",
        "-t",
        "1",
    ]
    assert subprocess.run([*COEVO, *args], capture_output=True).returncode == 0
    (folder,) = [m.parent for m in tmp_path.rglob("manifest.json")]
    make_stale(folder)
    before = snapshot(folder)
    proc = subprocess.Popen([*COEVO, *args], stderr=subprocess.PIPE, start_new_session=True)
    deadline = time.monotonic() + 120
    while not (hidden_beside(folder) or not (folder / "manifest.json").exists()):
        assert proc.poll() is None, proc.stderr.read().decode()
        assert time.monotonic() < deadline
        time.sleep(0.005)
    time.sleep(0.2)  # well inside the run
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert snapshot(folder) == before
    done = subprocess.run([*COEVO, *args], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "was made by other coevo code: redoing it" in done.stderr
    assert status(folder) == "complete"
    assert hidden_beside(folder) == []


def test_a_swap_without_rename_exchange_and_a_crash_between_its_renames(tmp_path, monkeypatch):
    monkeypatch.setattr(durable, "_exchange", lambda a, b: False)  # e.g. NFS
    folder = one_run(tmp_path)
    make_stale(folder)
    assert invoke("run", "case=hand_fixed", *TINY, "--out", str(tmp_path), "-q").exit_code == 0
    assert status(folder) == "complete"
    assert hidden_beside(folder) == []
    # a crash between the two renames: the new run complete in staging, none in place
    staging = layout.staging_dir(tmp_path, folder)
    os.rename(folder, staging)
    state.recover(folder, staging)
    assert status(folder) == "complete"
    assert hidden_beside(folder) == []
    # the same left by coevo before 0.2: a complete run in a hidden folder beside it
    os.rename(folder, folder.with_name(".seed=0.new-999999"))
    state.recover(folder, staging)
    assert status(folder) == "complete"
    assert hidden_beside(folder) == []


def test_a_leftover_beside_a_complete_run_is_cleaned_by_the_next_sweep(tmp_path):
    args = ("sweep", "case=hand_fixed", "seeds=0", *TINY, "--out", str(tmp_path), "-j", "1", "-q")
    assert invoke(*args).exit_code == 0
    (folder,) = tmp_path.glob("hand_fixed/*/seed=0")
    before = snapshot(folder)
    for leftover in (  # a crash right after the swap, now and before 0.2
        layout.staging_dir(tmp_path, folder),
        folder.with_name(".seed=0.new-999999"),
    ):
        leftover.mkdir()
        (leftover / "trials.parquet").write_text("the old run")
        r = invoke(*args)
        assert r.exit_code == 0 and "0 computed now" in r.stdout
        assert hidden_beside(folder) == [] and snapshot(folder) == before


def test_a_config_change_made_by_other_code_is_stale_not_a_mismatch(tmp_path):
    folder = one_run(tmp_path)
    h = results.folder_hash(folder)
    manifest = json.loads((folder / "manifest.json").read_text())
    assert status(folder, h) == "complete"
    for change in ({"code_digest": "0" * 12}, {"coevo_version": "0.0.1"}):
        older = {**manifest, **change, "config_hash": "as if the schema had fewer keys"}
        (folder / "manifest.json").write_text(json.dumps(older))
        assert status(folder, h) == "stale"
    (folder / "manifest.json").write_text(json.dumps({**manifest, "config_hash": "other"}))
    assert status(folder, h) == "mismatch"  # same code, another config


# --------------------------------------------------------------------------- 2. durable writes


def test_files_are_flushed_before_the_manifest_and_recorded_in_it(tmp_path, monkeypatch):
    events: list[tuple[str, str]] = []
    real_fsync, real_replace = os.fsync, os.replace

    def fsync(fd):
        events.append(("fsync", os.readlink(f"/proc/self/fd/{fd}")))
        return real_fsync(fd)

    def replace(a, b):
        events.append(("replace", str(b)))
        return real_replace(a, b)

    monkeypatch.setattr(os, "fsync", fsync)
    monkeypatch.setattr(os, "replace", replace)
    folder = one_run(tmp_path)
    manifest = json.loads((folder / "manifest.json").read_text())
    names = sorted(p.name for p in folder.iterdir() if p.name != "manifest.json")
    assert sorted(manifest["files"]) == names
    for name in names:
        record = durable.file_record(folder / name)
        assert manifest["files"][name] == record and record["size"] > 0
    at = next(
        i for i, (e, p) in enumerate(events) if e == "replace" and p.endswith("manifest.json")
    )
    before = events[:at]
    build = Path(next(p for e, p in before if e == "replace")).parent
    for name in names:  # every file flushed (as its temporary name) and moved in
        assert any(e == "fsync" and Path(p).name.startswith(f".{name}") for e, p in before)
    assert str(build.parent) == str(tmp_path / ".coevo" / "staging")  # built in staging
    last_data = max(i for i, (e, p) in enumerate(before) if e == "replace")
    assert ("fsync", str(build)) in before[last_data:]  # the folder, after its files
    after = events[at:]
    assert any(e == "fsync" and ".manifest.json.tmp-" in p for e, p in events[at - 2 : at])
    assert ("fsync", str(folder.parent)) in after  # the swap itself


def test_a_truncated_table_is_damaged_verified_redone_and_skipped_by_plot(tmp_path):
    out = tmp_path / "o"
    args = ("sweep", "case=hand_fixed", "seeds=0-2", *TINY, "--out", str(out), "-j", "1", "-q")
    assert invoke(*args).exit_code == 0
    assert invoke("verify", str(out)).exit_code == 0
    (victim,) = out.glob("hand_fixed/*/seed=1")
    trials = victim / "trials.parquet"
    trials.write_bytes(trials.read_bytes()[:100])  # a crash without fsync: the manifest survived
    assert status(victim) == "damaged"
    r = invoke("verify", str(out))
    assert r.exit_code == 1
    assert f"damaged: {victim}: trials.parquet has 100 bytes" in r.stdout
    r = invoke("plot", str(out), "--out", str(tmp_path / "fig"))
    assert r.exit_code == 0, r.output
    assert f"skipped {victim}: damaged (trials.parquet has 100 bytes" in r.stderr
    assert "2 runs used, 1 skipped" in r.stdout
    r = invoke(*args)
    assert r.exit_code == 0 and "1 runs are damaged: redoing them" in r.stderr
    assert "2 of 3 runs already complete" in r.stderr
    assert invoke("verify", str(out)).exit_code == 0
    # the same size, another byte: only the hashes tell
    data = bytearray(trials.read_bytes())
    data[len(data) // 2] ^= 0xFF
    trials.write_bytes(bytes(data))
    assert status(victim) == "complete"  # cheap check
    r = invoke("verify", str(out))
    assert r.exit_code == 1 and "trials.parquet does not match its SHA-256" in r.stdout


def test_a_config_changed_to_the_same_size_is_damaged_for_the_resume_too(tmp_path):
    """plot and verify read config.yaml; the resume checks its SHA-256 (cheap), so the run they
    call damaged is redone by the advised command, not skipped as complete."""
    folder = one_run(tmp_path)
    config = folder / "config.yaml"
    text = config.read_text()
    assert text.startswith("seed: 0\n")
    config.write_text("seed: [" + text[len("seed: 0") :])  # unreadable, the same size
    assert results.find_runs(tmp_path).damaged == [(folder, "config.yaml is unreadable")]
    r = invoke("verify", str(tmp_path))
    assert "damaged runs found: run the same sweep again to redo them" in r.stderr
    own = json.loads((folder / "manifest.json").read_text())["config_hash"]
    assert status(folder, own) == "damaged"
    r = invoke("run", "case=hand_fixed", *TINY, "--out", str(tmp_path), "-q")
    assert r.exit_code == 0 and "config.yaml does not match its SHA-256" in r.stderr
    assert invoke("verify", str(tmp_path)).exit_code == 0


def test_verify_bad_input(tmp_path):
    for root in (tmp_path / "nope", tmp_path):
        r = invoke("verify", str(root))
        assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1


# --------------------------------------------------------------------------- 3. unreadable


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_an_unreadable_manifest_is_redone_by_swap(tmp_path, command, monkeypatch):
    import coevo.experiment

    folder = one_run(tmp_path)
    (folder / "manifest.json").write_text('{"status": "compl')  # cut short
    assert status(folder) == "damaged"
    before = snapshot(folder)
    args = [command, "case=hand_fixed", *TINY, "--out", str(tmp_path), "-q", "-t", "1"]
    args += ["seeds=0", "-j", "1"] if command == "sweep" else []
    with monkeypatch.context() as m:  # a redo that fails keeps the damaged folder as it was
        m.setattr(coevo.experiment, "run", lambda cfg, **kw: 1 / 0)
        assert invoke(*args).exit_code == 1
    assert snapshot(folder) == before and hidden_beside(folder) == []
    r = invoke(*args)
    assert r.exit_code == 0, r.output
    said = {"run": f"{folder} is damaged: its manifest.json is unreadable: redoing it",
            "sweep": "1 runs are damaged: redoing them"}  # fmt: skip
    assert said[command] in r.stderr
    assert status(folder) == "complete" and hidden_beside(folder) == []


def test_the_advice_for_a_damaged_run_redoes_it_and_nothing_else(tmp_path):
    """verify and plot say what to do (issue 26); exactly that redoes the damaged run alone."""
    out = tmp_path / "o"
    sweep = ["sweep", "case=hand_fixed,hand_learn", "seeds=0-1", *TINY, "--out", str(out), "-q"]
    sweep += ["-j", "1", "-t", "1"]
    assert invoke(*sweep).exit_code == 0
    manifests = sorted(out.rglob("manifest.json"))
    assert len(manifests) == 4
    victim = manifests[1].parent
    (victim / "manifest.json").write_text('{"status": "compl')  # cut short
    others = {m: m.read_bytes() for m in manifests if m.parent != victim}  # finished, timings
    r = invoke("verify", str(out))
    assert r.exit_code == 1 and f"damaged: {victim}: manifest.json is unreadable" in r.stdout
    assert "damaged runs found: run the same sweep again to redo them" in r.stderr
    r = invoke("plot", str(out), "--out", str(tmp_path / "fig"))
    assert r.exit_code == 0, r.output
    said = "damaged (manifest.json is unreadable): run the same sweep again to redo it"
    assert f"skipped {victim}: {said}" in r.stderr
    r = invoke(*sweep)  # the same sweep again
    assert r.exit_code == 0, r.output
    assert "1 computed now, 3 complete already" in r.stdout
    assert status(victim) == "complete" and invoke("verify", str(out)).exit_code == 0
    assert {m: m.read_bytes() for m in others} == others  # not recomputed
    # the same size, another byte: only a SHA-256 tells, and the advice says --verify
    trials = victim / "trials.parquet"
    data = bytearray(trials.read_bytes())
    data[len(data) // 2] ^= 0xFF
    trials.write_bytes(bytes(data))
    r = invoke("verify", str(out))
    assert "damaged runs found: run the same sweep again with --verify to redo them" in r.stderr
    assert "0 computed now" in invoke(*sweep).stdout  # a resume checks the sizes only
    r = invoke(*sweep, "--verify")
    assert r.exit_code == 0 and "1 computed now, 3 complete already" in r.stdout
    assert invoke("verify", str(out)).exit_code == 0
    assert {m: m.read_bytes() for m in others} == others


def test_an_unreadable_config_is_not_overwritten_by_another_config(tmp_path):
    kept = sorted(t for t in TINY if not t.startswith("ga.population"))  # hand_fixed folds it
    folder = results.run_dir(tmp_path, "hand_fixed", 0, ",".join(kept))
    folder.mkdir(parents=True)
    (folder / "config.yaml").write_text("seed: [unclosed\n")
    (folder / "notes.txt").write_text("someone's")
    r = invoke("run", "case=hand_fixed", *TINY, "--out", str(tmp_path), "-q")
    assert r.exit_code == 2 and f"{folder} is damaged: its config.yaml is unreadable" in r.stderr
    assert (folder / "config.yaml").read_text() == "seed: [unclosed\n"
    assert (
        invoke("run", "case=hand_fixed", *TINY, "--out", str(tmp_path), "-q", "--force").exit_code
        == 0
    )


# --------------------------------------------------------------------------- 4. races


def test_a_worker_decides_again_under_the_lock(tmp_path):
    planned = sweeps.plan(["case=hand_fixed", "seeds=0-1", *TINY], tmp_path)
    todo = sweeps.decide(planned, sweeps.states_of(planned))
    assert len(todo) == 2
    done = jobs.execute(todo[0])  # another process finishes run 0 meanwhile
    assert done.computed
    stamp = (todo[0].path / "manifest.json").stat().st_mtime_ns
    outcomes = sweeps.execute(todo, n_jobs=1)
    assert [(o.ok, o.computed) for o in outcomes] == [(True, False), (True, True)]
    assert (todo[0].path / "manifest.json").stat().st_mtime_ns == stamp


def test_a_failure_is_marked_under_the_lock(tmp_path, monkeypatch):
    import coevo.experiment

    held = []

    def mark(path, *args, **kw):
        held.append(_locked(path))
        return real_mark(path, *args, **kw)

    real_mark = state.mark_failed
    monkeypatch.setattr(state, "mark_failed", mark)
    monkeypatch.setattr(coevo.experiment, "run", lambda cfg, **kw: 1 / 0)
    r = invoke("sweep", "case=hand_fixed", "seeds=0", *TINY, "--out", str(tmp_path), "-j", "1")
    assert r.exit_code == 1 and held == [True]


def _locked(path: Path) -> bool:
    import fcntl

    fd = os.open(layout.lock_path(path), os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    finally:
        os.close(fd)
    return False


def test_two_sweeps_started_at_once_share_the_work(tmp_path):
    out = tmp_path / "o"
    args = [*COEVO, "sweep", "seeds=0-3", "ga.generations=12", "--out", str(out), "-j", "1", "-q"]
    procs = [subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE) for _ in "ab"]
    texts = [p.communicate(timeout=300) for p in procs]
    for proc, (_, stderr) in zip(procs, texts, strict=True):
        assert proc.returncode == 0, stderr.decode()
        assert b"Traceback" not in stderr
    computed = [int(re.search(rb"(\d+) computed now", s).group(1)) for s, _ in texts]
    assert sum(computed) == 16  # every run computed once, by one of the two
    assert len(list(out.rglob("manifest.json"))) == 16
    assert subprocess.run([*COEVO, "verify", str(out)], capture_output=True).returncode == 0
    assert not list((out / ".coevo" / "staging").iterdir())


# --------------------------------------------------------------------------- 5. code versions


def test_two_tasks_made_by_one_code_get_no_warning(tmp_path):
    """Each task's own sources are in its runs' digest, so two tasks differ in digest whatever the
    code: the plot warns only where one task's runs were made by several versions."""
    out = tmp_path / "o"
    args = ("sweep", "case=hand_fixed", "simulator=lifting,navigation", "seeds=0-1", *TINY)
    assert invoke(*args, "--out", str(out), "-j", "1", "-q").exit_code == 0
    r = invoke("plot", str(out), "--out", str(tmp_path / "f"))
    assert r.exit_code == 0, r.output
    assert "versions of coevo's code" not in r.stderr


def test_plot_warns_about_mixed_code_and_picks_one_digest(tmp_path):
    out = tmp_path / "o"
    args = ("sweep", "case=hand_fixed", "seeds=0-2", *TINY, "--out", str(out), "-j", "1", "-q")
    assert invoke(*args).exit_code == 0
    (older,) = out.glob("hand_fixed/*/seed=2")
    make_stale(older)
    r = invoke("plot", str(out), "--out", str(tmp_path / "f1"))
    assert r.exit_code == 0, r.output
    warning = [line for line in r.stderr.splitlines() if "versions of coevo's code" in line]
    assert len(warning) == 1
    digest = code_digest("lifting")
    assert "lifting: these runs were made by 2 versions" in warning[0]
    assert f"2 by {digest}, 1 by 000000000000" in warning[0]
    assert "3 runs used" in r.stdout
    for pick in (["--digest", digest], ["--where", f"code_digest={digest}"]):
        r = invoke("plot", str(out), "--out", str(tmp_path / "f2"), *pick)
        assert r.exit_code == 0, r.output
        assert "2 runs used" in r.stdout and "versions of coevo's code" not in r.stderr
    r = invoke("plot", str(out), "--out", str(tmp_path / "f3"), "--where", "ga.trials=6")
    assert r.exit_code == 0 and "3 runs used" in r.stdout
    for bad, message in [
        (["--where", "structure.search=exact"], "matches no run"),
        (["--where", "nonsense"], "--where takes KEY=VALUE"),
        (["--where", "ga.nope=1"], "unknown key 'ga.nope'"),
    ]:
        r = invoke("plot", str(out), "--out", str(tmp_path / "f4"), *bad)
        assert r.exit_code == 2 and message in r.stderr, r.output
        assert len(r.stderr.strip().splitlines()) == 1


# --------------------------------------------------------------------------- 6. errors


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_an_out_that_cannot_be_created_is_one_line(command):
    done = subprocess.run(
        [*COEVO, command, "case=hand_fixed", *TINY, "--out", "/proc/nope", "-q"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr and "failed" not in done.stderr
    assert done.stderr.count("\n") == 1 and "--out /proc/nope cannot be written" in done.stderr


def test_an_unusable_lock_is_one_line_before_any_work(tmp_path, monkeypatch):
    import coevo.experiment

    folder = one_run(tmp_path)
    make_stale(folder)
    (folder / ".lock").unlink(missing_ok=True)
    (folder / ".lock").mkdir()  # where older coevo kept it
    layout.lock_path(folder).unlink()
    layout.lock_path(folder).mkdir()  # opening it fails, even for root
    monkeypatch.setattr(coevo.experiment, "run", lambda cfg, **kw: pytest.fail("work started"))
    r = invoke("run", "case=hand_fixed", *TINY, "--out", str(tmp_path), "-q")
    assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1, r.output
    assert f"{folder} cannot be written: Is a directory" in r.stderr


def test_a_read_only_run_folder_is_one_line_before_any_work(tmp_path, monkeypatch):
    import coevo.experiment

    folder = one_run(tmp_path)
    make_stale(folder)
    before = snapshot(folder)
    real = os.access
    monkeypatch.setattr(os, "access", lambda p, mode: Path(p) != folder and real(p, mode))
    monkeypatch.setattr(coevo.experiment, "run", lambda cfg, **kw: pytest.fail("work started"))
    r = invoke("run", "case=hand_fixed", *TINY, "--out", str(tmp_path), "-q")
    assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1, r.output
    assert f"{folder} cannot be written: {folder} is read-only" in r.stderr
    assert snapshot(folder) == before


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_chmod_read_only_run_folder(tmp_path):
    folder = one_run(tmp_path)
    make_stale(folder)
    folder.chmod(0o555)
    try:
        r = invoke("run", "case=hand_fixed", *TINY, "--out", str(tmp_path), "-q")
    finally:
        folder.chmod(0o755)
    assert r.exit_code == 2 and "is read-only" in r.stderr


def _full_disk_on(monkeypatch, name: str, after: int = 0):
    """Make the ``after``-th and later writes of ``name`` fail as on a full disk."""
    real = durable.write_atomic
    count = {"n": 0}

    def write_atomic(path, write):
        if path.name == name:
            count["n"] += 1
            if count["n"] > after:
                raise OSError(errno.ENOSPC, "No space left on device", str(path))
        return real(path, write)

    monkeypatch.setattr(durable, "write_atomic", write_atomic)


def test_a_full_disk_during_a_run_is_one_line_and_keeps_the_old_run(tmp_path, monkeypatch):
    folder = one_run(tmp_path)
    make_stale(folder)
    before = snapshot(folder)
    _full_disk_on(monkeypatch, "trials.parquet.part")
    r = invoke("run", "case=hand_fixed", *TINY, "--out", str(tmp_path), "-q")
    assert r.exit_code == 1, r.output
    (error,) = [line for line in r.stderr.splitlines() if "Traceback" in line or "error" in line]
    assert error.startswith("error: the disk is full (No space left on device) while writing")
    assert snapshot(folder) == before and hidden_beside(folder) == []
    monkeypatch.undo()
    assert invoke("run", "case=hand_fixed", *TINY, "--out", str(tmp_path), "-q").exit_code == 0


def test_a_full_disk_during_a_sweep_stops_it_and_the_next_one_resumes(tmp_path, monkeypatch):
    out = tmp_path / "o"
    hand = [t for t in TINY if not t.startswith("ga.population")]  # no note: one line in all
    args = ("sweep", "case=hand_fixed", "seeds=0-3", *hand, "--out", str(out), "-j", "1", "-q")
    _full_disk_on(monkeypatch, "trials.parquet.part", after=1)  # the second run's write fails
    r = invoke(*args)
    assert r.exit_code == 1, r.output
    assert r.stderr.count("\n") == 1 and "the disk is full" in r.stderr
    assert "Traceback" not in r.output and "failed:" not in r.stderr
    assert len(list(out.rglob("manifest.json"))) == 1  # the first run, kept
    assert not list((out / ".coevo" / "staging").iterdir())
    monkeypatch.undo()
    r = invoke(*args)
    assert r.exit_code == 0 and "1 of 4 runs already complete" in r.stderr
    assert invoke("verify", str(out)).exit_code == 0


# --------------------------------------------------------------------------- the resume policy


def test_the_resume_policy_lives_in_the_job(tmp_path):
    config = compose(["case=hand_fixed", *TINY])
    job = jobs.make_job(config, TINY, tmp_path)
    first = jobs.execute(job)
    assert first.computed and first.state == "absent"
    again = jobs.execute(job)
    assert not again.computed and again.state == "complete"
    assert again.manifest == first.manifest
    assert jobs.execute(job, force=True).computed
    other = jobs.Job({**config, "seed": 0, "ga": {**config["ga"], "trials": 7}}, [], job.path,
                     tmp_path)  # fmt: skip
    with pytest.raises(ResultsError, match="holds the results of another config"):
        jobs.execute(other)
    with pytest.raises(ResultsError, match="another --out"):
        sweeps.decide([other], sweeps.states_of([other]))


def test_ctrl_c_in_run_keeps_the_folder_as_it_was(tmp_path, monkeypatch):
    import coevo.experiment

    folder = one_run(tmp_path)
    make_stale(folder)
    before = snapshot(folder)

    def interrupted(cfg, **kw):
        raise KeyboardInterrupt

    monkeypatch.setattr(coevo.experiment, "run", interrupted)
    r = invoke("run", "case=hand_fixed", *TINY, "--out", str(tmp_path), "-q")
    assert r.exit_code == 130
    assert f"interrupted: {folder} is as it was: the run it held before" in r.stderr
    assert snapshot(folder) == before and hidden_beside(folder) == []
    r = invoke("run", "case=hand_learn", *TINY, "--out", str(tmp_path), "-q")
    assert r.exit_code == 130 and "is as it was: no run" in r.stderr
    assert not list(tmp_path.glob("hand_learn/*/seed=0"))


def test_ctrl_c_in_a_real_run_exits_130(tmp_path):
    args = [*COEVO, "run", "case=evolve_learn", "ga.generations=80", "--out", str(tmp_path)]
    proc = subprocess.Popen(args, stderr=subprocess.PIPE, start_new_session=True)
    deadline = time.monotonic() + 120
    staging = tmp_path / ".coevo" / "staging"
    while not (staging.is_dir() and list(staging.iterdir())):
        assert proc.poll() is None, proc.stderr.read().decode()
        assert time.monotonic() < deadline
        time.sleep(0.005)
    time.sleep(0.1)
    os.killpg(proc.pid, signal.SIGINT)
    code = proc.wait(timeout=60)
    err = proc.stderr.read().decode()
    assert code == 130, err
    assert "interrupted:" in err and "is as it was: no run" in err and "Traceback" not in err
    assert not list(tmp_path.rglob("manifest.json")) and not list(staging.iterdir())


def test_cfg_job_is_hydras_spelling(tmp_path):
    for args in (["--cfg", "job"], ["--cfg"], ["--cfg", "all"]):
        r = invoke("run", *args, "case=hand_learn", "--out", str(tmp_path / "o"))
        assert r.exit_code == 0, r.output
        assert yaml.safe_load(r.stdout)["case"] == "hand_learn"
    r = invoke("run", "--cfg", "hydra")
    assert r.exit_code == 2 and "--cfg hydra" in r.stderr
    assert not (tmp_path / "o").exists()


def test_shell_completion_is_offered():
    env = {**os.environ, "SHELL": "/bin/bash"}
    done = subprocess.run([*COEVO, "--show-completion"], capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr
    assert "complete" in done.stdout and "coevo" in done.stdout
    r = invoke("--help")
    assert "--install-completion" in r.stdout


def test_bar_and_summary_show_the_same_throughput(tmp_path):
    r = invoke("run", "case=evolve_learn", "ga.generations=20", "--out", str(tmp_path))
    assert r.exit_code == 0, r.output
    bar = [float(x) for x in re.findall(r"([\d.]+) M robot-steps/s", r.stderr)]
    (summary,) = re.findall(r"\(([\d.]+) M robot-steps/s\)", r.stdout)
    assert bar and bar[-1] == pytest.approx(float(summary), rel=0.25)


def test_the_sweep_summary_counts_complete_runs(tmp_path, monkeypatch):
    import coevo.experiment

    real = coevo.experiment.run

    def flaky(cfg, **kw):
        if cfg.seed == 1:
            raise RuntimeError("simulated failure")
        return real(cfg, **kw)

    monkeypatch.setattr(coevo.experiment, "run", flaky)
    r = invoke("sweep", "case=hand_fixed", "seeds=0-1", *TINY, "--out", str(tmp_path), "-j", "1")
    assert r.exit_code == 1
    (row,) = [line for line in r.stdout.splitlines() if "hand_fixed" in line]
    cells = [c.strip() for c in row.strip("│| ").split("│")]
    assert cells[2:4] == ["1", "1"]  # one complete run, one failed
    assert re.fullmatch(r"[+-]\d\.\d{4}", cells[4])  # the mean of the one complete run


def test_plot_of_a_run_folder_writes_beside_it(tmp_path):
    folder = one_run(tmp_path, case="evolve_learn")
    before = snapshot(folder)
    r = invoke("plot", str(folder))
    assert r.exit_code == 0, r.output
    figures = folder.parent / "seed=0-figures"
    assert (figures / "fig3_fitness.png").is_file()
    assert snapshot(folder) == before and not (folder / "figures").exists()
    assert invoke("verify", str(tmp_path)).exit_code == 0


def test_make_demo_writes_its_own_tree():
    makefile = (Path(__file__).resolve().parents[2] / "Makefile").read_text()
    demo = makefile.split("\ndemo:")[1].split("\n\n")[0]
    assert "--out demo" in demo and "plot demo" in demo and "outputs" not in demo
    ignored = (Path(__file__).resolve().parents[2] / ".gitignore").read_text().split()
    assert "demo/" in ignored


# --------------------------------------------------------------------------- correctness


def test_the_key_the_user_set_is_named():
    with pytest.raises(ConfigError, match=r"^ga\.adapt\.l1=9 is out of range: must be < ga\.adapt"):
        compose(["ga.adapt.l1=9"])
    with pytest.raises(ConfigError, match=r"^ga\.adapt\.l2=3 is out of range"):
        compose(["ga.adapt.l2=3"])
    with pytest.raises(ConfigError, match=r"^ga\.adapt\.l2=5 is out of range"):
        compose(["ga.adapt.l1=6", "ga.adapt.l2=5"])
    with pytest.raises(
        ConfigError, match=r"^ga\.population=2 is out of range: must be > ga\.elites"
    ):
        compose(["ga.population=2"])
    with pytest.raises(
        ConfigError, match=r"^ga\.episodes=5 is out of range: must be >= ga\.fitness"
    ):
        compose(["ga.episodes=5"])


@pytest.mark.parametrize(
    "overrides, message",
    [
        (["seed=range(5,5)"], "has no values: the sweep would run nothing"),
        (["case=glob(nothing*)"], "matches no option of case"),
        (["seeds=0-999999999"], "more than the 100,000 coevo plans at once"),
        (["seed=range(0,1000000)", "ga.trials=1,2,3"], "12,000,000 runs"),
        (["ga.p_hard=interval(0,1)"], "interval() is a continuous range"),
        (["ga.p_hard=range(0,1,0.0)"], "must not be zero"),
        (["structure.search=glob(*)"], "glob() picks options of a config group"),
    ],
)
def test_empty_and_huge_sweeps_are_refused_at_once(tmp_path, overrides, message):
    t0 = time.perf_counter()
    r = invoke("sweep", *overrides, "--out", str(tmp_path / "o"), "--dry-run")
    assert r.exit_code == 2 and message in r.stderr, r.output
    assert len(r.stderr.strip().splitlines()) == 1
    assert time.perf_counter() - t0 < 10


def test_glob_sweeps_config_group_options():
    runs = sweeps.expand(["case=glob(hand_*)", "seed=0"])
    cases = ["hand_learn", "hand_fixed", "hand_evolve"]  # paper order, then docs/method.md §9's
    assert runs == [[f"case={c}", "seed=0"] for c in cases]


def test_a_key_given_twice_counts_once_and_its_first_sweep_is_never_listed():
    code = (
        "from coevo.sweeps import expand\n"
        "print(len(expand(['case=hand_fixed', 'ga.trials=range(0,10**12)'.replace('10**12', "
        "str(10**12)), 'ga.trials=5', 'seed=0,1'])))\n"
    )

    def limit():  # a regression must not take the machine's memory with it
        import resource

        resource.setrlimit(resource.RLIMIT_AS, (2 * 2**30, 2 * 2**30))

    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, preexec_fn=limit
    )
    assert done.returncode == 0 and done.stdout.split() == ["2"], done.stderr
