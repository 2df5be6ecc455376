"""``coevo bench``: the figures behind coevo's speed claims, measured here and now, with targets
(docs/performance.md): each the median of ``--repeats``, ratios measured interleaved."""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numba
import yaml
from rich.console import Console
from rich.table import Table

from coevo import reference, tasks
from coevo.agent.behaviours import greedy_activity, percept_masks, stack_activity
from coevo.agent.structure import alpha_schedule
from coevo.config import compose, config_hash, to_config
from coevo.errors import BenchError
from coevo.evolution.pools import init_pools
from coevo.experiment import run
from coevo.lifetime import draw_lifetimes, evaluate, set_threads
from coevo.results.durable import file_record
from coevo.results.layout import CHAMPION, CONFIG, MANIFEST, OVERRIDES
from coevo.streams import generation_streams

# (target, higher is better) of each figure that has one
TARGETS = {
    "kernel_1t": (200e6, True),  # lifting robot-steps/s, one thread
    "paper_run": (1.0, False),  # seconds of compute of a paper-size evolve_learn run
    "speedup": (50.0, True),  # kernel / reference, one thread
    "run_process": (1.0, False),  # seconds, `coevo run case=evolve_learn`, whole process
    "light_process": (0.5, False),  # seconds, --help / --cfg / --dry-run of the paper sweep
    "sweep_2w": (10.0, False),  # seconds, the paper's 120 runs, 2 workers
    "efficiency": (1.7, True),  # 1-worker time / 2-worker time at 1 thread each
    "overhead": (0.10, False),  # share of a run's time outside the kernel
    "plot_process": (3.0, False),  # seconds, `coevo plot` of the paper's 120 runs, whole process
    "report_process": (3.0, False),  # seconds, `coevo report` of the same tree
    "resume_run": (1.0, False),  # ms a complete run adds to a resume, 100 to 10,000 runs
}
BENCH_TASKS = ("lifting", "navigation")
COLUMNS = ("measure", "value", "unit", "target", "ok")


def _generation_inputs(trials: int, task_name: str = "lifting"):
    """A paper-size generation of random evolved behaviour sets of a task, and its draws:
    (task, params, activity, masks, draws, alpha)."""
    task = tasks.get(task_name)
    sim = task.params()
    rng = generation_streams(0, 1)
    pools = init_pools(rng["init"], trials, task.states(sim), 1.0)
    activity = stack_activity([greedy_activity(p) for p in pools])
    draws = draw_lifetimes(rng, task, sim, trials, 20, 20)
    masks = percept_masks(activity, task.state_of_percept(sim))
    return task, sim, activity, masks, draws, alpha_schedule(0.1, 0.99, 20)


def _seconds(fn: Callable[[], object], inner: int = 1) -> float:
    """Seconds of one call of ``fn``, the mean of ``inner`` calls in a row."""
    t0 = time.perf_counter()
    for _ in range(inner):
        fn()
    return (time.perf_counter() - t0) / inner


def _medians(repeats: int, *timers: Callable[[], float]) -> list[float]:
    """The median of each timer's seconds, the timers called in turn ``repeats`` times
    (interleaved, so that all see the same machine)."""
    times: list[list[float]] = [[] for _ in timers]
    for _ in range(repeats):
        for timer, seconds in zip(timers, times, strict=True):
            seconds.append(timer())
    return [statistics.median(seconds) for seconds in times]


def kernel_throughputs(repeats: int, task_name: str) -> tuple[float, float]:
    """(one thread, all threads) robot-steps/s of a task's kernel on a paper-size generation,
    the two measured interleaved, so that both see the same machine."""
    task, sim, _, masks, draws, alpha = _generation_inputs(100, task_name=task_name)

    def once():
        evaluate(task, sim, masks, draws, alpha, learn=True)

    def on(threads: int) -> float:
        set_threads(threads)
        return _seconds(once, 5)

    steps = draws.tie_u.size * sim.steps
    once()  # compile or load
    try:
        one, many = _medians(repeats, lambda: on(1), lambda: on(0))
    finally:
        set_threads(0)
    return steps / one, steps / many


def paper_run(repeats: int) -> tuple[float, float]:
    """Median seconds of a paper-size evolve_learn run (compute only, nothing written), and its
    robot-steps."""
    cfg = to_config(compose(["case=evolve_learn"]))
    run(to_config(compose(["case=evolve_learn", "ga.generations=1"])))  # warm up
    seconds = statistics.median(_seconds(lambda: run(cfg)) for _ in range(repeats))
    g = cfg.ga
    return seconds, g.generations * g.trials * g.episodes * 3 * cfg.simulator.steps


def reference_speedup(repeats: int, trials: int = 4) -> tuple[float, float, float]:
    """(reference seconds, kernel seconds, ratio) on the same trials, one thread, same process."""
    task, sim, activity, masks, draws, alpha = _generation_inputs(trials)
    set_threads(1)
    try:
        evaluate(task, sim, masks, draws, alpha, learn=True)
        fast = statistics.median(
            _seconds(lambda: evaluate(task, sim, masks, draws, alpha, learn=True), 50)
            for _ in range(repeats)
        )
        slow = statistics.median(
            _seconds(lambda: reference.evaluate(task, sim, activity, draws, alpha, learn=True))
            for _ in range(max(1, repeats // 2))
        )
    finally:
        set_threads(0)
    return slow, fast, slow / fast


def _process(args: list[str]) -> float:
    """Wall seconds of a fresh ``python -m coevo.cli ARGS`` process."""
    t0 = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "coevo.cli", *args], capture_output=True, text=True
    )
    seconds = time.perf_counter() - t0
    if done.returncode != 0:
        lines = [line for line in done.stderr.splitlines() if line.strip()]
        raise BenchError(f"coevo {' '.join(args)} failed: {lines[-1] if lines else 'no output'}")
    return seconds


def processes(repeats: int) -> dict[str, float]:
    """Median wall seconds of whole coevo processes (kernels cached)."""
    with tempfile.TemporaryDirectory() as tmp:
        commands = {
            "run": ["run", "case=evolve_learn", "--out", tmp, "--force", "-q"],
            "help": ["--help"],
            "cfg": ["run", "case=evolve_learn", "--cfg"],
            "dry_run": ["sweep", "seeds=0-29", "--out", tmp, "--dry-run"],
        }
        _process(commands["run"])  # compile or load once
        return {
            name: statistics.median(_process(args) for _ in range(repeats))
            for name, args in commands.items()
        }


def sweep_time(seeds: int, jobs: int, threads: int, out: Path) -> tuple[float, dict]:
    """Wall seconds of ``coevo sweep seeds=0-<seeds-1> --jobs N --threads T`` (4 cases, paper
    size) in a fresh process, and the summed run and kernel seconds of its manifests."""
    wall = _process(
        ["sweep", f"seeds=0-{seeds - 1}", "--jobs", str(jobs), "--threads", str(threads),
         "--out", str(out), "--quiet"]
    )  # fmt: skip
    timings = [json.loads(m.read_text()).get("timings", {}) for m in out.rglob(MANIFEST)]
    sums = {key: sum(t.get(key, 0.0) for t in timings) for key in ("seconds", "kernel_seconds")}
    return wall, {**sums, "runs": len(timings)}


def plot_times(repeats: int, tree: Path | None = None) -> tuple[float, float, int]:
    """Median wall seconds of ``coevo plot TREE`` and ``coevo report TREE`` (fresh processes,
    measured interleaved, into a temporary folder) and the number of runs. Without ``tree``, the
    paper's sweep (4 cases x 30 seeds) is made first in a temporary folder (about a minute)."""
    with tempfile.TemporaryDirectory() as tmp:
        if tree is None:
            tree = Path(tmp) / "paper"
            _process(["sweep", "seeds=0-29", "--out", str(tree), "--quiet"])
        runs = sum(1 for _ in Path(tree).rglob(MANIFEST))
        plot = ["plot", str(tree), "--out", str(Path(tmp) / "figures")]
        report = ["report", str(tree), "--out", str(Path(tmp) / "report.html")]
        _process(plot)  # the first reads the files from disk, later ones from the page cache
        plot_s, report_s = _medians(repeats, lambda: _process(plot), lambda: _process(report))
    return plot_s, report_s, runs


def clone_runs(first: Path, seeds: range) -> None:
    """Complete runs of seeds ``seeds`` beside the run folder ``first``: its files with the seed
    changed in the config and the manifest (whose identity and file records follow), its tables
    hard links (no disk)."""
    config = yaml.safe_load((first / CONFIG).read_text())
    manifest = json.loads((first / MANIFEST).read_text())
    links = [p for p in first.iterdir() if p.suffix == ".parquet"]
    for seed in seeds:
        folder = first.with_name(f"seed={seed}")
        folder.mkdir()
        for p in links:
            os.link(p, folder / p.name)
        for name in (OVERRIDES, CHAMPION):
            (folder / name).write_bytes((first / name).read_bytes())
        config["seed"] = seed
        (folder / CONFIG).write_text(yaml.safe_dump(config, sort_keys=False))
        manifest.update(seed=seed, config_hash=config_hash(config))
        manifest["files"][CONFIG] = file_record(folder / CONFIG)
        (folder / MANIFEST).write_text(json.dumps(manifest))


def resume_times(repeats: int, sizes: tuple[int, ...] = (100, 1000, 10_000)) -> dict[int, float]:
    """Median wall seconds of ``coevo sweep case=hand_fixed seeds=0-<n-1>`` over ``n`` complete
    runs in one folder (nothing to compute: the plan, the state of every run, the decision),
    for every ``n`` of ``sizes``."""
    out: dict[int, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "tree"
        _process(["run", "case=hand_fixed", "seed=0", "--out", str(tree), "--quiet"])
        (first,) = tree.rglob("seed=0")
        made = 1
        for n in sorted(sizes):
            clone_runs(first, range(made, n))
            made = n
            args = ["sweep", "case=hand_fixed", f"seeds=0-{n - 1}", "--out", str(tree), "-q"]
            _process(args)  # the page cache warm
            out[n] = statistics.median(_process(args) for _ in range(repeats))
    return out


def main(
    repeats: int = 5,
    sweep: bool = False,
    seeds: int = 30,
    console: Console | None = None,
    plot: bool = False,
    plot_tree: Path | None = None,
    resume: bool = False,
    csv: Path | None = None,
):
    """Measure, print the table and return its rows; with ``csv``, also write them there
    (measure, value, unit, target, ok: the docs' performance table is made from that file)."""
    console = console or Console()
    cores = os.cpu_count() or 1
    threads = numba.config.NUMBA_NUM_THREADS  # type: ignore[attr-defined]
    rows: list[tuple] = []

    def add(name, value, unit, target: str | None = None, scale: float = 1.0):
        """A row; ``target`` names its TARGETS entry, in units ``scale`` times the row's."""
        goal, ok = "", None
        if target:
            bound, higher = TARGETS[target]
            goal = f"{'>=' if higher else '<='} {bound / scale:g}"
            ok = value * scale >= bound if higher else value * scale <= bound
        rows.append((name, value, unit, goal, ok))

    console.print(
        f"coevo bench: {cores} cores, numba {threads} threads, median of {repeats} repeats"
    )
    for name in BENCH_TASKS:
        k1, kn = kernel_throughputs(repeats, name)
        target = "kernel_1t" if name == "lifting" else None
        add(f"{name} kernel, 1 thread", k1 / 1e6, "M robot-steps/s", target, 1e6)
        add(f"{name} kernel, {threads} threads", kn / 1e6, "M robot-steps/s")
        if name == "lifting":  # interleaved medians; above the thread count it is noise
            scaling = kn / k1
            label = f"lifting thread scaling ({threads} threads)"
            add(label if scaling <= threads else f"{label}, noisy: rerun", scaling, "x")
    seconds, steps = paper_run(max(3, repeats // 2))
    add("paper-size evolve_learn run, compute", seconds, "s", "paper_run")
    add("  of which robot-steps/s", steps / seconds / 1e6, "M/s")
    slow, fast, ratio = reference_speedup(repeats)
    add("reference, 4 lifting trials, 1 thread", slow, "s")
    add("kernel, same trials, 1 thread", fast * 1e3, "ms")
    add("speed-up over the reference", ratio, "x", "speedup")
    proc = processes(max(3, repeats // 2))
    add("coevo run case=evolve_learn, whole process", proc["run"], "s", "run_process")
    add("coevo --help, whole process", proc["help"], "s", "light_process")
    add("coevo run case=evolve_learn --cfg", proc["cfg"], "s", "light_process")
    add("coevo sweep seeds=0-29 --dry-run", proc["dry_run"], "s", "light_process")
    if sweep:
        runs = 4 * seeds
        per_core = max(1, cores // 2)
        with tempfile.TemporaryDirectory() as tmp:
            two, sums = sweep_time(seeds, 2, per_core, Path(tmp) / "two")
            serial, _ = sweep_time(seeds, 1, 1, Path(tmp) / "serial")
            threaded, _ = sweep_time(seeds, 1, cores, Path(tmp) / "threaded")
        scale = 30 / seeds
        add(f"sweep of {runs}, 2 workers x {per_core} thread", two, "s", "sweep_2w", scale)
        add(f"sweep of {runs}, 1 worker x 1 thread", serial, "s")
        add(f"sweep of {runs}, 1 worker x {cores} threads", threaded, "s")
        add("parallel efficiency (1w x 1t / 2w x 1t)", serial / two, "x", "efficiency")
        if sums["runs"]:
            outside = 1.0 - sums["kernel_seconds"] / max(sums["seconds"], 1e-12)
            add("run time outside the kernel (2 workers)", outside * 100, "%", "overhead", 0.01)
            idle = 1 - sums["seconds"] / (2 * two)
            add("worker time outside runs (start-up, dispatch)", idle * 100, "%")

    if plot or plot_tree is not None:
        plot_s, report_s, runs = plot_times(repeats, plot_tree)
        add(f"coevo plot of {runs} runs, whole process", plot_s, "s", "plot_process")
        add(f"coevo report of {runs} runs, whole process", report_s, "s", "report_process")

    if resume:
        times = resume_times(max(3, repeats // 2))
        smallest = min(times)
        for n, seconds in times.items():
            add(f"resume of {n:,} complete runs, whole process", seconds, "s")
            if n != smallest:  # the cost of the runs beyond the smallest tree, per run
                per_run = (seconds - times[smallest]) / (n - smallest)
                add(f"  per run, {smallest:,} -> {n:,} runs", per_run * 1e3, "ms", "resume_run")

    table = Table(title="coevo bench")
    for col in COLUMNS:
        table.add_column(col, justify="right" if col in ("value", "target") else "left")
    for name, value, unit, goal, ok in rows:
        mark = "" if ok is None else ("[green]yes[/]" if ok else "[red]no[/]")
        text = f"{value:,.3g}" if abs(value) < 1000 else f"{value:,.0f}"
        table.add_row(name, text, unit, goal, mark)
    console.print(table)
    if csv is not None:
        write_csv(rows, csv)
    return rows


def write_csv(rows: list[tuple], path: Path) -> None:
    """The bench's rows as CSV, the target written as the table shows it."""
    import csv

    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(COLUMNS)
        for name, value, unit, goal, ok in rows:
            verdict = "" if ok is None else ("yes" if ok else "no")
            writer.writerow([name.strip(), f"{value:.4g}", unit, goal, verdict])


if __name__ == "__main__":
    main()
