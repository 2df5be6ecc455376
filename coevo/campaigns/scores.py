"""What a claim is about, one number a run (docs/campaigns.md, "Statistics"): the final
generation's mean trial fitness (eq 13), the final best-so-far, or the area under the mean curve
per robot-step; and the curves the campaign figures draw, against robot-steps."""

from __future__ import annotations

import numpy as np
import pandas as pd

from coevo import tasks


def robot_steps_per_generation(config: dict) -> int:
    """The budget of one generation: trials x episodes x robots x steps (docs/alternatives.md)."""
    task = tasks.get(config["simulator"]["name"])
    ga = config["ga"]
    return int(ga["trials"] * ga["episodes"] * task.robots * config["simulator"]["steps"])


def curves(results) -> pd.DataFrame:
    """The generations of ``results`` (a [`Results`][coevo.analysis.load.Results]) as
    ``task, seed, config_hash, generation, robot_steps, fitness_mean, best_so_far``."""
    g = results.generations
    keep = ["task", "seed", "config_hash", "generation", "fitness_mean"]
    frame = g[keep].copy()
    frame["best_so_far"] = g.get("best_so_far", np.nan)
    per = {h: robot_steps_per_generation(results.config(h)) for h in frame.config_hash.unique()}
    frame["robot_steps"] = frame.generation * frame.config_hash.map(per)
    return frame.sort_values(["config_hash", "generation"], ignore_index=True)


def run_scores(curve: pd.DataFrame) -> pd.DataFrame:
    """One row a run of :func:`curves`' frame: ``final_mean`` (the last generation's mean trial
    fitness), ``best_so_far`` (its best-so-far, NaN without ``ga.assess``) and ``auc`` (the mean of
    the mean-fitness curve over generations: its area per robot-step, as every generation spends the
    same robot-steps)."""
    by = curve.groupby("config_hash", sort=False)
    last = by.tail(1).set_index("config_hash")
    out = pd.DataFrame(
        {
            "task": last.task,
            "seed": last.seed.astype(np.int64),
            "final_mean": last.fitness_mean,
            "best_so_far": last.best_so_far,
            "auc": by.fitness_mean.mean(),
        }
    )
    return out.reset_index()
