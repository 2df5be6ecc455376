"""Every controller of every structure (docs/optimum.md, "The ceiling"): under a fixed structure a
behaviour set acts only through which behaviour controls at each joint percept, so a controller
(percept -> controlling behaviour, or none) is the class of every (structure, set) pair that
gives it, and most controllers are reached by several structures.

A controller ``c`` is reached by the structures that are the linear extensions of its order
constraints: a behaviour ``b`` that controls somewhere must be active on ``A_b``, the states it
controls at, and so below the controller ``c(p)`` of every percept ``p`` whose state of ``b`` is in
``A_b``. Each structure's controllers are enumerated once by a depth-first search (the highest
layer's table on the percepts still free, then the next layer's, ...), and each controller is
kept under the first structure (in [`coevo.agent.structure.permutations`][]'s order) that reaches
it, its lexicographically smallest linear extension: every controller exactly once, no hash."""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from coevo.agent.structure import permutations
from coevo.optimum.sets import Context


def every_controller(ctx: Context) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every controller of every structure, once: (its first structure ``(K,)`` int64, its
    minimal set, packed ``(K, nbytes)``: each behaviour active exactly where it controls; the
    controllers each structure reaches ``(n!,)``, the same controller counted once a structure)."""
    perms = permutations(ctx.task.n)
    n, P = ctx.sop.shape
    if max(ctx.states) > 30 or n > 15:
        raise ValueError("every_controller takes at most 30 states a behaviour, 15 behaviours")
    words = (P + 63) // 64
    where = np.zeros((n, max(ctx.states), words), np.uint64)  # percepts of each (b, state)
    for b in range(n):
        for p in range(P):
            where[b, ctx.sop[b, p], p // 64] |= np.uint64(1) << np.uint64(p % 64)
    states = np.asarray(ctx.states, np.int64)
    offsets = np.asarray(ctx.offsets, np.int64)
    reached = np.zeros(perms.shape[0], np.int64)
    kept = np.zeros(perms.shape[0], np.int64)
    everything = np.zeros(words, np.uint64)
    for p in range(P):
        everything[p // 64] |= np.uint64(1) << np.uint64(p % 64)
    args = (perms, where, states, offsets, everything, reached, kept)
    _search(*args, np.zeros(1, np.int64), np.zeros((0, ctx.nbytes), np.uint8))  # count
    starts = np.concatenate(([0], np.cumsum(kept)[:-1])).astype(np.int64)
    packed = np.zeros((int(kept.sum()), ctx.nbytes), np.uint8)
    _search(*args, starts, packed)  # write
    structures = np.repeat(np.arange(perms.shape[0], dtype=np.int64), kept)
    return structures, packed, reached


@njit(cache=True, parallel=True)
def _search(perms, where, states, offsets, everything, reached, kept, starts, packed):
    """Per structure (in parallel): count (``packed`` empty) or write the controllers it keeps."""
    for q in prange(perms.shape[0]):
        r, k = _structure(perms[q], q, where, states, offsets, everything, starts, packed)
        reached[q] = r
        kept[q] = k


@njit(cache=True)
def _structure(order, q, where, states, offsets, everything, starts, packed):
    """The depth-first search over the controllers of one structure ``order`` (highest first),
    on percept sets as bit sets: ``free[d]`` before depth d, ``act[d]`` where the depth-d
    behaviour is active (its table T_d, a subset of U_d: its states on free percepts)."""
    n, words = order.shape[0], where.shape[2]
    free = np.zeros((n + 1, words), np.uint64)
    act = np.zeros((n, words), np.uint64)
    used = np.zeros(n, np.int64)
    table = np.zeros(n, np.int64)
    above = np.zeros(n, np.int64)  # scratch of _first_structure
    write = packed.shape[0] > 0
    reached = 0
    kept = 0
    free[0] = everything
    used[0] = _used(where[order[0]], states[order[0]], free[0])
    d = 0
    while d >= 0:
        if d == n:  # a leaf: one controller of this structure
            reached += 1
            if _first_structure(order, free, act, above):
                if write:
                    _pack(packed[starts[q] + kept], order, table, offsets)
                kept += 1
            d -= 1
            while d >= 0 and table[d] == used[d]:  # up to a depth with a subset left
                d -= 1
            if d >= 0:
                table[d] = (table[d] - used[d]) & used[d]  # the next subset of U_d
            continue
        b = order[d]
        for w in range(words):
            a = np.uint64(0)
            for s in range(states[b]):
                if (table[d] >> s) & 1:
                    a |= where[b, s, w]
            act[d, w] = a
            free[d + 1, w] = free[d, w] & ~a
        d += 1
        if d < n:
            used[d] = _used(where[order[d]], states[order[d]], free[d])
            table[d] = 0
    return reached, kept


@njit(cache=True)
def _used(where_b, states_b, free):
    """U: the states of a behaviour that some free percept has."""
    u = 0
    for s in range(states_b):
        for w in range(free.shape[0]):
            if where_b[s, w] & free[w]:
                u |= 1 << s
                break
    return u


@njit(cache=True)
def _first_structure(order, free, act, above):
    """Is ``order`` the lexicographically smallest linear extension of the controller's order
    constraints (the behaviour that controls a percept above every other one active there)?
    ``above``: scratch, the behaviours that must be above each behaviour."""
    n, words = act.shape
    above[:] = 0
    for j in range(1, n):
        for i in range(j):  # the depth-i behaviour controls free[i] & act[i]
            for w in range(words):
                if free[i, w] & act[i, w] & act[j, w]:
                    above[order[j]] |= 1 << order[i]
                    break
    placed = 0
    for pos in range(n):
        first = -1
        for b in range(n):  # the smallest behaviour whose constraints are met
            if not (placed >> b) & 1 and (above[b] & ~placed) == 0:
                first = b
                break
        if first != order[pos]:
            return False
        placed |= 1 << first
    return True


@njit(cache=True)
def _pack(row, order, table, offsets):
    """The minimal set: behaviour ``order[d]`` active on ``T_d``, bit j in byte j // 8."""
    for d in range(order.shape[0]):
        t = table[d]
        s = 0
        while t:
            if t & 1:
                j = offsets[order[d]] + s
                row[j >> 3] |= np.uint8(1 << (j & 7))
            t >>= 1
            s += 1


def structures_of(ctx: Context, packed: np.ndarray, structure: int) -> list[int]:
    """Every structure under which the minimal set ``packed`` of a controller (kept under
    ``structure``) gives the same controller: the structures that share it (the minimal set
    gives it under each of them, docs/optimum.md, "The ceiling")."""
    from coevo.agent.subsumption import controller_codes
    from coevo.optimum.sets import set_masks

    codes = controller_codes(ctx.task.n)
    masks = set_masks(ctx, np.asarray(packed, np.uint8)[None])[0]
    behaviour = np.where(codes < 0, -1, codes & 15)[:, masks]  # (structures, percepts)
    return np.flatnonzero((behaviour == behaviour[structure]).all(axis=1)).tolist()
