"""Evolved structures (``structure.mode=evolved``, docs/method.md §9): a genetic pool whose
individuals are structures, permutations of the task's behaviours (highest layer first). A trial
draws one structure as it draws one individual from each behaviour pool, and every robot of the
trial runs it; nothing is learned. A structure's fitness is eq (14): the mean fitness of the
trials it joined. Breeding: the elites and roulette selection of the behaviour pools, order
crossover (OX1) with ``ga.p_crossover`` and swap mutation at the hard-mutation rate.

Every draw comes from the ``structures`` stream (generation 0: the initial pool; generation m: the
trial draws, then the breeding), which no other part of a run reads, so no other number moves."""

from __future__ import annotations

import numpy as np

from coevo.evolution.pools import draw_trials, roulette


def random_structures(rng: np.random.Generator, count: int, n: int) -> np.ndarray:
    """``count`` uniformly random permutations of ``range(n)``, ``(count, n)`` int64 (the order of
    n i.i.d. uniforms is uniform over the n! permutations)."""
    return np.argsort(rng.random((count, n)), axis=1, kind="stable").astype(np.int64)


def structure_rows(structures: np.ndarray, perms: np.ndarray) -> np.ndarray:
    """Each structure's row of ``perms`` (every structure, lexicographic), ``(k, n) -> (k,)``."""
    structures = np.asarray(structures)
    hits = (structures[:, None, :] == perms[None, :, :]).all(axis=2)
    return hits.argmax(axis=1).astype(np.int64)


def draw_structures(
    rng: np.random.Generator, pool: np.ndarray | None, members: np.ndarray, trials: int,
    sampling: str, method: str | None,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Each trial's structure individual ``(trials,)`` and structure ``(trials, n)``. ``esp`` and
    the hand behaviours (``method`` None): one draw from the pool, as from a behaviour pool
    (``ga.sampling``); ``joint``: the structure of the trial's whole set (``members[:, 0]``);
    ``random``: a fresh random structure a trial (individual t is trial t's)."""
    if method == "random":
        return np.arange(trials), random_structures(rng, trials, members.shape[1])
    if method == "joint":
        index = members[:, 0]
    else:
        index = draw_trials(rng, trials, pool.shape[0], 1, sampling)[:, 0]
    return index, pool[index]


def order_crossover(p1: np.ndarray, p2: np.ndarray, lo: int, hi: int) -> np.ndarray:
    """Order crossover (OX1, Davis 1985): the child keeps ``p1[lo:hi + 1]`` in place; the other
    positions, from ``hi + 1`` on and wrapping around, take the genes of ``p2`` not yet in the
    child, in ``p2``'s order read from ``hi + 1`` on, wrapping around. The child is a permutation
    that keeps a block of p1 and the relative order of the rest as in p2."""
    n = len(p1)
    child = np.full(n, -1, dtype=np.int64)
    child[lo : hi + 1] = p1[lo : hi + 1]
    kept = set(child[lo : hi + 1].tolist())
    fill = [g for g in np.roll(p2, -(hi + 1)).tolist() if g not in kept]
    holes = [(hi + 1 + k) % n for k in range(n - (hi - lo + 1))]
    child[holes] = fill
    return child


def swap_mutation(child: np.ndarray, i: int, j: int) -> np.ndarray:
    """The structure with the behaviours of layers ``i`` and ``j`` swapped (a copy)."""
    out = np.array(child, dtype=np.int64)
    out[i], out[j] = out[j], out[i]
    return out


def selection(
    fitness: np.ndarray, rng: np.random.Generator, n: int, p_crossover: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """What a pool's breeding selects: the order by fitness (best first, stable; the elites are
    its head), ``n`` first and second parents by roulette, and whether each child crosses."""
    fitness = np.asarray(fitness, dtype=np.float64)
    order = np.argsort(-fitness, kind="stable")
    parent1 = roulette(fitness, rng.random(n))
    parent2 = roulette(fitness, rng.random(n))
    cross = rng.random(n) < p_crossover
    return order, parent1, parent2, cross


def breed_structures(
    pool: np.ndarray,
    fitness: np.ndarray,
    rng: np.random.Generator,
    *,
    elites: int,
    p_crossover: float,
    p_hard: float,
    chosen: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """The next generation of the structure pool ``(population, n)``.

    The ``elites`` best are copied unchanged. Every other child: parent 1 by roulette on
    f - min(f) + 1e-6; with ``p_crossover`` a second parent by roulette and order crossover at two
    cut points drawn uniformly (``lo <= hi``), else a copy of parent 1; then with ``p_hard`` two
    distinct layers swap their behaviours. ``chosen``: the selection of [`selection`][] made
    elsewhere (``ga.method=joint``: the parents of the whole sets), else drawn here. All draws
    are taken whatever the rates, so a rate change does not shift the stream."""
    population, n = pool.shape
    k = population - elites
    order, parent1, parent2, cross = (
        chosen if chosen is not None else selection(fitness, rng, k, p_crossover)
    )
    cuts = np.sort(rng.integers(0, n, size=(k, 2)), axis=1)
    mutate = rng.random(k) < p_hard
    first = rng.integers(0, n, size=k)
    second = rng.integers(0, n - 1, size=k) if n > 1 else np.zeros(k, np.int64)
    second = second + (second >= first)  # distinct from the first layer
    out = np.empty_like(pool)
    out[:elites] = pool[order[:elites]]
    for j in range(k):
        p1 = pool[parent1[j]]
        child = order_crossover(p1, pool[parent2[j]], *cuts[j]) if cross[j] else p1.copy()
        if mutate[j] and n > 1:
            child = swap_mutation(child, first[j], second[j])
        out[elites + j] = child
    return out
