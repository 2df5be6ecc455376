"""Inherited structure priors (``structure.prior=inherited``, the paper's Section V proposal): the
rule is settled in docs/beyond.md."""

from __future__ import annotations

import math

import numpy as np

PRIOR_TOP = 0.1  # the share of a generation's trials whose learned tables make the next prior


def inherited_prior(values: np.ndarray, fitness: np.ndarray, top: float = PRIOR_TOP) -> np.ndarray:
    """The prior ``(n, n)``: the mean of the final tables ``values`` ``(T, R, n, n)`` of the best
    ``ceil(top * T)`` trials by fitness ``(T,)`` (ties by trial index) and their robots."""
    fitness = np.asarray(fitness)
    k = max(1, math.ceil(top * fitness.size))
    best = np.argsort(-fitness, kind="stable")[:k]
    return np.asarray(values)[best].mean(axis=(0, 1))


def prior_structure(table: np.ndarray, perms: np.ndarray) -> int:
    """The structure (row of ``perms``) maximising eq (8) under ``table``; the first on a tie."""
    totals = np.asarray(table)[np.arange(perms.shape[1]), perms].sum(axis=1)
    return int(np.argmax(totals))


def inject_candidate(candidates: np.ndarray, structure: int) -> np.ndarray:
    """The stochastic search's candidates ``(T, E, R, K)`` with the first of every episode's K
    replaced by ``structure`` (in place; returned)."""
    candidates[..., 0] = structure
    return candidates
