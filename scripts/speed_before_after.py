"""Whole-process timings of two coevo source trees, interleaved in one sitting
(docs/performance.md).

    python scripts/speed_before_after.py BEFORE_TREE AFTER_TREE [--repeats 5] [--sweeps 2]

Each tree runs with the same interpreter (this venv's), its own sources first on PYTHONPATH, and
a warm numba cache (one untimed call first). Prints the median wall time of each command per tree
and their ratio. BEFORE_TREE is typically a ``git worktree add --detach /tmp/before <commit>``.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

COMMANDS = {
    "coevo --help": ["--help"],
    "coevo run --cfg": ["run", "--cfg"],
    "coevo sweep seeds=0-29 --dry-run": ["sweep", "seeds=0-29", "--dry-run", "--out", "{out}"],
    "coevo run case=evolve_learn (paper size)": [
        "run", "case=evolve_learn", "--out", "{out}", "-q", "--force",
    ],
}  # fmt: skip
SWEEP = ["sweep", "seeds=0-29", "--out", "{out}", "-q", "--jobs", "2"]


def timed(tree: Path, args: list[str], out: Path) -> float:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    argv = [sys.executable, "-m", "coevo.cli", *(a.replace("{out}", str(out)) for a in args)]
    t0 = time.perf_counter()
    done = subprocess.run(argv, env=env, capture_output=True, text=True, cwd=out.parent)
    wall = time.perf_counter() - t0
    if done.returncode != 0:
        raise SystemExit(f"{tree}: {' '.join(args)} failed: {done.stderr.strip()[-300:]}")
    return wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before", type=Path)
    ap.add_argument("after", type=Path)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--sweeps", type=int, default=2)
    a = ap.parse_args()
    trees = {"before": a.before.resolve(), "after": a.after.resolve()}
    work = Path(tempfile.mkdtemp(prefix="coevo-speed-"))
    times: dict[tuple[str, str], list[float]] = {}
    try:
        for name, tree in trees.items():  # warm caches, untimed
            timed(tree, COMMANDS["coevo run case=evolve_learn (paper size)"], work / name)
        for _ in range(a.repeats):
            for label, args in COMMANDS.items():
                for name, tree in trees.items():
                    times.setdefault((label, name), []).append(timed(tree, args, work / name))
        for _ in range(a.sweeps):
            for name, tree in trees.items():
                out = work / f"sweep-{name}"
                shutil.rmtree(out, ignore_errors=True)
                times.setdefault(("coevo sweep seeds=0-29 (120 runs, 2 workers)", name), []).append(
                    timed(tree, SWEEP, out)
                )
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"{'command':<45} {'before':>9} {'after':>9} {'ratio':>7}")
    for label in dict.fromkeys(k for k, _ in times):
        b, f = (statistics.median(times[(label, n)]) for n in ("before", "after"))
        print(f"{label:<45} {b:>8.2f}s {f:>8.2f}s {b / f:>6.2f}x")


if __name__ == "__main__":
    main()
