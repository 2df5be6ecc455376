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


def lifetime_credit(
    trial_fit: np.ndarray, credit_sum: np.ndarray, credit_steps: np.ndarray, weight: float
) -> np.ndarray:
    """Each behaviour's credit in each trial (``ga.credit=lifetime``), ``(T,), (T, n) -> (T, n)``.

    ``own = credit_sum / credit_steps``: the mean reward per robot-step the behaviour received while
    it was the controlling behaviour (over the fitness window), and

        credit = (1 - weight) * trial_fit + weight * own     where it controlled at least once,
        credit = trial_fit                                     where it never controlled

    (a behaviour with no lifetime evidence is credited as in eq 14). Both terms are rewards per
    robot-step, so the blend mixes like with like; ``weight = 0`` is eq (14) exactly.
    """
    fit = np.asarray(trial_fit, dtype=np.float64)[:, None]
    steps = np.asarray(credit_steps)
    controlled = steps > 0
    own = np.divide(credit_sum, steps, out=np.zeros(steps.shape), where=controlled)
    return np.where(controlled, (1.0 - weight) * fit + weight * own, fit)


def optimistic_fitness(members: np.ndarray, trial_fit: np.ndarray, population: int) -> np.ndarray:
    """``ga.credit=optimistic`` (lenient cooperative co-evolution): each individual's fitness is the
    best fitness of the trials it joined, not the mean; one that joined none gets the pool's lowest
    fitness of the generation (as in eq 14)."""
    fitness = np.full(population, -np.inf)
    np.maximum.at(fitness, members, np.asarray(trial_fit, dtype=np.float64))
    joined = np.isfinite(fitness)
    fitness[~joined] = fitness[joined].min()
    return fitness
