"""The issue's named one-line mutants, applied by hand and run against the tests (docs/mutation.md).

Each mutant is applied to a copy of the checkout (``coevo/``, ``conf/``, ``tests/`` in a temporary
folder put first on ``PYTHONPATH``), so the checkout itself is never edited. For every mutant the
script runs a selection of test files and reports whether the mutant survives (all pass) or is
killed (some test fails), with the failing tests.

    python tools/named_mutants.py                      # every mutant, tests/test_bite.py
    python tools/named_mutants.py --tests tests/test_evolution.py tests/test_experiment.py
    python tools/named_mutants.py --only elites p_crossover
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXP, POOLS, OPS, LIFE = (
    "coevo/experiment.py",
    "coevo/evolution/pools.py",
    "coevo/evolution/operators.py",
    "coevo/lifetime.py",
)

# name -> [(file, old, new)]: every replacement must match exactly once
MUTANTS: dict[str, list[tuple[str, str, str]]] = {
    "elites=0": [(EXP, "elites=g.elites,", "elites=0,")],
    "p_crossover=0": [(EXP, "p_crossover=g.p_crossover,", "p_crossover=0,")],
    "soft_scale=1.0": [(EXP, "soft_scale=g.soft_scale,", "soft_scale=1.0,")],
    "init_sigma=5.0 (breeding)": [(EXP, "init_sigma=g.init_sigma,", "init_sigma=5.0,")],
    "init_sigma=5.0 (initial pools)": [
        (EXP, "g.population, states, g.init_sigma)", "g.population, states, 5.0)")
    ],
    "pool 0's members shared to every pool": [
        (EXP, "share_fitness(members[:, b], fitness", "share_fitness(members[:, 0], fitness")
    ],
    "epsilon=0.5 (experiment)": [(EXP, "epsilon=st.epsilon,", "epsilon=0.5,")],
    "epsilon=0.5 (lifetime.evaluate)": [
        (LIFE, "_fixed(fixed, R), float(epsilon),", "_fixed(fixed, R), 0.5,")
    ],
    "exact=True (experiment)": [(EXP, "exact=st.search == Search.exact,", "exact=True,")],
    "exact=True (lifetime.evaluate)": [
        (LIFE, "bool(exact), np.ascontiguousarray(alpha", "True, np.ascontiguousarray(alpha")
    ],
    "alpha_decay=1.0 (experiment)": [
        (EXP, "alpha_schedule(st.alpha0, st.alpha_decay,", "alpha_schedule(st.alpha0, 1.0,")
    ],
    "alpha_decay=1.0 (lifetime.evaluate)": [
        (
            LIFE,
            "np.ascontiguousarray(alpha, dtype=np.float64), permutations(n)",
            "np.full(E, float(alpha[0])), permutations(n)",
        )
    ],
    "drop ~hard (both breedings)": [
        (POOLS, "soft = ~hard & (rng.random(n) < p_soft)", "soft = rng.random(n) < p_soft"),
        (POOLS, "if soft[j] and not hard[j]:", "if soft[j]:"),
    ],
    "drop ~hard (numba breeding only)": [(POOLS, "if soft[j] and not hard[j]:", "if soft[j]:")],
    "parent 2 = parent 1 (both breedings)": [
        (POOLS, "pool[parent1[j]], pool[parent2[j]]", "pool[parent1[j]], pool[parent1[j]]"),
        (POOLS, "crossover(parent1, parent2, alpha)", "crossover(parent1, parent1, alpha)"),
    ],
    "roulette on -fitness (both roulettes)": [
        (
            OPS,
            "np.asarray(fitness, dtype=np.float64) - np.min(fitness) + 1e-6",
            "-np.asarray(fitness, dtype=np.float64) + np.max(fitness) + 1e-6",
        ),
        (
            POOLS,
            "weights = fitness - fitness.min() + 1e-6",
            "weights = fitness.max() - fitness + 1e-6",
        ),
    ],
    "roulette on -fitness (numba breeding only)": [
        (
            POOLS,
            "weights = fitness - fitness.min() + 1e-6",
            "weights = fitness.max() - fitness + 1e-6",
        ),
    ],
}


def apply(copy: Path, edits) -> None:
    for rel, old, new in edits:
        path = copy / rel
        text = path.read_text()
        if text.count(old) != 1:
            raise SystemExit(f"{rel}: '{old}' found {text.count(old)} times, expected once")
        path.write_text(text.replace(old, new))


def run_one(name: str, tests: list[str]) -> tuple[bool, list[str]]:
    with tempfile.TemporaryDirectory(prefix="coevo-mutant-") as tmp:
        copy = Path(tmp)
        for folder in ("coevo", "conf", "tests"):
            shutil.copytree(
                ROOT / folder, copy / folder, ignore=shutil.ignore_patterns("__pycache__")
            )
        apply(copy, MUTANTS[name])
        env = {**os.environ, "PYTHONPATH": str(copy)}
        cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-rf"]
        done = subprocess.run(
            [*cmd, *tests], cwd=copy, env=env, capture_output=True, text=True, check=False
        )
        failed = re.findall(r"^FAILED (\S+)", done.stdout, flags=re.M)
        return done.returncode == 0, failed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tests", nargs="+", default=["tests/test_bite.py"])
    parser.add_argument("--only", nargs="+", default=None, help="substrings of mutant names")
    args = parser.parse_args()
    names = [n for n in MUTANTS if not args.only or any(s in n for s in args.only)]
    for name in names:
        survived, failed = run_one(name, args.tests)
        verdict = "SURVIVED" if survived else "killed by " + ", ".join(failed or ["(error)"])
        print(f"{name:45s} {verdict}", flush=True)


if __name__ == "__main__":
    main()
