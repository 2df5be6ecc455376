"""``coevo sweep``: expansion, planning, workers, resume after a kill, failures, dask."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from conftest import TINY
from typer.testing import CliRunner

from coevo.cli import app
from coevo.config import ConfigError
from coevo.errors import SweepError
from coevo.sweeps import desugar_seeds, expand, plan

runner = CliRunner()
TIMING = ["seconds", "robot_steps_per_s"]


def tree(root: Path) -> dict[str, tuple[pd.DataFrame, ...]]:
    """Every complete run below root: its tables without the timing columns."""
    out = {}
    for manifest in sorted(root.rglob("manifest.json")):
        run = manifest.parent
        g = pd.read_parquet(run / "generations.parquet").drop(columns=TIMING)
        out[run.relative_to(root).as_posix()] = (
            g,
            pd.read_parquet(run / "trials.parquet"),
            pd.read_parquet(run / "trajectory.parquet"),
        )
    return out


def assert_same_tree(a: Path, b: Path) -> None:
    ta, tb = tree(a), tree(b)
    assert ta.keys() == tb.keys() and ta
    for key in ta:
        for x, y in zip(ta[key], tb[key], strict=True):
            pd.testing.assert_frame_equal(x, y)


def sweep(*args: str):
    return runner.invoke(app, ["sweep", *args])


def assert_workers_agree(tmp_path: Path, args: list[str], runs: int) -> None:
    """The sweep on 1 and on 2 workers: the same tables and the same champions, bit for bit."""
    one, two = tmp_path / "one", tmp_path / "two"
    for out, jobs in ((one, "1"), (two, "2")):
        r = sweep(*args, "--out", str(out), "-j", jobs, "-q")
        assert r.exit_code == 0, r.output
    assert len(tree(one)) == runs
    assert_same_tree(one, two)
    for champion in one.rglob("champion.json"):  # the bred, drawn or learned tables too
        assert champion.read_text() == (two / champion.relative_to(one)).read_text()


def test_seeds_sugar():
    assert desugar_seeds(["seeds=0-29"]) == ["seed=range(0,30)"]
    assert desugar_seeds(["seeds=3,5,8"]) == ["seed=3,5,8"]
    assert desugar_seeds(["seeds=4", "x=1"]) == ["seed=4", "x=1"]
    for bad, message in [
        (["seeds=5-2"], "A <= B"),
        (["seeds=abc"], "not understood"),
        (["seeds=1", "seed=2"], "not both"),
    ]:
        with pytest.raises(SweepError, match=message):
            desugar_seeds(bad)


def test_expand_is_the_cartesian_product():
    runs = expand(["seeds=0-29"])
    assert len(runs) == 120  # no case given: all four cases, the whole paper
    assert runs[0] == ["case=evolve_learn", "seed=0"] and runs[-1] == ["case=hand_fixed", "seed=29"]
    runs = expand(["case=hand_fixed", "seed=range(0,2)", "ga.population=20,40"])
    assert runs == [
        ["case=hand_fixed", "seed=0", "ga.population=20"],
        ["case=hand_fixed", "seed=0", "ga.population=40"],
        ["case=hand_fixed", "seed=1", "ga.population=20"],
        ["case=hand_fixed", "seed=1", "ga.population=40"],
    ]
    assert expand(["case=hand_learn"]) == [["case=hand_learn"]]


def test_plan_validates_everything_before_work(tmp_path):
    out = tmp_path / "o"
    jobs = plan(["case=hand_fixed,evolve_learn", "seeds=0-2", "ga.elites=1"], out)
    assert len(jobs) == 6 and len({j.path for j in jobs}) == 6
    assert [j.config["seed"] for j in jobs[:3]] == [0, 1, 2]
    with pytest.raises(ConfigError, match=r"ga\.elites=30"):
        plan(["case=hand_fixed", "ga.elites=1,30"], out)
    (same,) = plan(["case=hand_fixed", "seed=1,1"], out)  # one run planned twice: one job
    assert same.planned == 2
    r = sweep("case=evolve_learn,nope", "--out", str(out))
    assert r.exit_code == 2 and "unknown option 'nope' for case" in r.stderr
    assert not out.exists()


def test_two_different_runs_never_share_a_folder(tmp_path, monkeypatch):
    from coevo.results import layout

    monkeypatch.setattr(layout, "variant", lambda config, reference: "clash")
    with pytest.raises(SweepError, match="would write the same folder"):
        plan(["case=hand_fixed", "ga.trials=5,6"], tmp_path)


def test_dry_run_lists_runs_and_writes_nothing(tmp_path):
    out = tmp_path / "o"
    r = sweep("seeds=0-1", *TINY, "--out", str(out), "--dry-run")
    assert r.exit_code == 0 and "8 absent" in r.stdout
    assert not out.exists()
    rows = [line for line in r.stdout.splitlines() if "absent" in line and "0-1" in line]
    assert len(rows) == 4  # a row per case, with its seeds 0-1
    assert "seed=<k>" in r.stdout.replace("\n", "").replace("│", "").replace(" ", "")


def test_seed_ranges_read_as_typed():
    from coevo.config.convert import seed_list

    assert seed_list([3, 0, 1, 2, 7, 9, 10, 11, 9]) == "0-3,7,9-11"
    assert seed_list([5]) == "5" and seed_list(list(range(30))) == "0-29"


def test_workers_resume_and_give_identical_tables(tmp_path):
    one, two = tmp_path / "one", tmp_path / "two"
    r = sweep("case=evolve_learn,hand_learn", "seeds=0-2", *TINY, "--out", str(one), "-j", "1")
    assert r.exit_code == 0, r.output
    r = sweep("case=evolve_learn,hand_learn", "seeds=0-2", *TINY, "--out", str(two), "-j", "2")
    assert r.exit_code == 0, r.output
    assert_same_tree(one, two)
    # a second pass skips everything; a removed manifest is redone, and only that run
    r = sweep("case=evolve_learn,hand_learn", "seeds=0-2", *TINY, "--out", str(two), "-j", "2")
    assert "6 of 6 runs already complete" in r.stderr
    (victim,) = two.glob("hand_learn/*/seed=1")
    (victim / "manifest.json").unlink()
    before = {p: p.stat().st_mtime_ns for p in two.rglob("manifest.json")}
    r = sweep("case=evolve_learn,hand_learn", "seeds=0-2", *TINY, "--out", str(two), "-j", "2")
    assert r.exit_code == 0 and "5 of 6 runs already complete" in r.stderr
    assert all(p.stat().st_mtime_ns == t for p, t in before.items())
    assert_same_tree(one, two)


def test_workers_give_identical_tables_for_every_method(tmp_path):
    """ga.method=joint and random (docs/method.md §8) are as deterministic as the co-evolution."""
    longer = [k if not k.startswith("ga.generations") else "ga.generations=4" for k in TINY]
    args = ["case=evolve_learn,evolve_fixed", "seeds=0-1", "ga.method=joint,random", *longer]
    assert_workers_agree(tmp_path, args, runs=8)


def test_a_failing_run_does_not_stop_the_others(tmp_path, monkeypatch):
    import coevo.experiment

    real = coevo.experiment.run

    def flaky(cfg, **kw):
        if cfg.seed == 1:
            raise RuntimeError("simulated failure")
        return real(cfg, **kw)

    monkeypatch.setattr(coevo.experiment, "run", flaky)
    out = tmp_path / "o"
    r = sweep("case=hand_fixed", "seeds=0-2", *TINY, "--out", str(out), "-j", "1", "-q")
    assert r.exit_code == 1
    assert "failed:" in r.stderr and "seed=1" in r.stderr and "simulated failure" in r.stderr
    (failed,) = out.glob("hand_fixed/*/seed=1")
    assert (failed / "failed.json").exists() and not (failed / "manifest.json").exists()
    assert len(list(out.rglob("manifest.json"))) == 2
    monkeypatch.setattr(coevo.experiment, "run", real)
    r = sweep("case=hand_fixed", "seeds=0-2", *TINY, "--out", str(out), "-j", "1", "-q")
    assert r.exit_code == 0 and "2 of 3 runs already complete" in r.stderr
    assert not (failed / "failed.json").exists() and (failed / "manifest.json").exists()


def _command(out: Path, quiet: bool = True) -> list[str]:
    return [sys.executable, "-m", "coevo.cli", "sweep", "seeds=0-3", "ga.generations=12",
            "--out", str(out), "-j", "2", *(["-q"] if quiet else [])]  # fmt: skip


def _default_sigint() -> None:
    """Ctrl-C as a terminal delivers it, also where the suite runs with SIGINT ignored (a
    shell's background job inherits SIG_IGN, and a program keeps an ignored SIGINT ignored)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(out: Path, quiet: bool = True) -> subprocess.Popen:
    return subprocess.Popen(
        _command(out, quiet), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
        start_new_session=True, preexec_fn=_default_sigint,
    )  # fmt: skip


def _complete(out: Path) -> list[Path]:
    """The manifests of swapped-in runs (not of a run still being built in a hidden folder)."""
    return [
        m
        for m in out.rglob("manifest.json")
        if not any(part.startswith(".") for part in m.relative_to(out).parts)
    ]


def _wait_for_first_run(proc: subprocess.Popen, out: Path, timeout: float = 120) -> None:
    deadline = time.monotonic() + timeout
    while not _complete(out):
        assert proc.poll() is None, proc.stderr.read().decode()
        assert time.monotonic() < deadline
        time.sleep(0.02)


def test_killed_sweep_resumes_without_loss(tmp_path):
    killed, clean = tmp_path / "killed", tmp_path / "clean"
    proc = _start(killed)
    _wait_for_first_run(proc, killed)
    os.killpg(proc.pid, signal.SIGKILL)  # the parent and its workers, mid-way
    proc.wait()
    done = len(list(killed.rglob("manifest.json")))
    assert 0 < done < 16
    assert subprocess.run(_command(clean), capture_output=True).returncode == 0
    assert subprocess.run(_command(killed), capture_output=True).returncode == 0
    assert len(list(killed.rglob("manifest.json"))) == 16  # every run complete, exactly once
    assert not list(killed.rglob(".*.tmp-*"))
    assert_same_tree(clean, killed)


def _group_alive(pgid: int) -> list[int]:
    """Pids still alive in a process group (Linux /proc)."""
    alive = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":  # pgrp, and not a zombie
            alive.append(int(stat.parent.name))
    return alive


@pytest.mark.parametrize("quiet", [True, False])
def test_ctrl_c_stops_keeps_finished_runs_and_exits_nonzero(tmp_path, quiet):
    out = tmp_path / "o"
    proc = _start(out, quiet)
    _wait_for_first_run(proc, out)
    os.killpg(proc.pid, signal.SIGINT)  # what a terminal sends on Ctrl-C
    t0 = time.monotonic()
    code = proc.wait(timeout=60)
    assert code == 130 and time.monotonic() - t0 < 30
    err = proc.stderr.read().decode()
    done = len(_complete(out))
    assert f"interrupted: {done} of 16 runs finished and kept" in err
    deadline = time.monotonic() + 10
    while _group_alive(proc.pid) and time.monotonic() < deadline:  # the workers stop too
        time.sleep(0.1)
    assert not _group_alive(proc.pid)
    for manifest in out.rglob("manifest.json"):  # whatever looks complete is complete
        run = manifest.parent
        for table in ("generations", "trials", "trajectory"):
            assert len(pd.read_parquet(run / f"{table}.parquet")) > 0


def test_dask_backend_gives_identical_tables(tmp_path):
    pytest.importorskip("dask.distributed")
    from dask.distributed import LocalCluster

    args = ("case=evolve_fixed,hand_learn", "seeds=0-1", *TINY)
    r = sweep(*args, "--out", str(tmp_path / "loky"), "-j", "2", "-q")
    assert r.exit_code == 0, r.output
    with LocalCluster(
        n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        r = sweep(
            *args,
            "--out",
            str(tmp_path / "dask"),
            "--backend",
            "dask",
            "--scheduler",
            cluster.scheduler_address,
            "-q",
        )
    assert r.exit_code == 0, r.output
    assert_same_tree(tmp_path / "loky", tmp_path / "dask")
    r = sweep(*args, "--out", str(tmp_path / "local"), "--backend", "dask", "-j", "2", "-q")
    assert r.exit_code == 0, r.output
    assert_same_tree(tmp_path / "loky", tmp_path / "local")


def test_two_processes_never_write_one_folder(tmp_path):
    from coevo.results.lock import locked

    args = ("case=hand_fixed", "seed=0", *TINY, "--out", str(tmp_path), "-j", "1", "-q")
    assert sweep(*args).exit_code == 0
    (run,) = tmp_path.glob("hand_fixed/*/seed=0")
    before = {p.name: p.read_bytes() for p in run.iterdir()}
    with locked(run):  # as if another sweep were writing this folder right now
        r = sweep(*args, "--force")
    assert r.exit_code == 1 and "being written by another coevo process" in r.stderr
    assert {p.name: p.read_bytes() for p in run.iterdir()} == before  # untouched, not failed


def test_unwritable_out_stops_the_sweep_before_work(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    r = sweep("seeds=0-1", *TINY, "--out", str(blocker / "o"))
    assert r.exit_code == 2 and "cannot be written" in r.stderr


def test_backend_options_are_checked(tmp_path):
    r = sweep("seeds=0", "--backend", "ray", "--out", str(tmp_path))
    assert r.exit_code == 2 and "choose one of: loky, dask" in r.stderr
    r = sweep("seeds=0", "--scheduler", "tcp://127.0.0.1:1", "--out", str(tmp_path))
    assert r.exit_code == 2 and "needs --backend dask" in r.stderr


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_every_table_of_a_swept_variant_names_it(tmp_path, jobs):
    """The tables a sweep worker writes carry the run's variant, as coevo run's do."""
    import coevo

    out = tmp_path / "out"
    args = ["case=evolve_learn", "seeds=0-1", "structure.prior=none,inherited", *TINY]
    assert sweep(*args, "--out", str(out), "--jobs", jobs, "-q").exit_code == 0
    r = coevo.load(out)
    assert len(set(r.runs.variant)) == 2 and all(r.runs.variant)
    for path, variant in zip(r.runs.path, r.runs.variant, strict=True):
        for name in ("generations", "trials", "trajectory"):
            table = pd.read_parquet(Path(path) / f"{name}.parquet")
            assert set(table.variant) == {variant}, (name, path)


def test_a_seed_beyond_int64_is_refused_before_any_work(tmp_path):
    with pytest.raises(ConfigError, match="must be in"):
        plan(["case=hand_fixed", "seed=9223372036854775807,9223372036854775808"], tmp_path)
    assert not any(tmp_path.iterdir())


def test_the_resume_benchmark_clones_complete_runs(tmp_path: Path) -> None:
    """coevo bench --resume: the copies of one run are complete runs of their seeds (so the
    resume it times computes nothing) and their tables are the first run's, hard-linked."""
    from coevo import bench
    from coevo.api import plan_sweep

    overrides = ["case=hand_fixed", *TINY]
    r = runner.invoke(app, ["run", *overrides, "seed=0", "--out", str(tmp_path), "-q"])
    assert r.exit_code == 0, r.output
    (first,) = tmp_path.rglob("seed=0")
    bench.clone_runs(first, range(1, 4))
    planned = plan_sweep([*overrides, "seeds=0-3"], tmp_path)
    assert planned.states == ["complete"] * 4 and planned.todo == []
    copy = first.with_name("seed=3") / "trials.parquet"
    assert copy.stat().st_ino == (first / "trials.parquet").stat().st_ino
    assert bench.TARGETS["resume_run"] == (1.0, False)


def test_evolved_structures_and_assessment_sweep_alike_with_one_or_two_jobs(tmp_path):
    """structure=evolved (both cases) and ga.assess through coevo sweep: the same tables whatever
    the number of workers, and the variants name ga.assess (docs/method.md §9)."""
    import coevo

    args = ["case=evolve_evolve,hand_evolve", "seeds=0-1", "ga.assess=0,2", *TINY]
    for jobs in ("1", "2"):
        assert sweep(*args, "--out", str(tmp_path / jobs), "--jobs", jobs, "-q").exit_code == 0
    assert_same_tree(tmp_path / "1", tmp_path / "2")
    r = coevo.load(tmp_path / "1")
    assert sorted(set(r.runs.case)) == ["evolve_evolve", "hand_evolve"] and len(r.runs) == 8
    on = r.generations.variant.str.contains("ga.assess=2")
    assert on.any() and (~on).any()
    assert r.generations[on].best_so_far.notna().all()
    assert r.generations[~on].best_so_far.isna().all()  # the column only in the runs with it
    assert "ind_structure" in r.trials.columns


def test_settle_names_the_tables_of_a_run_stopped_between_swap_and_naming(tmp_path):
    """A worker stopped after the swap and before its tables were named leaves a manifest beside
    ``X.parquet.part``; after an interruption the sweep names them, so whatever holds a manifest
    is complete and the printed count of finished runs is the count on disk."""
    import multiprocessing

    from coevo.results.layout import PART
    from coevo.results.lock import locked
    from coevo.sweeps.workers import settle

    args = ("case=hand_fixed", "seeds=0-1", *TINY, "--out", str(tmp_path), "-j", "1", "-q")
    assert sweep(*args).exit_code == 0
    jobs = plan(desugar_seeds(["case=hand_fixed", "seeds=0-1", *TINY]), tmp_path)
    half = jobs[0].path
    for table in half.glob("*.parquet"):
        table.rename(table.with_name(table.name + PART))
    assert jobs[0].status() == "damaged"
    ready, release = multiprocessing.Event(), multiprocessing.Event()

    def hold() -> None:  # another coevo process writing the second run
        with locked(jobs[1].path):
            ready.set()
            release.wait(30)

    other = multiprocessing.get_context("fork").Process(target=hold)
    other.start()
    try:
        assert ready.wait(30)
        t0 = time.monotonic()
        settle(jobs, timeout=0.5)
        assert 0.4 < time.monotonic() - t0 < 5  # waited for the held lock, then gave up on it
    finally:
        release.set()
        other.join()
    assert [job.status() for job in jobs] == ["complete", "complete"]


def test_workers_give_identical_tables_for_learned_behaviours(tmp_path):
    """behaviours=learned (docs/method.md §10), with its exploration draws, on both tasks."""
    args = ["case=learn_fixed,learn_learn", "seeds=0-1", "simulator=lifting,navigation", *TINY]
    assert_workers_agree(tmp_path, args, runs=8)
