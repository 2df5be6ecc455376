"""Mutation-rate adaptation (eqs 26-27) and the switch-off of mutation in the last generations."""

from __future__ import annotations

import math
from collections.abc import Sequence


def fitness_derivative(fbar: Sequence[float], m: int, l1: int, l2: int) -> float:
    """Eq (26) at generation m >= L2 + 1 (docs/method.md §5; ``fbar[k - 1]``: generation k's)."""
    if m < l2 + 1:
        raise ValueError(f"eq (26) needs m >= L2 + 1 = {l2 + 1}, got m = {m}")
    recent = sum(fbar[k - 1] for k in range(m - l1, m + 1))
    older = sum(fbar[k - 1] for k in range(m - l2, m - l1 + 2))
    scale = abs(fbar[m - 1])
    if scale == 0.0:
        return 0.0 if recent == older else math.copysign(math.inf, recent - older)
    return (recent - older) / scale


def mutation_rate_step(
    p: float, d: float, eta: float, theta: float, kappa: float, gamma: float
) -> float:
    """Eq (27): ``eta * p`` if D < -theta (fitness degrades), ``min(1, kappa * p)`` if |D| < gamma
    (fitness stagnates), else ``p``."""
    if d < -theta:
        return eta * p
    if abs(d) < gamma:
        return min(1.0, kappa * p)
    return p


def mutation_on(generation: int, off_after: int) -> bool:
    """Whether the population of ``generation`` is bred with mutation (off after ``off_after``)."""
    return generation <= off_after
