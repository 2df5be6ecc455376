"""Evolved structures (``structure.mode=evolved``, docs/method.md §9): a genetic pool of
permutations of the task's behaviours, drawn and bred from the ``structures`` stream only."""

from __future__ import annotations

import numpy as np

from coevo.evolution.pools import Operators, draw_trials, roulette


def random_structures(rng: np.random.Generator, count: int, n: int) -> np.ndarray:
    """``count`` uniformly random permutations of ``range(n)``, ``(count, n)`` int64."""
    return np.argsort(rng.random((count, n)), axis=1, kind="stable").astype(np.int64)


def structure_rows(structures: np.ndarray, perms: np.ndarray) -> np.ndarray:
    """Each structure's row of ``perms`` (every structure, lexicographic), ``(k, n) -> (k,)``."""
    hits = (np.asarray(structures)[:, None, :] == perms[None, :, :]).all(axis=2)
    return hits.argmax(axis=1).astype(np.int64)


def draw_structures(
    rng: np.random.Generator, pool: np.ndarray | None, members: np.ndarray, trials: int,
    sampling: str, method: str | None,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Each trial's structure individual ``(trials,)`` and structure ``(trials, n)``: from the pool
    (``esp``; hand behaviours: ``method`` None), the set's own (``joint``) or fresh (``random``)."""
    if method == "random":
        return np.arange(trials), random_structures(rng, trials, members.shape[1])
    if method == "joint":
        index = members[:, 0]
    else:
        index = draw_trials(rng, trials, pool.shape[0], 1, sampling)[:, 0]  # type: ignore[union-attr]
    return index, pool[index]  # type: ignore[index]


def order_crossover(p1: np.ndarray, p2: np.ndarray, lo: int, hi: int) -> np.ndarray:
    """Order crossover (OX1, Davis 1985; docs/method.md §9): ``p1[lo:hi + 1]`` in place, the rest
    in ``p2``'s order, both read from ``hi + 1`` on, wrapping around."""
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
    ops: Operators,
    chosen: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """The next generation of the structure pool ``(population, n)`` (docs/method.md §9): elites,
    roulette, OX1, swap mutation at ``ops.p_hard``. ``chosen``: the [`selection`][] made elsewhere
    (``ga.method=joint``: the parents of the whole sets), else drawn here."""
    population, n = pool.shape
    elites = ops.elites
    k = population - elites
    order, parent1, parent2, cross = (
        chosen if chosen is not None else selection(fitness, rng, k, ops.p_crossover)
    )
    cuts = np.sort(rng.integers(0, n, size=(k, 2)), axis=1)
    mutate = rng.random(k) < ops.p_hard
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
