"""Named, independent random streams derived from the run's seed: ``SeedSequence(seed,
spawn_key=(stream, generation))``, hence common random numbers (docs/method.md §7,
docs/reproducibility.md)."""

from __future__ import annotations

import numpy as np

# A new stream goes at the end: a stream's seed holds its index, so the others keep theirs. The
# last three: docs/method.md §9 (``structures``, ``assess``) and §10 (``behaviours``).
STREAMS = (
    "init", "breed", "draws", "world", "search", "ties", "explore", "replay", "structures",
    "assess", "behaviours",
)  # fmt: skip


def stream(seed: int, name: str, generation: int = 0) -> np.random.Generator:
    """The Generator of stream ``name`` at ``generation`` for this seed."""
    key = (STREAMS.index(name), generation)
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=key)))


class Streams(dict):
    """All streams of one generation by name, each made when first asked for (30 µs each)."""

    def __init__(self, seed: int, generation: int):
        super().__init__()
        self.seed, self.generation = seed, generation

    def __missing__(self, name: str) -> np.random.Generator:
        if name not in STREAMS:
            raise KeyError(name)
        self[name] = stream(self.seed, name, self.generation)
        return self[name]


generation_streams = Streams
