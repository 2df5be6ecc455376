"""The yardstick: the best trial fitness (eq 13) any behaviour set reaches under a config.

A behaviour's phenotype is its greedy activity table (eq 16), so a task has ``2 ** bits`` behaviour
sets, ``bits`` being the sum of its behaviours' states (lifting: 1 + 6 + 2 + 6 + 6 = 21, navigation
2 + 4 + 8 + 2 = 16). :func:`search` finds the best of them, exhaustively when there are at most
``Procedure.exhaustive_limit`` sets, else among a uniform sample of ``Procedure.sample`` sets, in
four stages:

1. **screen**: every set on the same ``screen_trials`` lifetimes (common random numbers: the same
   world draws and search draws for every set). Sets that cannot behave differently are simulated
   once: with a fixed structure a set acts only through its *controller* (which behaviour controls
   at every joint percept), with a learned one through its percept masks; sets with the same
   controller (masks) form one class, found by a 128-bit hash and then checked exactly.
2. **refine**: the ``refine`` best classes of the screen on ``refine_trials`` fresh common
   lifetimes, ranked on those alone.
3. **select**: the ``top`` best of the refine stage on ``select_trials`` fresh common lifetimes; the
   winner is the best of this stage.
4. **confirm**: the winner, and the task's hand-designed set beside it, on fresh lifetimes (the same
   for both), in batches, until the standard error of the winner's mean is at most ``target_se``
   (or ``max_trials`` are spent). The reported value comes from these draws only, so it carries no
   winner's curse: it is an unbiased estimate of the chosen set's expected trial fitness.

With a fixed structure nothing is learned and the episodes of a trial are independent, so a trial
is simulated for its ``ga.fitness_episodes`` fitness episodes only (the expected fitness does not
depend on the lifetime's length). With a learned structure a trial is the whole lifetime of
``ga.episodes`` episodes, learning from V = 0 with the config's ``structure.*`` search, and the
fitness is its last ``ga.fitness_episodes`` episodes, as in a run.

Every stage draws from its own streams ``SeedSequence(seed, spawn_key=(1000, stage, stream))``
(``seed`` is the config's), apart from the runs' streams. The same config and procedure give the
same numbers with any number of threads.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from numba import njit, prange

from coevo import __version__, tasks
from coevo.agent.structure import alpha_schedule, permutations, structure_index
from coevo.config import Config, Mode, Search, to_config
from coevo.errors import OptimumError
from coevo.evolution.fitness import trial_fitness
from coevo.lifetime import Draws, draw_lifetimes, evaluate
from coevo.streams import STREAMS

JSON_NAME = "optimum.json"
PARQUET_NAME = "optimum.parquet"
STAGES = ("screen", "refine", "select", "confirm", "sample")
_STREAM_ROOT = 1000  # spawn_key (1000, stage, stream): never one of a run's (stream, generation)
_DRAW_BYTES = 32 * 2**20  # memory for the tiled draws of one kernel call
_HASH_SEED = 20240601  # the multipliers of the phenotype hash (any fixed value)

ProgressFn = Callable[[str, int, int], None]  # (stage, done, total)


@dataclass
class Procedure:
    """How the optimum is searched; ``None`` picks the default of the structure mode
    (fixed / learned)."""

    screen_trials: int | None = None  # 8 / 1
    refine: int = 4096  # classes kept after the screen
    refine_trials: int | None = None  # 64 / 16
    top: int = 256  # classes kept after the refine stage
    select_trials: int | None = None  # 512 / 128
    target_se: float = 0.001  # the winner's standard error, at most
    max_trials: int = 400_000  # the confirm stage's trials, at most
    exhaustive_limit: int = 2**22  # search every set when there are at most this many
    sample: int = 2**20  # otherwise, this many sets drawn uniformly (with replacement)

    def resolved(self, learned: bool) -> Procedure:
        defaults = {"screen_trials": (8, 1), "refine_trials": (64, 16), "select_trials": (512, 128)}
        out = Procedure(**asdict(self))
        for key, pair in defaults.items():
            if getattr(out, key) is None:
                setattr(out, key, pair[learned])
        return out

    def check(self) -> None:
        rules = [
            ("screen_trials", self.screen_trials, 1),
            ("refine", self.refine, 1),
            ("refine_trials", self.refine_trials, 1),
            ("top", self.top, 1),
            ("select_trials", self.select_trials, 2),
            ("max_trials", self.max_trials, 2),
            ("exhaustive_limit", self.exhaustive_limit, 1),
            ("sample", self.sample, 1),
        ]
        for name, value, low in rules:
            if value is not None and value < low:
                raise OptimumError(f"--{name.replace('_', '-')} {value} is out of range: >= {low}")
        if self.top > self.refine:
            raise OptimumError(f"--top {self.top} must be at most --refine {self.refine}")
        if not self.target_se > 0:
            raise OptimumError(f"--target-se {self.target_se} is out of range: must be > 0")


@dataclass
class _Context:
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
    window: int
    candidates: int
    alpha: np.ndarray
    fixed: int
    order: np.ndarray  # the fixed structure's behaviours, highest first
    robot_steps: int = 0
    kernel_seconds: float = 0.0
    calls: dict = field(default_factory=dict)

    @property
    def steps_per_trial(self) -> int:
        return self.episodes * self.task.robots * int(self.cfg.simulator.steps)


def _context(cfg: Config) -> _Context:
    task = tasks.get(cfg.simulator.name)
    sim, st, g = cfg.simulator, cfg.structure, cfg.ga
    states = tuple(int(s) for s in task.states(sim))
    bits = sum(states)
    learned = st.mode == Mode.learned
    perms = permutations(task.n)
    order = np.array(task.index(st.order), dtype=np.int64)
    return _Context(
        cfg=cfg,
        task=task,
        states=states,
        offsets=np.cumsum((0, *states[:-1])),
        bits=bits,
        nbytes=(bits + 7) // 8,
        sop=np.asarray(task.state_of_percept(sim), dtype=np.int64),
        learned=learned,
        episodes=g.episodes if learned else g.fitness_episodes,
        window=g.fitness_episodes,
        candidates=st.candidates if learned and st.search == Search.stochastic else 1,
        alpha=alpha_schedule(st.alpha0, st.alpha_decay, g.episodes if learned else 1),
        fixed=structure_index(order, perms),
        order=order,
    )


# --- behaviour sets: packed bit vectors ----------------------------------------------------------


def unpack(ctx: _Context, packed: np.ndarray) -> np.ndarray:
    """Packed sets ``(C, nbytes)`` -> activity tables ``(C, n, max states)`` (0/1)."""
    flat = np.unpackbits(packed, axis=1, count=ctx.bits, bitorder="little")
    out = np.zeros((packed.shape[0], ctx.task.n, max(ctx.states)), dtype=np.uint8)
    for b, (o, s) in enumerate(zip(ctx.offsets, ctx.states, strict=True)):
        out[:, b, :s] = flat[:, o : o + s]
    return out


def pack(ctx: _Context, activity: np.ndarray) -> np.ndarray:
    """Activity tables ``(C, n, max states)`` -> packed sets ``(C, nbytes)``."""
    activity = np.asarray(activity, dtype=np.uint8)
    flat = np.concatenate([activity[:, b, :s] for b, s in enumerate(ctx.states)], axis=1)
    return np.packbits(flat, axis=1, bitorder="little")


def _codes_to_packed(codes: np.ndarray, nbytes: int) -> np.ndarray:
    return codes.astype("<u8").view(np.uint8).reshape(-1, 8)[:, :nbytes].copy()


def set_tables(ctx: _Context, packed: np.ndarray) -> dict[str, list[int]]:
    """One packed set as activity tables per behaviour name (the JSON form)."""
    act = unpack(ctx, packed[None])[0]
    return {
        name: act[b, :s].tolist()
        for b, (name, s) in enumerate(zip(ctx.task.behaviours, ctx.states, strict=True))
    }


def _masks(ctx: _Context, packed: np.ndarray) -> np.ndarray:
    """The percept masks of packed sets, ``(C, percepts)`` uint8 (as
    :func:`coevo.agent.behaviours.percept_masks`, straight from the bits)."""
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


def _phenotypes(ctx: _Context, packed: np.ndarray) -> np.ndarray:
    """What a set's lifetime depends on, ``(C, percepts)``: the percept masks (learned), or the
    controlling behaviour at every percept under the fixed structure (-1: none)."""
    masks = _masks(ctx, packed)
    if ctx.learned:
        return masks
    table = np.full(1 << ctx.task.n, -1, dtype=np.int8)
    for m in range(1, 1 << ctx.task.n):
        table[m] = next(b for b in ctx.order if (m >> b) & 1)
    return table[masks]


def _hash(rows: np.ndarray) -> np.ndarray:
    """A 128-bit key of every row of small integers ``(C, P)`` -> ``(C, 2)`` uint64."""
    rng = np.random.default_rng(_HASH_SEED)
    mult = rng.integers(1, 2**63, size=(rows.shape[1], 2), dtype=np.uint64) | np.uint64(1)
    values = rows.astype(np.int64).astype(np.uint64) + np.uint64(1)
    return values @ mult  # wraps modulo 2**64


def _group(keys: np.ndarray):
    """Classes of equal keys ``(N, 2)``: (first member, class of every row, size) with classes
    in the order of their first member."""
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


def _enumerate(ctx: _Context, proc: Procedure, seed: int, progress: ProgressFn | None):
    """The searched sets, grouped into classes of equal phenotype.

    Returns (class representatives, packed ``(K, nbytes)``; sets per class ``(K,)``; searched
    sets; exhaustive?)."""
    total = 2**ctx.bits
    exhaustive = total <= proc.exhaustive_limit
    n_sets = total if exhaustive else proc.sample
    sampler = _rngs(seed, "sample")["world"]
    chunk = 1 << 16
    keys = np.empty((n_sets, 2), dtype=np.uint64)
    packed_all = np.empty((n_sets, ctx.nbytes), dtype=np.uint8)
    for lo in range(0, n_sets, chunk):
        hi = min(n_sets, lo + chunk)
        if exhaustive:
            packed = _codes_to_packed(np.arange(lo, hi, dtype=np.int64), ctx.nbytes)
        else:
            flat = sampler.integers(0, 2, size=(hi - lo, ctx.bits), dtype=np.uint8)
            packed = np.packbits(flat, axis=1, bitorder="little")
        packed_all[lo:hi] = packed
        keys[lo:hi] = _hash(_phenotypes(ctx, packed))
        if progress:
            progress("classes", hi, n_sets)
    first, inverse, counts = _group(keys)
    reps = packed_all[first]
    rep_rows = _phenotypes(ctx, reps)
    for lo in range(0, n_sets, chunk):  # the hash is checked: every set acts like its class
        hi = min(n_sets, lo + chunk)
        if not np.array_equal(_phenotypes(ctx, packed_all[lo:hi]), rep_rows[inverse[lo:hi]]):
            raise RuntimeError("two phenotypes share a 128-bit hash; change _HASH_SEED")
    return reps, counts, n_sets, exhaustive


# --- lifetimes -----------------------------------------------------------------------------------


def _rngs(seed: int, stage: str) -> dict[str, np.random.Generator]:
    s = STAGES.index(stage)
    return {
        name: np.random.Generator(
            np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(_STREAM_ROOT, s, i)))
        )
        for i, name in enumerate(STREAMS)
    }


def _draws(ctx: _Context, rngs, trials: int) -> Draws:
    return draw_lifetimes(rngs, ctx.task, ctx.cfg.simulator, trials, ctx.episodes, ctx.candidates)


def _bytes_per_trial(draws: Draws) -> int:
    arrays = (*draws.world, draws.candidates, draws.tie_u, draws.eps_u, draws.eps_pick)
    return max(1, sum(a[0].nbytes for a in arrays))


def _tile(draws: Draws, copies: int) -> Draws:
    """The draws of every trial repeated ``copies`` times, trial after trial."""
    return draws.subset(np.tile(np.arange(draws.tie_u.shape[0]), copies))


def _head(draws: Draws, trials: int) -> Draws:
    return draws.subset(slice(0, trials))


def _run(ctx: _Context, masks: np.ndarray, draws: Draws) -> np.ndarray:
    """Trial fitness of every trial (one mask row a trial)."""
    t0 = time.perf_counter()
    life = evaluate(
        ctx.task,
        ctx.cfg.simulator,
        masks,
        draws,
        ctx.alpha,
        learn=ctx.learned,
        fixed=ctx.fixed,
        epsilon=ctx.cfg.structure.epsilon if ctx.learned else 0.0,
        exact=ctx.cfg.structure.search == Search.exact,
    )
    ctx.kernel_seconds += time.perf_counter() - t0
    ctx.robot_steps += masks.shape[0] * ctx.steps_per_trial
    return trial_fitness(life.episode_reward, ctx.window)


def _common(ctx, packed, draws: Draws, stage: str, progress, keep_trials: bool = False):
    """Every set on the same lifetimes ``draws`` (S trials): the mean fitness of each set
    ``(C,)`` and, with ``keep_trials``, every trial's ``(C, S)``."""
    S = draws.tie_u.shape[0]
    C = packed.shape[0]
    per_call = max(1, _DRAW_BYTES // (_bytes_per_trial(draws) * S))  # sets a kernel call
    tiled = _tile(draws, min(per_call, C))
    means = np.empty(C)
    trials = np.empty((C, S)) if keep_trials else None
    for lo in range(0, C, per_call):
        hi = min(C, lo + per_call)
        masks = np.repeat(_masks(ctx, packed[lo:hi]).astype(np.int64), S, axis=0)
        fit = _run(ctx, masks, _head(tiled, (hi - lo) * S)).reshape(hi - lo, S)
        means[lo:hi] = fit.mean(axis=1)
        if trials is not None:
            trials[lo:hi] = fit
        if progress:
            progress(stage, hi, C)
    return means, trials


def _confirm(ctx, packed: np.ndarray, proc: Procedure, seed: int, progress, pilot_sd: float):
    """The winner (row 0) and the hand set (row 1) on the same fresh lifetimes, in batches, until
    the winner's standard error is at most the target. Returns the trials ``(2, N)``."""
    rngs = _rngs(seed, "confirm")
    one = _draws(ctx, rngs, 1)
    batch = int(min(proc.max_trials, max(64, _DRAW_BYTES // (2 * _bytes_per_trial(one)))))
    want = min(proc.max_trials, max(256, math.ceil(1.2 * (pilot_sd / proc.target_se) ** 2)))
    masks = _masks(ctx, packed).astype(np.int64)
    chunks: list[np.ndarray] = []
    done = 0
    while True:
        size = min(batch, proc.max_trials - done)
        draws = _draws(ctx, rngs, size)
        both = _tile(draws, 2)
        fit = _run(ctx, np.repeat(masks, size, axis=0), both).reshape(2, size)
        chunks.append(fit)
        done += size
        trials = np.concatenate(chunks, axis=1)
        se = trials[0].std(ddof=1) / math.sqrt(done)
        if progress:
            progress("confirm", min(done, want), want)
        if done >= proc.max_trials or (done >= want and se <= proc.target_se):
            return trials
        if done >= want:  # the pilot's spread was too low: aim again from what is seen
            want = min(
                proc.max_trials, math.ceil(1.2 * (trials[0].std(ddof=1) / proc.target_se) ** 2)
            )


def _hand_packed(ctx: _Context) -> np.ndarray:
    hand = np.asarray(ctx.task.hand_activity(ctx.cfg.simulator), dtype=np.uint8)
    return pack(ctx, hand[None])


# --- the search ----------------------------------------------------------------------------------


@dataclass
class Optimum:
    """The result: ``summary`` is what ``optimum.json`` holds, ``classes`` the screened
    distribution (columns ``fitness``, ``sets``, ``phenotypes``, ``set``)."""

    summary: dict
    classes: dict[str, np.ndarray]


def search(cfg: Config | dict, proc: Procedure | None = None, progress: ProgressFn | None = None):
    """The optimum of ``cfg`` (the module docstring gives the procedure)."""
    from coevo.config import to_dict
    from coevo.identity import code_digest

    cfg = to_config(cfg) if isinstance(cfg, dict) else cfg
    ctx = _context(cfg)
    proc = (proc or Procedure()).resolved(ctx.learned)
    proc.check()
    started = time.perf_counter()
    timings: dict[str, float] = {}

    def stage_done(name: str, t0: float) -> None:
        timings[name] = time.perf_counter() - t0

    t0 = time.perf_counter()
    seed = cfg.seed
    reps, counts, n_sets, exhaustive = _enumerate(ctx, proc, seed, progress)
    stage_done("classes", t0)

    t0 = time.perf_counter()
    screen_draws = _draws(ctx, _rngs(seed, "screen"), proc.screen_trials)
    screen, _ = _common(ctx, reps, screen_draws, "screen", progress)
    stage_done("screen", t0)

    t0 = time.perf_counter()
    refine_n = min(proc.refine, reps.shape[0])
    best = np.argsort(-screen, kind="stable")[:refine_n]
    refine_draws = _draws(ctx, _rngs(seed, "refine"), proc.refine_trials)
    refined, _ = _common(ctx, reps[best], refine_draws, "refine", progress)
    stage_done("refine", t0)

    t0 = time.perf_counter()
    top_n = min(proc.top, refine_n)
    top = best[np.argsort(-refined, kind="stable")[:top_n]]
    select_draws = _draws(ctx, _rngs(seed, "select"), proc.select_trials)
    selected, select_trials = _common(ctx, reps[top], select_draws, "select", progress, True)
    stage_done("select", t0)
    order = np.argsort(-selected, kind="stable")
    winner = top[order[0]]

    t0 = time.perf_counter()
    pilot_sd = float(select_trials[order[0]].std(ddof=1))
    both = np.concatenate([reps[winner][None], _hand_packed(ctx)])
    confirmed = _confirm(ctx, both, proc, seed, progress, pilot_sd)
    stage_done("confirm", t0)

    n = confirmed.shape[1]
    best_fitness = float(confirmed[0].mean())
    best_se = float(confirmed[0].std(ddof=1) / math.sqrt(n))
    diff = confirmed[0] - confirmed[1]
    runner_ups = []
    for rank, i in enumerate(order[: min(10, top_n)]):
        d = select_trials[order[0]] - select_trials[i]
        runner_ups.append(
            {
                "rank": rank + 1,
                "select_fitness": float(selected[i]),
                "select_se": float(select_trials[i].std(ddof=1) / math.sqrt(proc.select_trials)),
                "winner_minus_this": float(d.mean()),
                "winner_minus_this_se": float(d.std(ddof=1) / math.sqrt(d.size)) if rank else 0.0,
                "screen_fitness": float(screen[top[i]]),
                "refine_fitness": float(refined[np.flatnonzero(best == top[i])[0]]),
                "sets_in_class": int(counts[top[i]]),
                "behaviours": set_tables(ctx, reps[top[i]]),
            }
        )
    summary = {
        "best_fitness": best_fitness,
        "best_se": best_se,
        "best_trials": n,
        "best_sd": float(confirmed[0].std(ddof=1)),
        "target_se_met": best_se <= proc.target_se,
        "best_behaviours": set_tables(ctx, reps[winner]),
        "best_sets_in_class": int(counts[winner]),
        "hand_fitness": float(confirmed[1].mean()),
        "hand_se": float(confirmed[1].std(ddof=1) / math.sqrt(n)),
        "best_minus_hand": float(diff.mean()),
        "best_minus_hand_se": float(diff.std(ddof=1) / math.sqrt(n)),
        "task": ctx.task.name,
        "structure_mode": cfg.structure.mode.value,
        "structure": list(cfg.structure.order) if not ctx.learned else None,
        "identity": identity(to_dict(cfg)),
        "exhaustive": bool(exhaustive),
        "sets_searched": int(n_sets),
        "sets_total": int(2**ctx.bits),
        "behaviour_bits": int(ctx.bits),
        "phenotype_classes": int(reps.shape[0]),
        "episodes_simulated_per_trial": int(ctx.episodes),
        "procedure": asdict(proc),
        "stage_trials": {
            "screen": int(reps.shape[0] * proc.screen_trials),
            "refine": int(refine_n * proc.refine_trials),
            "select": int(top_n * proc.select_trials),
            "confirm": int(2 * n),
        },
        "seed": seed,
        "screen_seed": {"seed": seed, "spawn_key": [_STREAM_ROOT, STAGES.index("screen")]},
        "runner_ups": runner_ups,
        "robot_steps": int(ctx.robot_steps),
        "seconds": time.perf_counter() - started,
        "kernel_seconds": ctx.kernel_seconds,
        "stage_seconds": timings,
        "coevo_version": __version__,
        "code_digest": code_digest(ctx.task.name),
        "config": to_dict(cfg),
    }
    summary["robot_steps_per_s"] = ctx.robot_steps / max(summary["seconds"], 1e-9)
    return Optimum(summary, _classes(ctx, reps, counts, screen))


def _classes(ctx: _Context, reps, counts, screen) -> dict[str, np.ndarray]:
    """The screened distribution: one row per distinct screening fitness (bit-identical values
    are one class of behaviour, however many phenotypes it merges), best first."""
    values, first, inverse = np.unique(-screen, return_index=True, return_inverse=True)
    sets = np.bincount(inverse, weights=counts, minlength=values.size).astype(np.int64)
    phenotypes = np.bincount(inverse, minlength=values.size).astype(np.int64)
    return {"fitness": -values, "sets": sets, "phenotypes": phenotypes, "set": reps[first]}


# --- files ---------------------------------------------------------------------------------------


def write(folder: Path | str, result: Optimum) -> Path:
    """``optimum.json`` and ``optimum.parquet`` into ``folder`` (atomically, JSON last)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from coevo.results import write_atomic, write_json

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    c = result.classes
    nbytes = c["set"].shape[1]
    sets = pa.FixedSizeBinaryArray.from_buffers(
        pa.binary(nbytes), len(c["fitness"]), [None, pa.py_buffer(c["set"].tobytes())]
    )
    table = pa.table(
        {"fitness": c["fitness"], "sets": c["sets"], "phenotypes": c["phenotypes"], "set": sets}
    )
    write_atomic(folder / PARQUET_NAME, lambda tmp: pq.write_table(table, tmp))
    write_json(folder / JSON_NAME, result.summary)
    return folder / JSON_NAME


def decode_set(config: dict, packed: bytes) -> dict[str, list[int]]:
    """A ``set`` of ``optimum.parquet`` (bit j of the set is bit j % 8 of byte j // 8, behaviours
    in the task's order, each over its states) as activity tables per behaviour name."""
    ctx = _context(to_config(config))
    return set_tables(ctx, np.frombuffer(packed, dtype=np.uint8).copy())


# --- the yardstick for plots ---------------------------------------------------------------------


def identity(config: dict) -> dict:
    """What an optimum depends on, from a resolved config dict: the task and all its
    ``simulator.*`` keys, ``structure.mode``, and

    - fixed: ``structure.order`` only (the episodes of a trial are independent and nothing is
      learned, so the expected trial fitness depends neither on ``ga.episodes`` nor on
      ``ga.fitness_episodes``);
    - learned: ``structure.search``, ``structure.candidates`` (stochastic search only),
      ``structure.epsilon``, ``structure.alpha0``, ``structure.alpha_decay``, ``ga.episodes`` and
      ``ga.fitness_episodes``.

    Not part of it: the seed, the case's behaviours (the optimum is over all behaviour sets, the
    hand set included), every other ``ga.*`` key (they drive evolution, not a trial), and
    ``structure.prior`` (the yardstick is the lifetime from V = 0; an inherited prior can beat it).
    """
    sim = dict(config.get("simulator") or {"name": "lifting"})
    st, g = config.get("structure", {}), config.get("ga", {})
    out: dict = {"simulator": sim, "structure.mode": st.get("mode", "learned")}
    if out["structure.mode"] == "fixed":
        out["structure.order"] = list(st.get("order") or tasks.get(sim["name"]).hand_order)
        return out
    search = st.get("search", "stochastic")
    out.update(
        {
            "structure.search": search,
            "structure.candidates": st.get("candidates", 20) if search == "stochastic" else None,
            "structure.epsilon": float(st.get("epsilon", 0.0)),
            "structure.alpha0": float(st.get("alpha0", 0.1)),
            "structure.alpha_decay": float(st.get("alpha_decay", 0.99)),
            "ga.episodes": int(g.get("episodes", 20)),
            "ga.fitness_episodes": int(g.get("fitness_episodes", 6)),
        }
    )
    return out


def _canonical(value) -> str:
    return json.dumps(value, sort_keys=True, default=str)


def find_optimum(root: Path | str, config: dict) -> dict | None:
    """The ``optimum.json`` below ``root`` (any depth) whose config has the same :func:`identity`
    as ``config`` (a resolved config dict, e.g. a run's ``config.yaml``), or None. Among several,
    an exhaustive search first, then the smallest ``best_se``. The dict gets a ``path`` key."""
    return match_optimum(scan_optima(root), config)


def scan_optima(root: Path | str) -> list[dict]:
    """Every readable ``optimum.json`` below ``root`` (hidden folders skipped), each with its
    ``path``, in path order: what :func:`match_optimum` chooses from (read once for many runs)."""
    from coevo.results import read_json

    found = []
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = sorted(d for d in dirnames if not d.startswith("."))
        if JSON_NAME not in filenames:
            continue
        path = Path(dirpath) / JSON_NAME
        data = read_json(path)
        if not isinstance(data, dict) or "best_fitness" not in data or "config" not in data:
            continue
        found.append({**data, "path": str(path)})
    return found


def match_optimum(optima: list[dict], config: dict) -> dict | None:
    """The optimum of :func:`scan_optima`'s list with the same :func:`identity` as ``config``:
    an exhaustive search first, then the smallest ``best_se``, then the path; None if none."""
    want = _canonical(identity(config))
    same = []
    for data in optima:
        try:
            if _canonical(identity(data["config"])) == want:
                same.append(data)
        except (KeyError, TypeError, AttributeError, tasks.TaskError):
            continue
    if not same:
        return None
    same.sort(key=lambda d: (not d.get("exhaustive", False), d.get("best_se", math.inf), d["path"]))
    return same[0]


def previous(folder: Path | str, config: dict, proc: Procedure) -> str:
    """What ``folder`` holds for this config and procedure: ``absent``, ``complete`` (the same
    config and options, made by this code), ``stale`` (made by other code) or ``other`` (another
    config or other options)."""
    from coevo.identity import code_digest
    from coevo.results import read_json

    existing = read_json(Path(folder) / JSON_NAME)
    if existing is None:
        return "absent"
    if existing.get("config") != config or existing.get("procedure") != asdict(proc):
        return "other"
    task = config["simulator"]["name"]
    return "complete" if existing.get("code_digest") == code_digest(task) else "stale"
