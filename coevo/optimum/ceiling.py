"""The ceiling: the best fixed-structure value over every structure (docs/optimum.md, "The
ceiling"), by the optimum's four stages over every controller of every structure, the screen
raced ([`coevo.optimum.race`][]); ``coevo optimum --every-structure``."""

from __future__ import annotations

import csv
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from coevo.agent.structure import permutations, structure_index
from coevo.config.convert import to_config, to_dict
from coevo.config.schema import Config, Mode
from coevo.errors import OptimumError
from coevo.identity import code_digest
from coevo.optimum.controllers import every_controller, structures_of
from coevo.optimum.procedure import STAGES, STREAM_ROOT, Procedure, ProgressFn, stage_streams
from coevo.optimum.race import Race, race
from coevo.optimum.sets import context, pack, set_tables
from coevo.optimum.stages import _common, _confirm, _draws, _se, _timed
from coevo.optimum.store import identity
from coevo.results import read_json, write_atomic, write_json
from coevo.version import __version__

CEILING_JSON = "ceiling.json"
CEILING_CSV = "ceiling.csv"
COLUMNS = ("task", "structure", "value", "se", "ci_low", "ci_high", "trials", "procedure",
           "seconds")  # fmt: skip
Z95 = 1.959963984540054  # the normal distribution's 97.5 % quantile


def ceiling_identity(config: dict) -> dict:
    """What the ceiling depends on: the task and its ``simulator.*`` keys (every structure is
    searched, so not ``structure.order``)."""
    out = identity(config)
    out.pop("structure.order", None)
    return out | {"structure": "every"}


def procedure_of(proc: Procedure, rule: Race) -> dict:
    """Every option of a ceiling's search (the stages' and the race's)."""
    return asdict(proc) | {"race_rounds": list(rule.rounds), "race_z": rule.z}


def check(cfg: Config) -> None:
    """Refuse a config whose structure is not fixed: the ceiling is over fixed structures."""
    if cfg.structure.mode != Mode.fixed:
        raise OptimumError(
            f"--every-structure searches fixed structures, not structure.mode="
            f"{cfg.structure.mode.value} (case={cfg.case}): give case=evolve_fixed or hand_fixed"
        )


def every_structure(
    cfg: Config | dict,
    proc: Procedure | None = None,
    rule: Race | None = None,
    progress: ProgressFn | None = None,
) -> dict:
    """The ceiling of ``cfg``'s task: the summary that ``ceiling.json`` holds."""
    cfg = to_config(cfg) if isinstance(cfg, dict) else cfg
    check(cfg)
    ctx = context(cfg)
    proc, rule = (proc or Procedure()).resolved(False), rule or Race()
    proc.check()
    assert proc.screen_trials and proc.refine_trials and proc.select_trials  # resolved
    rule.check(proc.screen_trials)
    started, timings = time.perf_counter(), dict[str, float]()
    with _timed(timings, "controllers"):
        if progress:
            progress("controllers", 0, 1)
        pool = Pool(*every_controller(ctx))
        if progress:
            progress("controllers", 1, 1)
    found = _stages(ctx, proc, rule, pool, timings, progress)
    summary = _summary(ctx, proc, rule, pool, found)
    summary["seconds"] = time.perf_counter() - started
    summary["kernel_seconds"] = ctx.kernel_seconds
    summary["stage_seconds"] = timings
    summary["robot_steps_per_s"] = ctx.robot_steps / max(summary["seconds"], 1e-9)
    summary.update(coevo_version=__version__, code_digest=code_digest(ctx.task.name))
    summary["config"] = to_dict(cfg)
    return summary


@dataclass
class Pool:
    """Every controller of every structure ([`every_controller`][]): its first structure, its
    minimal set, and the controllers each structure reaches."""

    structures: np.ndarray
    packed: np.ndarray
    reached: np.ndarray


def _stages(ctx, proc: Procedure, rule: Race, pool: Pool, timings: dict, progress) -> dict:
    """The four stages over the pool, the screen raced (docs/optimum.md)."""
    seed, S, st, packed = ctx.cfg.seed, proc.screen_trials, pool.structures, pool.packed
    assert S is not None and proc.refine_trials is not None and proc.select_trials is not None
    screen_draws = _draws(ctx, stage_streams(seed, "screen"), S)

    def evaluate(rows: np.ndarray, lo: int, hi: int, label: str) -> np.ndarray:
        bar = progress and _named(progress, label)
        draws = screen_draws.subset(slice(lo, hi))
        return _common(ctx, packed[rows], seed, "screen", hi - lo, bar, True, st[rows], draws)[1]

    with _timed(timings, "screen"):
        alive, values, log, spent = race(evaluate, packed.shape[0], S, proc.refine, rule)
        screen = values.mean(axis=1)
    with _timed(timings, "refine"):
        best = alive[np.argsort(-screen, kind="stable")[: proc.refine]]
        refined, _ = _common(ctx, packed[best], seed, "refine", proc.refine_trials, progress,
                             structures=st[best])  # fmt: skip
    with _timed(timings, "select"):
        top = best[np.argsort(-refined, kind="stable")[: proc.top]]
        selected, trials = _common(ctx, packed[top], seed, "select", proc.select_trials,
                                   progress, True, st[top])  # fmt: skip
    order = np.argsort(-selected, kind="stable")
    winner = top[order[0]]
    hand_structure = structure_index(ctx.task.index(ctx.task.hand_order), permutations(ctx.task.n))
    under_hand = _reached_by(ctx, hand_structure, top[order], pool)
    with _timed(timings, "confirm"):
        hand = pack(ctx, np.asarray(ctx.task.hand_activity(ctx.cfg.simulator))[None])
        rows = [packed[winner][None], hand, *(packed[top[order[r]]][None] for r in under_hand)]
        structures = [st[winner], hand_structure, *(st[top[order[r]]] for r in under_hand)]
        confirmed = _confirm(ctx, np.concatenate(rows), proc, seed, progress,
                             float(trials[order[0]].std(ddof=1)), np.array(structures))  # fmt: skip
    return {"alive": alive, "log": log, "spent": spent, "refined": best.size, "top": top,
            "selected": selected, "select_trials": trials, "order": order, "winner": winner,
            "confirmed": confirmed, "under_hand": under_hand,
            "screen_best": np.sort(screen)[::-1][:10]}  # fmt: skip


def _reached_by(ctx, structure: int, ranked: np.ndarray, pool: Pool) -> list[int]:
    """The rank of the first of the ``ranked`` controllers that ``structure`` reaches: ``[rank]``,
    or ``[]`` when none is."""
    for rank, i in enumerate(ranked):
        if structure in structures_of(ctx, pool.packed[i], int(pool.structures[i])):
            return [rank]
    return []


def _summary(ctx, proc: Procedure, rule: Race, pool: Pool, f: dict) -> dict:
    """The ceiling's numbers, as ``ceiling.json`` holds them (docs/optimum.md, "The ceiling")."""
    confirmed, top, order, trials = f["confirmed"], f["top"], f["order"], f["select_trials"]
    winner, st, perms = f["winner"], pool.structures, permutations(ctx.task.n)

    def names(q) -> list[str]:
        return [ctx.task.behaviours[b] for b in perms[int(q)]]

    n, se, value = confirmed.shape[1], _se(confirmed[0]), float(confirmed[0].mean())
    diff = confirmed[0] - confirmed[1]
    runner_ups = []
    for rank, i in enumerate(order[:10]):
        d = trials[order[0]] - trials[i]
        runner_ups.append(
            {
                "rank": rank + 1,
                "select_fitness": float(f["selected"][i]),
                "select_se": _se(trials[i]),
                "winner_minus_this": float(d.mean()),
                "winner_minus_this_se": _se(d) if rank else 0.0,
                "structure": names(st[top[i]]),
                "behaviours": set_tables(ctx, pool.packed[top[i]]),
            }
        )
    sharing = structures_of(ctx, pool.packed[winner], int(st[winner]))
    hand_best = None
    if f["under_hand"]:  # the hand structure's best of the select stage, on the same draws
        rank, d = f["under_hand"][0], confirmed[0] - confirmed[2]
        hand_best = {
            "select_rank": rank + 1,
            "fitness": float(confirmed[2].mean()),
            "se": _se(confirmed[2]),
            "best_minus_this": float(d.mean()),
            "best_minus_this_se": _se(d),
            "behaviours": set_tables(ctx, pool.packed[top[order[rank]]]),
        }
    return {
        "best_fitness": value,
        "best_se": se,
        "ci_low": value - Z95 * se,
        "ci_high": value + Z95 * se,
        "best_trials": n,
        "best_sd": float(confirmed[0].std(ddof=1)),
        "target_se_met": se <= proc.target_se,
        "best_structure": names(st[winner]),
        "best_structures": [names(q) for q in sharing],
        "best_behaviours": set_tables(ctx, pool.packed[winner]),
        "hand_fitness": float(confirmed[1].mean()),
        "hand_se": _se(confirmed[1]),
        "best_minus_hand": float(diff.mean()),
        "best_minus_hand_se": _se(diff),
        "hand_structure_best": hand_best,
        "task": ctx.task.name,
        "identity": ceiling_identity(to_dict(ctx.cfg)),
        "structures": int(perms.shape[0]),
        "controllers": int(pool.packed.shape[0]),
        "structure_classes": int(pool.reached.sum()),
        "classes_per_structure": {" > ".join(names(q)): int(c) for q, c in enumerate(pool.reached)},
        "procedure": procedure_of(proc, rule),
        "race": f["log"],
        "screen_survivors": int(f["alive"].size),
        "screen_best": [float(v) for v in f["screen_best"]],
        "stage_trials": {
            "screen": int(f["spent"]),
            "screen_exhaustive": int(pool.packed.shape[0] * proc.screen_trials),
            "refine": int(f["refined"] * proc.refine_trials),
            "select": int(top.size * proc.select_trials),
            "confirm": int(confirmed.size),
        },
        "seed": ctx.cfg.seed,
        "screen_seed": {"seed": ctx.cfg.seed, "spawn_key": [STREAM_ROOT, STAGES.index("screen")]},
        "runner_ups": runner_ups,
        "robot_steps": int(ctx.robot_steps),
    }


def _named(progress: ProgressFn, label: str):
    return lambda stage, done, total: progress(label, done, total)


def describe(procedure: dict) -> str:
    """A ceiling's procedure in one line (the table's ``procedure``)."""
    p = procedure
    rounds = ",".join(map(str, p["race_rounds"])) or "none (exhaustive)"
    return (
        f"every structure; race after {rounds} of {p['screen_trials']} screen trials, "
        f"z {p['race_z']:g}; refine {p['refine']} x {p['refine_trials']}; select {p['top']} x "
        f"{p['select_trials']}; confirm to SE {p['target_se']:g}"
    )


def table_row(s: dict) -> dict:
    """The ceiling's row of ``ceiling.csv`` (``COLUMNS``)."""
    return {
        "task": s["task"],
        "structure": " > ".join(s["best_structure"]),
        "value": f"{s['best_fitness']:.6f}",
        "se": f"{s['best_se']:.6f}",
        "ci_low": f"{s['ci_low']:.6f}",
        "ci_high": f"{s['ci_high']:.6f}",
        "trials": s["best_trials"],
        "procedure": describe(s["procedure"]) + f"; seed {s['seed']}",
        "seconds": f"{s['seconds']:.1f}",
    }


def write_table(path: Path | str, summary: dict) -> Path:
    """The one-row table of a ceiling, atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)

    def put(tmp: Path) -> None:
        with open(tmp, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=COLUMNS, lineterminator="\n")
            writer.writeheader()
            writer.writerow(table_row(summary))

    write_atomic(path, put)
    return path


def write(folder: Path | str, summary: dict) -> Path:
    """``ceiling.csv`` and ``ceiling.json`` into ``folder`` (JSON last)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    write_table(folder / CEILING_CSV, summary)
    write_json(folder / CEILING_JSON, summary)
    return folder / CEILING_JSON


def previous(folder: Path | str, config: dict, procedure: dict) -> str:
    """What ``folder`` holds: ``absent``, ``complete`` (this ceiling, seed and options, by this
    code), ``stale`` (by other code) or ``other``."""
    held = read_json(Path(folder) / CEILING_JSON)
    if held is None:
        return "absent"
    same = held.get("identity") == ceiling_identity(config) and held.get("seed") == config["seed"]
    if not same or held.get("procedure") != procedure:
        return "other"
    return "complete" if held.get("code_digest") == code_digest(held["task"]) else "stale"
