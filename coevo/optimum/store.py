"""The optimum's files, and which optimum belongs to a run: its identity, what the expected trial
fitness of a behaviour set depends on."""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from coevo import tasks
from coevo.config.convert import to_config
from coevo.config.schema import GAConf, StructureConf
from coevo.identity import code_digest
from coevo.optimum.procedure import JSON_NAME, PARQUET_NAME, Procedure
from coevo.optimum.sets import context, set_tables
from coevo.results import read_json, walk_followed, write_atomic, write_json


@dataclass
class Optimum:
    """The result: ``summary`` is what ``optimum.json`` holds, ``classes`` the screened
    distribution (columns ``fitness``, ``sets``, ``phenotypes``, ``set``)."""

    summary: dict
    classes: dict[str, np.ndarray]


def write(folder: Path | str, result: Optimum) -> Path:
    """``optimum.json`` and ``optimum.parquet`` into ``folder`` (atomically, JSON last)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    c = result.classes
    sets = pa.FixedSizeBinaryArray.from_buffers(
        pa.binary(c["set"].shape[1]), len(c["fitness"]), [None, pa.py_buffer(c["set"].tobytes())]
    )
    table = pa.table(c | {"set": sets})  # the columns in the order of Optimum.classes
    write_atomic(folder / PARQUET_NAME, lambda tmp: pq.write_table(table, tmp))
    write_json(folder / JSON_NAME, result.summary)
    return folder / JSON_NAME


def decode_set(config: dict, packed: bytes) -> dict[str, list[int]]:
    """A ``set`` of ``optimum.parquet`` (bit j of the set is bit j % 8 of byte j // 8, behaviours
    in the task's order, each over its states) as activity tables per behaviour name."""
    ctx = context(to_config(config))
    return set_tables(ctx, np.frombuffer(packed, dtype=np.uint8).copy())


def identity(config: dict) -> dict:
    """What an optimum depends on, from a resolved config dict: the task, its ``simulator.*``
    keys, ``structure.mode``, and ``structure.order`` (fixed) or the learning's keys (learned);
    docs/optimum.md, "Which optimum belongs to a run", says why."""
    sim = dict(config.get("simulator") or {"name": "lifting"})
    st, g = config.get("structure", {}), config.get("ga", {})
    d, dg = StructureConf(), GAConf()  # a key an older folder lacks has its default
    out: dict = {"simulator": sim, "structure.mode": st.get("mode", d.mode.value)}
    if out["structure.mode"] == "fixed":
        out["structure.order"] = list(st.get("order") or tasks.get(sim["name"]).hand_order)
        return out
    search = st.get("search", d.search.value)
    out.update(
        {
            "structure.search": search,
            "structure.candidates": st.get("candidates", d.candidates)
            if search == "stochastic"
            else None,
            "structure.epsilon": float(st.get("epsilon", d.epsilon)),
            "structure.alpha0": float(st.get("alpha0", d.alpha0)),
            "structure.alpha_decay": float(st.get("alpha_decay", d.alpha_decay)),
            "ga.episodes": int(g.get("episodes", dg.episodes)),
            "ga.fitness_episodes": int(g.get("fitness_episodes", dg.fitness_episodes)),
        }
    )
    return out


def _key(config) -> str:
    """The canonical JSON of a config's [`identity`][]."""
    return json.dumps(identity(config), sort_keys=True, default=str)


def _held_key(config) -> str | None:
    """``_key`` of a config read from a file; None when it is not one."""
    try:
        return _key(config)
    except (KeyError, TypeError, AttributeError, tasks.TaskError):
        return None


def find_optimum(root: Path | str, config: dict) -> dict | None:
    """The ``optimum.json`` below ``root`` (any depth) of [`identity`][] ``config``'s (a resolved
    config dict), as [`match_optimum`][] picks it, with a ``path`` key; or None."""
    return match_optimum(scan_optima(root), config)


def scan_optima(root: Path | str) -> list[dict]:
    """Every readable ``optimum.json`` below ``root`` (hidden folders skipped; symbolic links to
    folders followed, each real folder once), each with its ``path``, in path order: what
    [`match_optimum`][] chooses from (read once for many runs)."""
    paths = [Path(d) / JSON_NAME for d, _, names in walk_followed(root) if JSON_NAME in names]
    found = [(path, read_json(path)) for path in paths]
    return [{**d, "path": str(p)} for p, d in found if d and "best_fitness" in d and "config" in d]


def match_optimum(optima: list[dict], config: dict) -> dict | None:
    """The optimum of [`scan_optima`][]'s list with the same [`identity`][] as ``config``:
    an exhaustive search first, then the smallest ``best_se``, then the path; None if none."""
    want = _key(config)
    same = [data for data in optima if _held_key(data.get("config")) == want]
    same.sort(key=lambda d: (not d.get("exhaustive", False), d.get("best_se", math.inf), d["path"]))
    return same[0] if same else None


def previous(folder: Path | str, config: dict, proc: Procedure) -> str:
    """What ``folder`` holds for this config and procedure: ``absent``, ``complete`` (the same
    [`identity`][], seed and options, by this code), ``stale`` (by other code, whose config may
    lack keys added since) or ``other`` (another optimum or other options)."""
    existing = read_json(Path(folder) / JSON_NAME)
    if existing is None:
        return "absent"
    held = existing.get("config")
    same = _held_key(held) == _key(config) and held.get("seed") == config.get("seed")
    if not same or existing.get("procedure") != asdict(proc):
        return "other"
    task = config["simulator"]["name"]
    return "complete" if existing.get("code_digest") == code_digest(task) else "stale"
