"""Purely parallel subsumption (Section I, Fig. 1): all behaviours run in parallel and the highest
layer whose behaviour is active becomes the controlling one.

A structure is an array of behaviour indices, **highest priority first** (layer 0 is the top). If no
layer is active the robot's velocity is left unchanged and no layer is credited (-1).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def subsumption_controller(mask: int, structure: np.ndarray) -> int:
    """The controlling layer for an activity bit mask: the first (highest) active layer, or -1."""
    for layer in range(structure.shape[0]):
        if (mask >> structure[layer]) & 1:
            return layer
    return -1


@njit(cache=True, inline="always")
def controller_table(structure: np.ndarray, out: np.ndarray) -> None:
    """``out[mask]`` = the controlling layer for every activity mask (``2**n`` of them for n
    behaviours): a per-episode lookup table."""
    for mask in range(out.shape[0]):
        out[mask] = subsumption_controller(mask, structure)
