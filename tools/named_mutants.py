"""The issue's named one-line mutants, applied by hand and run against the tests (docs/mutation.md).

Each mutant is applied to a copy of the checkout (``coevo/``, ``conf/``, ``tests/`` and
``pyproject.toml`` in a temporary folder put first on ``PYTHONPATH``), so the checkout itself is
never edited. For every mutant the script runs a selection of test files and reports whether the
mutant survives (all pass) or is killed (some test fails), with the failing tests. A mutant "in
both breedings" (or both roulettes) also changes the NumPy oracle in ``tests/oracles.py`` that
the compiled breeding is held to, so that the bit-for-bit comparison cannot tell them apart.

One copy serves every mutant: the files a mutant changed are put back after its tests and their
compiled caches removed, so numba compiles the copy once and then only the mutated files (it
checks each cache against its source file's stamp; the compiled functions of ``pools.py`` call
only code of their own file).

    python tools/named_mutants.py --check              # each replacement matches once (no tests)
    python tools/named_mutants.py                      # every mutant, tests/test_settings.py and
                                                       # tests/evolution/test_evolution.py
    python tools/named_mutants.py --tests tests/kernel/test_kernel.py tests/test_experiment.py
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
EXP, POOLS, LIFE, ORACLES = (
    "coevo/experiment.py",
    "coevo/evolution/pools.py",
    "coevo/lifetime.py",
    "tests/oracles.py",  # the NumPy breeding the compiled one is held to (a test oracle)
)

# the setting-by-setting tests, and the compiled breeding held to the NumPy oracle to the bit
DEFAULT_TESTS = ["tests/test_settings.py", "tests/evolution/test_evolution.py"]

# name -> [(file, old, new)]: every replacement must match exactly once (--check)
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
    # the run gives st.epsilon twice (to draw_lifetimes and to evaluate): both get 0.5
    "epsilon=0.5 (experiment)": [
        (EXP, "            epsilon=st.epsilon,\n", "            epsilon=0.5,\n"),
        (EXP, "epsilon=st.epsilon, exact=exact,", "epsilon=0.5, exact=exact,"),
    ],
    "epsilon=0.5 (lifetime.evaluate)": [
        (LIFE, "fixed=fixed, epsilon=epsilon,", "fixed=fixed, epsilon=0.5,")
    ],
    # one variable feeds both draw_lifetimes and evaluate
    "exact=True (experiment)": [(EXP, "exact = st.search == Search.exact", "exact = True")],
    "exact=True (lifetime.evaluate)": [(LIFE, "exact=exact, window=E", "exact=True, window=E")],
    "alpha_decay=1.0 (experiment)": [
        (EXP, "alpha_schedule(st.alpha0, st.alpha_decay,", "alpha_schedule(st.alpha0, 1.0,")
    ],
    "alpha_decay=1.0 (lifetime.evaluate)": [
        (
            LIFE,
            "_inputs(task, params, masks, draws, alpha,",
            "_inputs(task, params, masks, draws, np.full(E, float(alpha[0])),",
        )
    ],
    "drop ~hard (both breedings)": [
        (POOLS, "if soft[j] and not hard[j]:", "if soft[j]:"),
        (ORACLES, "soft = ~hard & (rng.random(n) < p_soft)", "soft = rng.random(n) < p_soft"),
    ],
    "drop ~hard (numba breeding only)": [(POOLS, "if soft[j] and not hard[j]:", "if soft[j]:")],
    "parent 2 = parent 1 (both breedings)": [
        (POOLS, "pool[parent1[j]], pool[parent2[j]]", "pool[parent1[j]], pool[parent1[j]]"),
        (ORACLES, "crossover(parent1, parent2, alpha)", "crossover(parent1, parent1, alpha)"),
    ],
    "roulette on -fitness (both roulettes)": [
        (
            POOLS,
            "weights = fitness - fitness.min() + 1e-6",
            "weights = fitness.max() - fitness + 1e-6",
        ),
        (
            ORACLES,
            "np.asarray(fitness, dtype=np.float64) - np.min(fitness) + 1e-6",
            "-np.asarray(fitness, dtype=np.float64) + np.max(fitness) + 1e-6",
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


def mutate(texts: dict[str, str], edits) -> list[str]:
    """Apply ``edits`` in order to ``texts`` (path -> text, changed in place); the problems, one a
    replacement that does not match exactly once."""
    problems = []
    for rel, old, new in edits:
        found = texts[rel].count(old)
        if found != 1:
            problems.append(f"{rel}: {old!r} found {found} times, expected once")
        else:
            texts[rel] = texts[rel].replace(old, new)
    return problems


def check(names: list[str]) -> bool:
    """Whether every replacement of the mutants ``names`` matches exactly once in the checkout."""
    ok = True
    for name in names:
        files = {rel for rel, _, _ in MUTANTS[name]}
        texts = {rel: (ROOT / rel).read_text() if (ROOT / rel).exists() else "" for rel in files}
        problems = mutate(texts, MUTANTS[name])
        ok = ok and not problems
        print(f"{name:45s} {'ok' if not problems else '; '.join(problems)}", flush=True)
    return ok


def copy_tree(copy: Path) -> None:
    """The checkout's ``coevo/``, ``conf/``, ``tests/`` and ``pyproject.toml`` (pytest's
    settings) into ``copy``, with their modification times."""
    for folder in ("coevo", "conf", "tests"):
        shutil.copytree(ROOT / folder, copy / folder, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy2(ROOT / "pyproject.toml", copy / "pyproject.toml")


def forget(path: Path) -> None:
    """Remove the compiled caches of one source file (Python's and numba's, in ``__pycache__``)."""
    for cached in (path.parent / "__pycache__").glob(f"{path.stem}.*"):
        cached.unlink()


def apply(copy: Path, edits) -> None:
    texts = {rel: (copy / rel).read_text() for rel, _, _ in edits}
    problems = mutate(texts, edits)
    if problems:
        raise SystemExit("; ".join(problems))
    for rel, text in texts.items():
        forget(copy / rel)
        (copy / rel).write_text(text)


def restore(copy: Path, edits) -> None:
    """Put back the checkout's version of the files ``edits`` changed (and drop their caches)."""
    for rel in {rel for rel, _, _ in edits}:
        forget(copy / rel)
        shutil.copy2(ROOT / rel, copy / rel)


def run_one(copy: Path, name: str, tests: list[str]) -> tuple[bool, list[str]]:
    """Run ``tests`` in ``copy`` with the mutant ``name`` applied, then undo it."""
    apply(copy, MUTANTS[name])
    try:
        env = {**os.environ, "PYTHONPATH": str(copy)}
        cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-rf"]
        done = subprocess.run(
            [*cmd, *tests], cwd=copy, env=env, capture_output=True, text=True, check=False
        )
    finally:
        restore(copy, MUTANTS[name])
    failed = re.findall(r"^FAILED (\S+)", done.stdout, flags=re.M)
    return done.returncode == 0, failed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tests", nargs="+", default=DEFAULT_TESTS)
    parser.add_argument("--only", nargs="+", default=None, help="substrings of mutant names")
    parser.add_argument(
        "--check", action="store_true", help="only check that every replacement matches once"
    )
    args = parser.parse_args()
    names = [n for n in MUTANTS if not args.only or any(s in n for s in args.only)]
    if args.check:
        sys.exit(0 if check(names) else 1)
    with tempfile.TemporaryDirectory(prefix="coevo-mutants-") as tmp:
        copy = Path(tmp)
        copy_tree(copy)
        for name in names:
            survived, failed = run_one(copy, name, args.tests)
            verdict = "SURVIVED" if survived else "killed by " + ", ".join(failed or ["(error)"])
            print(f"{name:45s} {verdict}", flush=True)


if __name__ == "__main__":
    main()
