"""``coevo bench``: the figures behind coevo's speed claims, measured here and now.

- kernel throughput (robot-steps/s) on one thread and on all, on a paper-size generation;
- a full paper-size evolve_learn run (40 x 100 trials x 20 episodes x 100 steps x 3 robots);
- the kernel's speed-up over :mod:`coevo.reference` on the same trials, in the same process;
- the time a fresh process takes to load the cached kernels;
- optionally (``--sweep``) the paper's full sweep, 4 cases x 30 seeds: with 1 worker of 1 thread,
  1 worker using every core through numba threads, and 2 workers of 1 thread; the parallel
  efficiency compares 2 workers with 1 at the same threads per worker.

Every figure is the median of several repeats; ratios are taken within one process.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

TARGETS = {
    "kernel_1t": 40e6,  # robot-steps/s, one thread
    "paper_run": 1.0,  # seconds of compute
    "speedup": 50.0,  # kernel / reference, one thread
    "startup": 1.0,  # seconds, fresh process, cached kernel
    "sweep_2w": 90.0,  # seconds, 120 runs with 2 workers
    "efficiency": 1.7,  # 1-worker time / 2-worker time
}


def _generation_inputs(trials: int, seed: int = 0, task_name: str = "lifting"):
    """A paper-size generation of random evolved behaviour sets of a task, and its draws:
    (task, params, activity, masks, draws, alpha)."""
    from coevo import tasks
    from coevo.agent.behaviours import greedy_activity, percept_masks, stack_activity
    from coevo.agent.structure import alpha_schedule
    from coevo.evolution.pools import init_pools
    from coevo.lifetime import draw_lifetimes
    from coevo.streams import generation_streams

    task = tasks.get(task_name)
    sim = task.params()
    rng = generation_streams(seed, 1)
    pools = init_pools(rng["init"], trials, task.states(sim), 1.0)
    activity = stack_activity([greedy_activity(p) for p in pools])
    draws = draw_lifetimes(rng, task, sim, trials, 20, 20)
    masks = percept_masks(activity, task.state_of_percept(sim))
    return task, sim, activity, masks, draws, alpha_schedule(0.1, 0.99, 20)


def _median_time(fn, repeats: int, inner: int = 1) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(inner):
            fn()
        times.append((time.perf_counter() - t0) / inner)
    return statistics.median(times)


def kernel_throughput(repeats: int, threads: int) -> float:
    """Robot-steps/s of the kernel on a paper-size generation (100 trials, learned structure)."""
    from coevo.lifetime import evaluate, set_threads

    task, sim, _, masks, draws, alpha = _generation_inputs(100)
    set_threads(threads)
    evaluate(task, sim, masks, draws, alpha, learn=True)  # compile or load
    seconds = _median_time(
        lambda: evaluate(task, sim, masks, draws, alpha, learn=True), repeats, 10
    )
    set_threads(0)
    return draws.tie_u.size * sim.steps / seconds


def paper_run(repeats: int, case: str = "evolve_learn") -> tuple[float, float]:
    """Median seconds of a full paper-size run (compute only, nothing written), and its
    robot-steps."""
    from coevo.config import compose, to_config
    from coevo.experiment import run

    cfg = to_config(compose([f"case={case}"]))
    run(to_config(compose([f"case={case}", "ga.generations=1"])))  # warm up
    seconds = _median_time(lambda: run(cfg), repeats)
    g = cfg.ga
    return seconds, g.generations * g.trials * g.episodes * 3 * cfg.simulator.steps


def reference_speedup(repeats: int, trials: int = 4) -> tuple[float, float, float]:
    """(reference seconds, kernel seconds, ratio) on the same trials, one thread, same process."""
    from coevo import reference
    from coevo.lifetime import evaluate, set_threads

    task, sim, activity, masks, draws, alpha = _generation_inputs(trials)
    set_threads(1)
    evaluate(task, sim, masks, draws, alpha, learn=True)
    fast = _median_time(lambda: evaluate(task, sim, masks, draws, alpha, learn=True), repeats, 50)
    slow = _median_time(
        lambda: reference.evaluate(task, sim, activity, draws, alpha, learn=True),
        max(1, repeats // 2),
    )
    set_threads(0)
    return slow, fast, slow / fast


def startup(repeats: int) -> float:
    """Seconds for a fresh process to import coevo's kernel and run it once (cache warm)."""
    code = (
        "import time; t = time.perf_counter()\n"
        "from coevo.bench import _generation_inputs\n"
        "from coevo.lifetime import evaluate\n"
        "task, s, _, m, d, a = _generation_inputs(1)\n"
        "evaluate(task, s, m, d, a, learn=True)\n"
        "print(time.perf_counter() - t)\n"
    )
    times = []
    for _ in range(repeats):
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        if done.returncode != 0:
            raise BenchError(f"the start-up probe failed: {_last_line(done.stderr)}")
        times.append(float(done.stdout.strip().splitlines()[-1]))
    return statistics.median(times)


class BenchError(RuntimeError):
    """A measurement that could not be taken; one line for the user."""


def _last_line(text: str) -> str:
    lines = [line for line in text.strip().splitlines() if line.strip()]
    return lines[-1] if lines else "no output"


def sweep_time(seeds: int, jobs: int, threads: int, out: Path) -> float:
    """Wall seconds of ``coevo sweep seeds=0-<seeds-1> --jobs N --threads T`` (4 cases, paper
    size), in a fresh process: start-up, planning, workers and writing included."""
    t0 = time.perf_counter()
    subprocess.run(
        [
            sys.executable,
            "-m",
            "coevo.cli",
            "sweep",
            f"seeds=0-{seeds - 1}",
            "--jobs",
            str(jobs),
            "--threads",
            str(threads),
            "--out",
            str(out),
            "--quiet",
        ],
        check=True,
        stdout=subprocess.DEVNULL,
    )
    return time.perf_counter() - t0


def main(repeats: int = 5, sweep: bool = False, seeds: int = 30, console: Console | None = None):
    console = console or Console()
    import numba

    cores = numba.config.NUMBA_NUM_THREADS
    rows = []

    def add(name, value, unit, target=None, higher=True):
        ok = None if target is None else (value >= target if higher else value <= target)
        rows.append((name, value, unit, target, higher, ok))

    console.print(f"coevo bench: {cores} cores, median of {repeats} repeats")
    k1 = kernel_throughput(repeats, 1)
    add("kernel, 1 thread", k1 / 1e6, "M robot-steps/s", TARGETS["kernel_1t"] / 1e6)
    kn = kernel_throughput(repeats, 0)
    add(f"kernel, {cores} threads", kn / 1e6, "M robot-steps/s")
    add("thread scaling", kn / k1, "x")
    seconds, steps = paper_run(max(3, repeats // 2))
    add("paper-size evolve_learn run", seconds, "s", TARGETS["paper_run"], higher=False)
    add("  of which robot-steps/s", steps / seconds / 1e6, "M/s")
    slow, fast, ratio = reference_speedup(repeats)
    add("reference, 4 trials, 1 thread", slow, "s")
    add("kernel, same trials, 1 thread", fast * 1e3, "ms")
    add("speed-up over reference", ratio, "x", TARGETS["speedup"])
    add("fresh process, cached kernel", startup(3), "s", TARGETS["startup"], higher=False)
    if sweep:
        runs = 4 * seeds
        with tempfile.TemporaryDirectory() as tmp:
            serial = sweep_time(seeds, 1, 1, Path(tmp) / "serial")
            threaded = sweep_time(seeds, 1, 0, Path(tmp) / "threaded")
            two = sweep_time(seeds, 2, 0, Path(tmp) / "two")
        add(f"sweep of {runs}, 1 worker x 1 thread", serial, "s")
        add(f"sweep of {runs}, 1 worker x {cores} threads", threaded, "s")
        add(
            f"sweep of {runs}, 2 workers x 1 thread",
            two,
            "s",
            TARGETS["sweep_2w"] * seeds / 30,
            higher=False,
        )
        add("  per run, 2 workers", two / runs, "s")
        add("parallel efficiency (1w / 2w)", serial / two, "x", TARGETS["efficiency"])

    table = Table(title="coevo bench")
    for col in ("measure", "value", "unit", "target", "ok"):
        table.add_column(col, justify="right" if col in ("value", "target") else "left")
    for name, value, unit, target, higher, ok in rows:
        tgt = "" if target is None else f"{'>=' if higher else '<='} {target:g}"
        mark = "" if ok is None else ("[green]yes[/]" if ok else "[red]no[/]")
        table.add_row(name, f"{value:,.3g}" if value < 1000 else f"{value:,.0f}", unit, tgt, mark)
    console.print(table)
    return rows


if __name__ == "__main__":
    main()
