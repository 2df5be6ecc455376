"""Synthetic run folders with numbers chosen for hand computation, laid out as coevo writes them:
full configs (composed), the folder from the config (the writer's variant rule), the tables with
the columns coevo writes, and a manifest. Used by the analysis tests."""

from __future__ import annotations

import copy
import functools
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml

from coevo.config import compose, to_dict
from coevo.results import run_dir, variant, write_json

G = 8  # generations of every synthetic run
OFF = 6  # ga.mutation_off_after: generations 7 and 8 are bred without mutation
K = 3  # ga.fitness_episodes (not the paper's 6: figures must read it from the runs)
SETTINGS = [f"ga.generations={G}", f"ga.mutation_off_after={OFF}", f"ga.fitness_episodes={K}"]
BASE = f"ga.fitness_episodes={K},ga.generations={G},ga.mutation_off_after={OFF}"  # their variant
HAND = "Stop>SlowDown>HurryUp>DontGoFast>PushMore"
SWAP = "SlowDown>Stop>HurryUp>DontGoFast>PushMore"  # Stop and SlowDown exchanged
REVERSED = "PushMore>DontGoFast>HurryUp>SlowDown>Stop"

# Generation mean fitness (eq 13) per case and seed, chosen so the summary is easy by hand.
MEANS = {
    "evolve_learn": {
        0: [-0.5, 0.0, 0.2, 0.3, 0.3, 0.4, 0.4, 0.4],
        1: [-0.3, 0.2, 0.4, 0.5, 0.5, 0.6, 0.6, 0.5],
        2: [-0.4, 0.1, 0.3, 0.4, 0.4, 0.5, 0.5, 0.6],
    },
    "hand_learn": {0: [0.8] * G, 1: [0.7] * G},
    "hand_fixed": {0: [1.0] * G, 1: [1.1] * G, 2: [0.9] * G},
}


@functools.cache
def defaults(case: str) -> dict:
    """The paper's default config of a case (what the writer names folders against)."""
    return to_dict(compose([f"case={case}"]))


@functools.cache
def base_config(case: str) -> dict:
    """The config of a synthetic run of ``case`` (seed 0), composed like ``coevo run``'s."""
    return to_dict(compose([f"case={case}", *SETTINGS]))


def means(case: str, seed: int, shift: float = 0.0) -> list[float]:
    """A seed outside MEANS gets seed 0's numbers; ``shift`` moves every generation."""
    return [m + shift for m in MEANS[case].get(seed, MEANS[case][0])]


def best(case: str, seed: int, shift: float = 0.0) -> list[float]:
    """Best trial of each generation: mean + 0.5, except one standout (evolve_learn seed 1,
    generation 3: 1.5)."""
    out = [m + 0.5 for m in means(case, seed, shift)]
    if (case, seed, shift) == ("evolve_learn", 1, 0.0):
        out[2] = 1.5
    return out


def rates(case: str, seed: int) -> tuple[list[float], list[float]]:
    if case.startswith("hand"):
        return [float("nan")] * G, [float("nan")] * G
    hard = [0.2, 0.2, 0.2, 0.19, 0.18 - 0.01 * seed, 0.17, 0.0, 0.0]
    soft = [0.5, 0.5, 0.48, 0.46, 0.44, 0.42 + 0.01 * seed, 0.0, 0.0]
    return hard, soft


def trajectory(case: str, seed: int) -> pd.DataFrame:
    rows = []
    ctrl = {
        0: ["none", "HurryUp", "PushMore", "Stop", "Stop"],
        1: ["none", "SlowDown", "SlowDown", "DontGoFast", "Stop"],
        2: ["none", "PushMore", "PushMore", "PushMore", "none"],
    }
    for k in range(5):
        for r in range(3):
            rows.append(
                {
                    "case": case,
                    "seed": seed,
                    "step": k,
                    "robot": r,
                    "z": 2.0 + 0.1 * r + 0.2 * k + 0.01 * seed,
                    "v": int(k),
                    "tilt": 10.0 - 2 * k,
                    "layer": 0,
                    "controlling": ctrl[r][k],
                    "reward": 0.1,
                }
            )
    return pd.DataFrame(rows)


def trials(case: str, seed: int) -> pd.DataFrame:
    """Two trials a generation. Final generation: every robot has the hand structure except robot
    0 of trial 1 (SWAP); trial 1 is the champion. Earlier generations: all REVERSED (must be
    ignored by the structure heatmap)."""
    rows = []
    for g in range(1, G + 1):
        for t in range(2):
            final = g == G
            rows.append(
                {
                    "case": case,
                    "seed": seed,
                    "generation": g,
                    "trial": t,
                    "fitness": 0.1 * t,
                    "structure_r0": (SWAP if t == 1 else HAND) if final else REVERSED,
                    "structure_r1": HAND if final else REVERSED,
                    "structure_r2": HAND if final else REVERSED,
                    "episode_reward": [0.0, 0.1],
                }
            )
    return pd.DataFrame(rows)


def set_key(config: dict, dotted: str, value) -> None:
    node = config
    *parents, last = dotted.split(".")
    for part in parents:
        node = node[part]
    node[last] = value


def make_run(
    root: Path, case: str, seed: int, changes: dict | None = None, shift: float = 0.0
) -> Path:
    """A complete run folder of ``case`` and ``seed`` with ``changes`` (dotted key -> value) to its
    config, where coevo would write it; its mean fitness is MEANS + ``shift``."""
    config = copy.deepcopy(base_config(case))
    config["seed"] = seed
    for key, value in (changes or {}).items():
        set_key(config, key, value)
    path = run_dir(root, case, seed, variant(config, defaults(case)))
    path.mkdir(parents=True)
    (path / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    overrides = [
        f"case={case}",
        f"seed={seed}",
        *SETTINGS,
        *(f"{k}={v}" for k, v in (changes or {}).items()),
    ]
    (path / "overrides.yaml").write_text(yaml.safe_dump(overrides))
    hard, soft = rates(case, seed)
    m = means(case, seed, shift)
    gens = pd.DataFrame(
        {
            "case": case,
            "seed": seed,
            "generation": np.arange(1, G + 1),
            "fitness_mean": m,
            "fitness_std": 0.1,
            "fitness_best": best(case, seed, shift),
            "fitness_min": -1.0,
            "fitness_median": m,
            "p_hard": hard,
            "p_soft": soft,
            "structure_mode": HAND,
            "structure_share": 0.5,
            "seconds": 0.01,
            "robot_steps_per_s": 1e6,
        }
    )
    gens.to_parquet(path / "generations.parquet", index=False)
    trials(case, seed).to_parquet(path / "trials.parquet", index=False)
    trajectory(case, seed).to_parquet(path / "trajectory.parquet", index=False)
    write_json(
        path / "champion.json",
        {
            "case": case,
            "seed": seed,
            "structures": [SWAP.split(">"), HAND.split(">"), HAND.split(">")],
        },
    )
    from coevo.config import config_hash

    write_json(
        path / "manifest.json",
        {
            "status": "complete",
            "coevo_version": "0.1.0",
            "code_digest": "synthetic",
            "config_hash": config_hash(config),
            "case": case,
            "seed": seed,
            "overrides": overrides,
            "final_fitness_mean": m[-1],
            "final_fitness_best": best(case, seed, shift)[-1],
            "timings": {"seconds": 0.5, "kernel_seconds": 0.4, "robot_steps": 1000},
        },
    )
    return path


def make_tree(root: Path) -> Path:
    """The synthetic sweep: every case and seed of MEANS at the defaults (of SETTINGS)."""
    for case, seeds in MEANS.items():
        for seed in seeds:
            make_run(root, case, seed)
    return root


def add_damage(root: Path) -> None:
    """One corrupt, one incomplete and one failed run folder."""
    bad = make_run(root, "hand_fixed", 7)
    (bad / "trials.parquet").write_bytes(b"not parquet at all")
    incomplete = root / "evolve_learn" / "seed=8"
    incomplete.mkdir(parents=True)
    (incomplete / "config.yaml").write_text("seed: 8\ncase: evolve_learn\n")
    failed = root / "evolve_learn" / "seed=9"
    failed.mkdir()
    write_json(failed / "failed.json", {"status": "failed", "error": "RuntimeError: boom\nmore"})


def build_figures(analysis) -> list[tuple[str, str, Any]]:
    """(file stem, task, figure) for every figure ``coevo plot`` draws of ``analysis``, drawn here
    (its warnings added to ``analysis.warnings``)."""
    from coevo.analysis.draw import quiet
    from coevo.analysis.plot import figure_jobs

    with quiet():
        drawn = [(stem, task, job(analysis.warnings)) for stem, task, job in figure_jobs(analysis)]
    return [(stem, task, fig) for stem, task, fig in drawn if fig is not None]
