"""The four stages of the search: screen, refine, select, confirm ([`coevo.optimum`][])."""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Iterator
from dataclasses import asdict

import numpy as np

from coevo.config.convert import to_config, to_dict
from coevo.config.schema import Config, Search
from coevo.evolution.fitness import trial_fitness
from coevo.identity import code_digest
from coevo.lifetime import Draws, draw_lifetimes, evaluate
from coevo.optimum.procedure import STAGES, STREAM_ROOT, Procedure, ProgressFn, stage_streams
from coevo.optimum.sets import Context, context, enumerate_sets, pack, set_masks, set_tables
from coevo.optimum.store import Optimum, identity
from coevo.results.versions import environment
from coevo.version import __version__

DRAW_BYTES = 32 * 2**20  # memory for the tiled draws of one kernel call


def _draws(ctx: Context, rngs, trials: int) -> Draws:
    return draw_lifetimes(rngs, ctx.task, ctx.cfg.simulator, trials, ctx.episodes, ctx.candidates)


def _bytes_per_trial(draws: Draws) -> int:
    arrays = (*draws.world, draws.candidates, draws.tie_u, draws.eps_u, draws.eps_pick)
    return max(1, sum(a[0].nbytes for a in arrays))


def _tile(draws: Draws, copies: int) -> Draws:
    """The draws of every trial repeated ``copies`` times, trial after trial."""
    return draws.subset(np.tile(np.arange(draws.tie_u.shape[0]), copies))


def _run(ctx: Context, masks: np.ndarray, draws: Draws, fixed=None) -> np.ndarray:
    """Trial fitness of every trial (one mask row a trial; ``fixed``: the structure of each
    trial ``(T, 1)``, else the config's)."""
    t0 = time.perf_counter()
    life = evaluate(
        ctx.task,
        ctx.cfg.simulator,
        masks,
        draws,
        ctx.alpha,
        learn=ctx.learned,
        fixed=ctx.fixed if fixed is None else fixed,
        epsilon=ctx.cfg.structure.epsilon if ctx.learned else 0.0,
        exact=ctx.cfg.structure.search == Search.exact,
    )
    ctx.kernel_seconds += time.perf_counter() - t0
    steps = ctx.episodes * ctx.task.robots * int(ctx.cfg.simulator.steps)  # a trial's robot-steps
    ctx.robot_steps += masks.shape[0] * steps
    return trial_fitness(life.episode_reward, ctx.cfg.ga.fitness_episodes)


def _common(
    ctx,
    packed,
    seed: int,
    stage: str,
    S: int,
    progress,
    keep_trials: bool = False,
    structures: np.ndarray | None = None,
    draws: Draws | None = None,
):
    """Every set on the same S lifetimes of the stage's streams (or ``draws``): the mean fitness
    of each set ``(C,)`` and, with ``keep_trials``, every trial's ``(C, S)``; ``structures``:
    each set's own ``(C,)``, else the config's."""
    draws = _draws(ctx, stage_streams(seed, stage), S) if draws is None else draws
    C = packed.shape[0]
    per_call = max(1, DRAW_BYTES // (_bytes_per_trial(draws) * S))  # sets a kernel call
    tiled = _tile(draws, min(per_call, C))
    means = np.empty(C)
    trials = np.empty((C, S)) if keep_trials else None
    for lo in range(0, C, per_call):
        hi = min(C, lo + per_call)
        masks = np.repeat(set_masks(ctx, packed[lo:hi]).astype(np.int64), S, axis=0)
        fixed = None if structures is None else np.repeat(structures[lo:hi], S)[:, None]
        fit = _run(ctx, masks, tiled.subset(slice(0, (hi - lo) * S)), fixed).reshape(hi - lo, S)
        means[lo:hi] = fit.mean(axis=1)
        if trials is not None:
            trials[lo:hi] = fit
        if progress:
            progress(stage, hi, C)
    return means, trials


def _se(trials: np.ndarray) -> float:
    """The standard error of the mean of ``trials``."""
    return float(trials.std(ddof=1) / math.sqrt(trials.size))


def _confirm(
    ctx,
    packed: np.ndarray,
    proc: Procedure,
    seed: int,
    progress,
    pilot_sd: float,
    structures: np.ndarray | None = None,
):
    """The winner (row 0) and the hand set (row 1; any further rows beside them) on the same
    fresh lifetimes, in batches, until the winner's standard error is at most the target
    (``structures``: each row's, else the config's). Returns the trials ``(rows, N)``."""

    def aim(sd: float) -> int:  # the trials for the target standard error, at a spread of sd
        return min(proc.max_trials, math.ceil(1.2 * (sd / proc.target_se) ** 2))

    rngs = stage_streams(seed, "confirm")
    one = _draws(ctx, rngs, 1)
    batch = int(min(proc.max_trials, max(64, DRAW_BYTES // (2 * _bytes_per_trial(one)))))
    want = min(proc.max_trials, max(256, aim(pilot_sd)))
    masks = set_masks(ctx, packed).astype(np.int64)
    chunks: list[np.ndarray] = []
    done = 0
    while True:
        size = min(batch, proc.max_trials - done)
        rows = packed.shape[0]  # the winner, the hand set (and others beside them, same draws)
        both = _tile(_draws(ctx, rngs, size), rows)
        fixed = None if structures is None else np.repeat(structures, size)[:, None]
        chunks.append(_run(ctx, np.repeat(masks, size, axis=0), both, fixed).reshape(rows, size))
        done += size
        trials = np.concatenate(chunks, axis=1)
        if progress:
            progress("confirm", min(done, want), want)
        if done >= proc.max_trials or (done >= want and _se(trials[0]) <= proc.target_se):
            return trials
        if done >= want:  # the pilot's spread was too low: aim again from what is seen
            want = aim(trials[0].std(ddof=1))


@contextlib.contextmanager
def _timed(timings: dict[str, float], stage: str) -> Iterator[None]:
    t0 = time.perf_counter()
    yield
    timings[stage] = time.perf_counter() - t0


def search(cfg: Config | dict, proc: Procedure | None = None, progress: ProgressFn | None = None):
    """The optimum of ``cfg`` (the procedure: docs/optimum.md)."""
    cfg = to_config(cfg) if isinstance(cfg, dict) else cfg
    ctx = context(cfg)
    proc = (proc or Procedure()).resolved(ctx.learned)
    proc.check()
    assert proc.screen_trials and proc.refine_trials and proc.select_trials  # resolved
    started = time.perf_counter()
    timings: dict[str, float] = {}
    seed = cfg.seed
    with _timed(timings, "classes"):
        reps, counts, n_sets, exhaustive = enumerate_sets(ctx, proc, seed, progress)
    with _timed(timings, "screen"):
        screen, _ = _common(ctx, reps, seed, "screen", proc.screen_trials, progress)
    with _timed(timings, "refine"):
        refine_n = min(proc.refine, reps.shape[0])
        best = np.argsort(-screen, kind="stable")[:refine_n]
        refined, _ = _common(ctx, reps[best], seed, "refine", proc.refine_trials, progress)
    with _timed(timings, "select"):
        top_n = min(proc.top, refine_n)
        top = best[np.argsort(-refined, kind="stable")[:top_n]]
        trials = proc.select_trials
        selected, select_trials = _common(ctx, reps[top], seed, "select", trials, progress, True)
    order = np.argsort(-selected, kind="stable")
    winner = top[order[0]]
    with _timed(timings, "confirm"):
        pilot_sd = float(select_trials[order[0]].std(ddof=1))
        hand = pack(ctx, np.asarray(ctx.task.hand_activity(cfg.simulator))[None])
        both = np.concatenate([reps[winner][None], hand])
        confirmed = _confirm(ctx, both, proc, seed, progress, pilot_sd)

    n = confirmed.shape[1]
    best_se = _se(confirmed[0])
    diff = confirmed[0] - confirmed[1]
    runner_ups = []
    for rank, i in enumerate(order[: min(10, top_n)]):
        d = select_trials[order[0]] - select_trials[i]
        runner_ups.append(
            {
                "rank": rank + 1,
                "select_fitness": float(selected[i]),
                "select_se": _se(select_trials[i]),
                "winner_minus_this": float(d.mean()),
                "winner_minus_this_se": _se(d) if rank else 0.0,
                "screen_fitness": float(screen[top[i]]),
                "refine_fitness": float(refined[np.flatnonzero(best == top[i])[0]]),
                "sets_in_class": int(counts[top[i]]),
                "behaviours": set_tables(ctx, reps[top[i]]),
            }
        )
    summary = {
        "best_fitness": float(confirmed[0].mean()),
        "best_se": best_se,
        "best_trials": n,
        "best_sd": float(confirmed[0].std(ddof=1)),
        "target_se_met": best_se <= proc.target_se,
        "best_behaviours": set_tables(ctx, reps[winner]),
        "best_sets_in_class": int(counts[winner]),
        "hand_fitness": float(confirmed[1].mean()),
        "hand_se": _se(confirmed[1]),
        "best_minus_hand": float(diff.mean()),
        "best_minus_hand_se": _se(diff),
        "task": ctx.task.name,
        "structure_mode": cfg.structure.mode.value,
        "structure": list(cfg.structure.order or ()) if not ctx.learned else None,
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
        "screen_seed": {"seed": seed, "spawn_key": [STREAM_ROOT, STAGES.index("screen")]},
        "runner_ups": runner_ups,
        "robot_steps": int(ctx.robot_steps),
        "seconds": time.perf_counter() - started,
        "kernel_seconds": ctx.kernel_seconds,
        "stage_seconds": timings,
        "coevo_version": __version__,
        "versions": environment(),
        "code_digest": code_digest(ctx.task.name),
        "config": to_dict(cfg),
    }
    summary["robot_steps_per_s"] = ctx.robot_steps / max(summary["seconds"], 1e-9)
    return Optimum(summary, _classes(ctx, reps, counts, screen))


def _classes(ctx: Context, reps, counts, screen) -> dict[str, np.ndarray]:
    """The screened distribution: one row per distinct screening fitness (bit-identical values
    are one class of behaviour, however many phenotypes it merges), best first."""
    values, first, inverse = np.unique(-screen, return_index=True, return_inverse=True)
    sets = np.bincount(inverse, weights=counts, minlength=values.size).astype(np.int64)
    phenotypes = np.bincount(inverse, minlength=values.size).astype(np.int64)
    return {"fitness": -values, "sets": sets, "phenotypes": phenotypes, "set": reps[first]}
