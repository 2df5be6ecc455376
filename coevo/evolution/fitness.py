"""Fitness of trials (eq 13) and its sharing among the behaviours that took part (eq 14)."""

from __future__ import annotations

import numpy as np


def trial_fitness(episode_reward: np.ndarray, window: int) -> np.ndarray:
    """Eq (13): mean team reward per step over the last ``window`` episodes, ``(T, E) -> (T,)``.

    Episodes have equal lengths, so this is the mean of the per-episode means.
    """
    return np.asarray(episode_reward)[:, -window:].mean(axis=1)


def share_fitness(members: np.ndarray, trial_fit: np.ndarray, population: int) -> np.ndarray:
    """Eq (14): each individual's fitness is the mean fitness of the trials it joined.

    ``members`` (T,) is the individual each trial drew from this pool. One that joined no trial
    gets the pool's lowest fitness of the generation.
    """
    counts = np.bincount(members, minlength=population)
    sums = np.bincount(members, weights=trial_fit, minlength=population)
    joined = counts > 0
    fitness = np.empty(population)
    fitness[joined] = sums[joined] / counts[joined]
    fitness[~joined] = fitness[joined].min()
    return fitness
