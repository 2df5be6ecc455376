"""Fitness of trials (eq 13) and its sharing among the behaviours that took part (eq 14)."""

from __future__ import annotations

import numpy as np


def trial_fitness(episode_reward: np.ndarray, window: int) -> np.ndarray:
    """Eq (13): mean team reward per step over the last ``window`` episodes, ``(T, E) -> (T,)``."""
    return np.asarray(episode_reward)[:, -window:].mean(axis=1)


def share_fitness(members: np.ndarray, trial_fit: np.ndarray, population: int) -> np.ndarray:
    """Eq (14): the mean fitness of the trials each individual joined (``members`` (T,)); one that
    joined none gets the pool's lowest fitness of the generation."""
    counts = np.bincount(members, minlength=population)
    sums = np.bincount(members, weights=trial_fit, minlength=population)
    joined = counts > 0
    fitness = np.empty(population)
    fitness[joined] = sums[joined] / counts[joined]
    fitness[~joined] = fitness[joined].min()
    return fitness


def lifetime_credit(
    trial_fit: np.ndarray, credit_sum: np.ndarray, credit_steps: np.ndarray, weight: float
) -> np.ndarray:
    """Each behaviour's credit in each trial (``ga.credit=lifetime``, docs/beyond.md),
    ``(T,), (T, n) -> (T, n)``: ``(1 - weight) * trial_fit + weight * credit_sum / credit_steps``
    where it controlled, else ``trial_fit``."""
    fit = np.asarray(trial_fit, dtype=np.float64)[:, None]
    steps = np.asarray(credit_steps)
    controlled = steps > 0
    own = np.divide(credit_sum, steps, out=np.zeros(steps.shape), where=controlled)
    return np.where(controlled, (1.0 - weight) * fit + weight * own, fit)


def optimistic_fitness(members: np.ndarray, trial_fit: np.ndarray, population: int) -> np.ndarray:
    """``ga.credit=optimistic``: eq 14 with the best fitness of the trials joined, not the mean."""
    fitness = np.full(population, -np.inf)
    np.maximum.at(fitness, members, np.asarray(trial_fit, dtype=np.float64))
    joined = np.isfinite(fitness)
    fitness[~joined] = fitness[joined].min()
    return fitness
