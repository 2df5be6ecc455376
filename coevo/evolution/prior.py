"""Inherited structure priors (``structure.prior=inherited``), the paper's second proposal
(Section V): "learned structures of other agents may be a good prior knowledge for the structure of
newborn agents".

The rule: after each generation, the prior of the next one is the mean of the final Zero-Order
tables ``V`` (eq 11) of the best tenth of the generation's trials (by trial fitness, eq 13; at
least one trial), over those trials and all their robots, with equal weights. Every robot of every
trial of the next generation starts from ``prior_weight`` times that table instead of zeros, and
the prior's best structure (the maximum of eq 8 under the table) is one of its search candidates in
every episode (see [`inject_candidate`][]). Generation 1 has no previous generation: its robots
start from zeros, as in the paper.
"""

from __future__ import annotations

import math

import numpy as np

PRIOR_TOP = 0.1  # the share of a generation's trials whose learned tables make the next prior


def inherited_prior(values: np.ndarray, fitness: np.ndarray, top: float = PRIOR_TOP) -> np.ndarray:
    """The prior table ``(n, n)`` from a generation's final tables ``values`` ``(T, R, n, n)`` and
    trial fitness ``(T,)``: the mean over the best ``ceil(top * T)`` trials (ties by trial index)
    and their robots."""
    fitness = np.asarray(fitness)
    k = max(1, math.ceil(top * fitness.size))
    best = np.argsort(-fitness, kind="stable")[:k]
    return np.asarray(values)[best].mean(axis=(0, 1))


def prior_structure(table: np.ndarray, perms: np.ndarray) -> int:
    """The structure (row of ``perms``) maximising eq (8) under ``table``; the first on a tie."""
    table = np.asarray(table)
    totals = table[np.arange(perms.shape[1]), perms].sum(axis=1)
    return int(np.argmax(totals))


def inject_candidate(candidates: np.ndarray, structure: int) -> np.ndarray:
    """The stochastic search's candidates ``(T, E, R, K)`` with the first of every episode's K
    replaced by ``structure`` (in place; returned). The search keeps the first strict maximum, so
    a newborn starts from the prior's best structure, and can return to it in every episode."""
    candidates[..., 0] = structure
    return candidates
