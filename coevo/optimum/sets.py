"""Behaviour sets as packed bit vectors, and their classes: sets that cannot behave differently
(the same controller at every joint percept under a fixed structure, the same percept masks under
a learned one) are simulated once."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from coevo import tasks
from coevo.agent.structure import alpha_schedule, permutations, structure_index
from coevo.agent.subsumption import controller_codes
from coevo.config.schema import Config, Mode, Search
from coevo.errors import ConfigError
from coevo.optimum.procedure import Procedure, ProgressFn, stage_streams

HASH_SEED = 20240601  # the multipliers of the phenotype hash (any fixed value)


@dataclass
class Context:
    """What every stage needs: the task, its parameters and the lifetime settings."""

    cfg: Config
    task: tasks.Task
    states: tuple[int, ...]
    offsets: np.ndarray  # first bit of each behaviour
    bits: int
    nbytes: int
    sop: np.ndarray
    learned: bool
    episodes: int
    candidates: int
    alpha: np.ndarray
    fixed: int
    robot_steps: int = 0
    kernel_seconds: float = 0.0


def context(cfg: Config) -> Context:
    if cfg.structure.mode == Mode.evolved:  # docs/method.md §9: no optimum over a structure pool
        raise ConfigError(
            f"coevo optimum takes a fixed or a learned structure, not case={cfg.case} "
            "(structure.mode=evolved); for one structure use case=evolve_fixed structure.order=..."
        )
    task = tasks.get(cfg.simulator.name)
    sim, st, g = cfg.simulator, cfg.structure, cfg.ga
    states = tuple(int(s) for s in task.states(sim))
    bits = sum(states)
    learned = st.mode == Mode.learned
    return Context(
        cfg=cfg,
        task=task,
        states=states,
        offsets=np.cumsum((0, *states[:-1])),
        bits=bits,
        nbytes=(bits + 7) // 8,
        sop=np.asarray(task.state_of_percept(sim), dtype=np.int64),
        learned=learned,
        episodes=g.episodes if learned else g.fitness_episodes,
        candidates=st.candidates if learned and st.search == Search.stochastic else 1,
        alpha=alpha_schedule(st.alpha0, st.alpha_decay, g.episodes if learned else 1),
        fixed=structure_index(task.index(st.order), permutations(task.n)),
    )


def pack(ctx: Context, activity: np.ndarray) -> np.ndarray:
    """Activity tables ``(C, n, max states)`` -> packed sets ``(C, nbytes)``."""
    activity = np.asarray(activity, dtype=np.uint8)
    flat = np.concatenate([activity[:, b, :s] for b, s in enumerate(ctx.states)], axis=1)
    return np.packbits(flat, axis=1, bitorder="little")


def set_tables(ctx: Context, packed: np.ndarray) -> dict[str, list[int]]:
    """One packed set as activity tables per behaviour name (the JSON form)."""
    flat = np.unpackbits(packed, count=ctx.bits, bitorder="little")
    behaviours = zip(ctx.task.behaviours, ctx.offsets, ctx.states, strict=True)
    return {name: flat[o : o + s].tolist() for name, o, s in behaviours}


def set_masks(ctx: Context, packed: np.ndarray) -> np.ndarray:
    """The percept masks of packed sets, ``(C, percepts)`` uint8 (as
    [`coevo.agent.behaviours.percept_masks`][], straight from the bits)."""
    columns = (ctx.offsets[:, None] + ctx.sop).astype(np.int64)  # (n, P) bit of each behaviour
    out = np.empty((packed.shape[0], ctx.sop.shape[1]), dtype=np.uint8)
    _masks_of(np.ascontiguousarray(packed), columns, out)
    return out


@njit(cache=True, parallel=True)
def _masks_of(packed, columns, out):
    n, P = columns.shape
    for c in prange(packed.shape[0]):
        for p in range(P):
            m = 0
            for b in range(n):
                j = columns[b, p]
                m |= ((packed[c, j >> 3] >> (j & 7)) & 1) << b
            out[c, p] = m


def phenotypes(ctx: Context, packed: np.ndarray) -> np.ndarray:
    """What a set's lifetime depends on, ``(C, percepts)``: the percept masks (learned), or the
    controlling behaviour at every percept under the fixed structure (-1: none)."""
    masks = set_masks(ctx, packed)
    if ctx.learned:
        return masks
    codes = controller_codes(ctx.task.n)[ctx.fixed]  # layer * 16 + behaviour, or -1
    return np.where(codes < 0, -1, codes & 15).astype(np.int8)[masks]


def hash_rows(rows: np.ndarray) -> np.ndarray:
    """A 128-bit key of every row of small integers ``(C, P)`` -> ``(C, 2)`` uint64."""
    rng = np.random.default_rng(HASH_SEED)
    mult = rng.integers(1, 2**63, size=(rows.shape[1], 2), dtype=np.uint64) | np.uint64(1)
    values = rows.astype(np.int64).astype(np.uint64) + np.uint64(1)
    return values @ mult  # wraps modulo 2**64


def group(keys: np.ndarray):
    """Classes of equal keys ``(N, 2)``: (first member, class of every row, size), in order."""
    order = np.lexsort((keys[:, 1], keys[:, 0]))
    k = keys[order]
    starts = np.ones(len(order), dtype=bool)
    starts[1:] = (k[1:] != k[:-1]).any(axis=1)
    group_sorted = np.cumsum(starts) - 1
    first = order[starts]  # lexsort is stable: the first member of each class
    rank = np.argsort(first, kind="stable")  # classes numbered by first member
    relabel = np.empty_like(rank)
    relabel[rank] = np.arange(rank.size)
    inverse = np.empty(len(order), dtype=np.int64)
    inverse[order] = relabel[group_sorted]
    return first[rank], inverse, np.bincount(inverse)


def enumerate_sets(ctx: Context, proc: Procedure, seed: int, progress: ProgressFn | None):
    """The searched sets in classes of equal phenotype: (class representatives, packed ``(K,
    nbytes)``; sets per class ``(K,)``; searched sets; exhaustive?)."""
    total = 2**ctx.bits
    exhaustive = total <= proc.exhaustive_limit
    n_sets = total if exhaustive else proc.sample
    sampler = stage_streams(seed, "sample")["world"]
    chunks = [(lo, min(n_sets, lo + 2**16)) for lo in range(0, n_sets, 2**16)]
    keys = np.empty((n_sets, 2), dtype=np.uint64)
    packed_all = np.empty((n_sets, ctx.nbytes), dtype=np.uint8)
    for lo, hi in chunks:
        if exhaustive:
            packed = np.arange(lo, hi, dtype="<u8").view(np.uint8).reshape(-1, 8)[:, : ctx.nbytes]
        else:
            flat = sampler.integers(0, 2, size=(hi - lo, ctx.bits), dtype=np.uint8)
            packed = np.packbits(flat, axis=1, bitorder="little")
        packed_all[lo:hi] = packed
        keys[lo:hi] = hash_rows(phenotypes(ctx, packed))
        if progress:
            progress("classes", hi, n_sets)
    first, inverse, counts = group(keys)
    reps = packed_all[first]
    rep_rows = phenotypes(ctx, reps)
    for lo, hi in chunks:  # the hash is checked: every set acts like its class
        if not np.array_equal(phenotypes(ctx, packed_all[lo:hi]), rep_rows[inverse[lo:hi]]):
            raise RuntimeError("two phenotypes share a 128-bit hash; change HASH_SEED")
    return reps, counts, n_sets, exhaustive
