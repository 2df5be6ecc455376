"""The fixed-structure optimum of every structure of a task: ``coevo optimum`` once per order of
the task's behaviours, then a CSV of them, best first (docs/optimum.md, "Over every structure").

    python scripts/optimum_every_structure.py navigation --out outputs/optimum/every
    python scripts/optimum_every_structure.py lifting --out outputs/optimum/every-lifting \\
        -- --screen-trials 2 --refine 512 --top 32 --select-trials 128 --target-se 0.002

Options after ``--`` go to every ``coevo optimum`` (its procedure). A structure whose folder
already holds its optimum is not searched again (``coevo optimum`` says it is complete), so an
interrupted pass resumes. Every structure's optimum is confirmed on the same fresh draws (the
same seed), so structures that give the same controller get the same number.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import json
import subprocess
import sys
from pathlib import Path

from coevo import tasks


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("task")
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("procedure", nargs="*", help="options for coevo optimum, after --")
    args = parser.parse_args()
    task = tasks.get(args.task)
    rows = []
    orders = list(itertools.permutations(task.behaviours))
    for i, order in enumerate(orders):
        folder = args.out / f"structure-{i:03d}"
        command = [sys.executable, "-m", "coevo.cli", "optimum", f"simulator={task.name}",
                   "case=evolve_fixed", f"structure.order=[{','.join(order)}]",
                   "--threads", str(args.threads), "--out", str(folder),
                   *args.procedure]  # fmt: skip
        subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
        o = json.loads((folder / "optimum.json").read_text())
        rows.append((o["best_fitness"], o["best_se"], " > ".join(order), o["hand_fitness"]))
        print(f"{i + 1}/{len(orders)}: {' > '.join(order)}: {o['best_fitness']:.4f}", flush=True)
    rows.sort(key=lambda r: -r[0])
    with open(args.out / "structures.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["structure", "optimum", "se", "hand_set_on_same_draws"])
        for best, se, order, hand in rows:
            writer.writerow([order, f"{best:.4f}", f"{se:.4f}", f"{hand:.4f}"])
    print(
        f"best: {rows[0][2]}: {rows[0][0]:.4f} (SE {rows[0][1]:.4f}); {args.out / 'structures.csv'}"
    )


if __name__ == "__main__":
    main()
