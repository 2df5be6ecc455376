"""Purely parallel subsumption (Section I, Fig. 1; docs/method.md §3): the highest active layer
controls (structures highest layer first; none active: -1)."""

from __future__ import annotations

from functools import cache

import numpy as np

from coevo.agent.structure import permutations


def subsumption_controller(mask: int, structure) -> int:
    """The controlling layer for an activity bit mask: the first (highest) active layer, or -1."""
    for layer in range(structure.shape[0]):
        if (mask >> structure[layer]) & 1:
            return layer
    return -1


@cache
def controller_codes(n: int) -> np.ndarray:
    """Every structure's subsumption table, ``(n!, 2**n)`` int8, read-only: ``codes[p, mask]`` is
    ``layer * 16 + behaviour`` of the controlling layer, or -1 when none is active."""
    perms = permutations(n)
    codes = np.full((perms.shape[0], 1 << n), -1, dtype=np.int8)
    for p, structure in enumerate(perms):
        for mask in range(1 << n):
            layer = subsumption_controller(mask, structure)
            if layer >= 0:
                codes[p, mask] = layer * 16 + structure[layer]
    codes.flags.writeable = False
    return codes
