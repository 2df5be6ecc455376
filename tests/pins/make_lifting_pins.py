"""Write ``lifting.json`` and ``navigation.json``: today's numbers of the tasks, pinned (see
test_pins.py). Lifting's were made before the task contract; navigation's when it landed.

Run it only to re-pin deliberately, after a change that is *meant* to alter the lifting numbers,
and say why in the commit: ``python tests/pins/make_lifting_pins.py``.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pandas as pd

HERE = Path(__file__).resolve().parent
TIMING = ("seconds", "robot_steps_per_s")
CASES = ("evolve_learn", "evolve_fixed", "hand_learn", "hand_fixed")
# name -> overrides: the four cases at seeds 0 and 1, and the search, exploration and sampling
# variants the issue names, at paper size.
RUNS = {
    **{f"{c}-seed{s}": [f"case={c}", f"seed={s}"] for c in CASES for s in (0, 1)},
    "evolve_learn-exact": ["case=evolve_learn", "structure.search=exact"],
    "hand_learn-exact": ["case=hand_learn", "structure.search=exact"],
    "evolve_learn-epsilon": ["case=evolve_learn", "structure.epsilon=0.1"],
    "evolve_learn-balanced": ["case=evolve_learn", "ga.sampling=balanced"],
    "evolve_learn-constants": [
        "case=evolve_learn",
        "simulator.side=2.0",
        "simulator.dt=0.01",
        "simulator.tau0=8.0",
        "simulator.steps=50",
    ],
}
# navigation, at paper size: the four cases and the reversed hand structure
NAVIGATION = {
    **{f"navigation-{c}": ["simulator=navigation", f"case={c}"] for c in CASES},
    "navigation-reversed": [
        "simulator=navigation",
        "case=hand_fixed",
        "structure.order=[GoForward,SeekGoal,AvoidObstacle,Stop]",
    ],
}
FILES = {"lifting.json": RUNS, "navigation.json": NAVIGATION}
TRIAL_COLUMNS = ("generation", "trial", "fitness", "episode_reward")
CHAMPION_KEYS = (
    "case", "seed", "generation", "trial", "fitness", "behaviour_order", "behaviours",
    "structures", "values", "replay",
)  # fmt: skip


def column_digest(values) -> str:
    """SHA-256 of a column's values: exact bytes for numbers, one line a value for text."""
    first = values.iloc[0] if len(values) else None
    if isinstance(first, list | np.ndarray):
        data = np.ascontiguousarray(np.stack(list(values)).astype(np.float64)).tobytes()
    elif not (pd.api.types.is_numeric_dtype(values) or pd.api.types.is_bool_dtype(values)):
        data = "\n".join(map(str, values)).encode()
    else:
        data = np.ascontiguousarray(values.to_numpy()).tobytes()
    return hashlib.sha256(data).hexdigest()


def frame_digests(frame: pd.DataFrame, columns) -> dict[str, str]:
    return {c: column_digest(frame[c]) for c in columns}


def pin(result) -> dict:
    """What is pinned of one run: the generation table as numbers, digests of the rest."""
    gen = result.generations.drop(columns=[c for c in TIMING if c in result.generations])
    gen = gen.drop(columns=["task", "case", "variant", "seed", "group_hash", "config_hash"])
    trial_cols = [
        *TRIAL_COLUMNS,
        *(c for c in result.trials if c.startswith(("ind_", "structure_"))),
    ]
    champion = {k: result.champion[k] for k in CHAMPION_KEYS}
    return {
        "generations": {c: gen[c].tolist() for c in gen},
        "trials": frame_digests(result.trials, trial_cols),
        "trajectory": frame_digests(
            result.trajectory,
            [
                c
                for c in result.trajectory
                if c not in ("task", "case", "variant", "group_hash", "config_hash")
            ],
        ),
        "champion": hashlib.sha256(json.dumps(champion, sort_keys=True).encode()).hexdigest(),
    }


def compute(name: str) -> dict:
    """The pin of a run: its tables as a run folder holds them (with the run's identity)."""
    from coevo.config import compose, to_config
    from coevo.experiment import run
    from coevo.results.tables import identify, identity

    config = compose({**RUNS, **NAVIGATION}[name])
    result = run(to_config(config))
    who = identity(config, None)
    result.tables = {k: identify(t, who) for k, t in result.tables.items()}
    return pin(result)


if __name__ == "__main__":
    import sys

    for file, runs in FILES.items():
        if sys.argv[1:] and file not in sys.argv[1:]:
            continue
        data = {name: compute(name) for name in runs}
        (HERE / file).write_text(json.dumps(data, indent=1) + "\n")
        print(f"pinned {len(data)} runs in {HERE / file}")
