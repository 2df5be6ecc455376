"""What ``coevo tune`` and ``coevo compare`` do, from Python: the campaign's runs go through the
same sweep as ``coevo sweep`` (joblib or Dask workers; complete runs are kept, so both resume),
into the campaign's folder of the results tree."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from coevo import api
from coevo.analysis.load import load
from coevo.campaigns import compare, spec, tune
from coevo.campaigns.scores import curves, run_scores
from coevo.results.durable import write_text

TUNING = "tuning"  # the tuning's run folders, below the campaign's folder
COST = "cost.csv"  # what the campaign's runs cost, written by coevo compare


def sweeper(out: Path, jobs: int, backend: str, scheduler: str | None, threads: int):
    """``run(overrides)``: one sweep into ``out`` with the command's workers, its results."""

    def run(overrides: list[str]):
        return api.sweep(overrides, out, jobs=jobs, backend=backend, scheduler=scheduler,
                         threads=threads)  # fmt: skip

    return run


def tune_campaign(
    words: Sequence[str],
    out: Path | str = "outputs/campaigns",
    *,
    jobs: int = 0,
    backend: str = "loky",
    scheduler: str | None = None,
    threads: int = 0,
    storage: str | None = None,
    on_trial: Callable[[str, str, int, float], None] | None = None,
) -> dict:
    """``coevo tune campaign=NAME``: every method's tuned overrides (also in ``tuned.yaml``)."""
    c = spec.load(words)
    run = sweeper(tune.folder(out, c) / TUNING, jobs, backend, scheduler, threads)

    def evaluate(task: str, method: str, extra: list[str]) -> float:
        words = [*spec.run_overrides(c, method, task, extra), f"seeds={c.tuning.seeds}"]
        values = run_scores(curves(run(words)))[c.tuning.statistic].to_numpy(dtype=float)
        return float(np.mean(values))

    return tune.tune(c, out, evaluate, storage=storage, on_trial=on_trial)


def compare_campaign(
    words: Sequence[str],
    out: Path | str = "outputs/campaigns",
    *,
    jobs: int = 0,
    backend: str = "loky",
    scheduler: str | None = None,
    threads: int = 0,
    on_sweep: Callable[[list[str]], None] | None = None,
):
    """``coevo compare campaign=NAME``: the claims table (also ``claims.csv`` and the rest in the
    campaign's folder)."""
    c = spec.load(words)
    entries = compare.plan(c, tune.read_tuned(out, c))
    sweep = sweeper(tune.folder(out, c) / compare.RUNS, jobs, backend, scheduler, threads)

    def run(overrides: list[str]):
        results = sweep(overrides)
        if on_sweep is not None:
            on_sweep(overrides)
        return results

    scores, lines = compare.evaluate(c, entries, run)
    table = compare.claims(c, scores)
    compare.write(c, out, scores, lines, table)
    here = tune.folder(out, c)
    write_text(here / COST, cost(here).to_csv(index=False))
    return table


def cost(here: Path) -> pd.DataFrame:
    """What the campaign's runs cost (``cost.csv``): per part (tuning, evaluation) the runs, the
    search's robot-steps, the best-so-far's valuation robot-steps and the runs' seconds."""
    rows = []
    for part, name in (("tuning", TUNING), ("evaluation", compare.RUNS)):
        if not (here / name).is_dir():
            continue
        results = load(here / name)
        g = results.generations
        manifests = [results.manifest(h) for h in results.runs.config_hash]
        rows.append({
            "part": part, "runs": len(manifests),
            "robot_steps": sum(m["timings"]["robot_steps"] for m in manifests),
            "assess_robot_steps": int(g.get("assess_robot_steps", pd.Series(dtype=float)).sum()),
            "run_seconds": round(sum(m["timings"]["seconds"] for m in manifests), 1),
        })  # fmt: skip
    return pd.DataFrame(rows)
