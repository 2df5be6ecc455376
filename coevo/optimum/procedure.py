"""How the optimum is searched (docs/optimum.md): options, stages and their random streams."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, replace

import numpy as np

from coevo.errors import OptimumError
from coevo.streams import STREAMS

JSON_NAME = "optimum.json"
PARQUET_NAME = "optimum.parquet"
STAGES = ("screen", "refine", "select", "confirm", "sample")
STREAM_ROOT = 1000  # spawn_key (1000, stage, stream): never one of a run's (stream, generation)

ProgressFn = Callable[[str, int, int], None]  # (stage, done, total)


@dataclass
class Procedure:
    """How the optimum is searched; ``None``: the structure mode's default (fixed / learned)."""

    screen_trials: int | None = None  # 8 / 1
    refine: int = 4096  # classes kept after the screen
    refine_trials: int | None = None  # 64 / 16
    top: int = 256  # classes kept after the refine stage
    select_trials: int | None = None  # 512 / 128
    target_se: float = 0.001  # the winner's standard error, at most
    max_trials: int = 400_000  # the confirm stage's trials, at most
    exhaustive_limit: int = 2**22  # search every set when there are at most this many
    sample: int = 2**20  # otherwise, this many sets drawn uniformly (with replacement)

    def resolved(self, learned: bool) -> Procedure:
        defaults = {"screen_trials": (8, 1), "refine_trials": (64, 16), "select_trials": (512, 128)}
        return replace(
            self, **{k: v[learned] for k, v in defaults.items() if getattr(self, k) is None}
        )

    def check(self) -> None:
        for name, value in asdict(self).items():
            low = 2 if name in ("select_trials", "max_trials") else 1  # a spread needs two trials
            if name != "target_se" and value is not None and value < low:
                raise OptimumError(f"--{name.replace('_', '-')} {value} is out of range: >= {low}")
        if self.top > self.refine:
            raise OptimumError(f"--top {self.top} must be at most --refine {self.refine}")
        if not self.target_se > 0:
            raise OptimumError(f"--target-se {self.target_se} is out of range: must be > 0")


def stage_streams(seed: int, stage: str) -> dict[str, np.random.Generator]:
    key = (STREAM_ROOT, STAGES.index(stage))
    return {
        name: np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(*key, i)))
        for i, name in enumerate(STREAMS)
    }
