"""A run's tables from its history ([`coevo.experiment.run`][]): the generation table's
statistics, the trials table, and the champion with its replayed episode (Fig. 4); docs/results.md
has every column."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coevo.agent.behaviours import greedy_activity
from coevo.agent.structure import permutations
from coevo.lifetime import kernel_module, replay, trace_names
from coevo.streams import stream
from coevo.tasks.contract import Task

Columns = dict[str, np.ndarray]  # a table: ordered columns of equal length (2-D: a list column)


@dataclass(frozen=True)
class Names:
    """Display names of a task's structures and controlling behaviours."""

    structures: np.ndarray  # (n!,) "A>B>C" for every structure, highest layer first
    control: np.ndarray  # (n + 1,) behaviour names, then "none" (index -1)


def names_of(task: Task, perms: np.ndarray) -> Names:
    b = task.behaviours
    return Names(
        np.array([">".join(b[i] for i in perm) for perm in perms]),
        np.array([*b, "none"]),
    )


def generation_stats(fitness: np.ndarray, final: np.ndarray, names: Names) -> Columns:
    """The generation table's statistics of every generation at once: ``fitness`` (G, T) trial
    fitness, ``final`` (G, T, R) each robot's structure in its last episode."""
    G, T = fitness.shape
    S = len(names.structures)
    keys = final.reshape(G, -1) + S * np.arange(G)[:, None]  # (generation, structure) pairs
    counts = np.bincount(keys.ravel(), minlength=G * S).reshape(G, S)
    return {
        "fitness_std": fitness.std(axis=1, ddof=1) if T > 1 else np.zeros(G),
        "fitness_min": fitness.min(axis=1),
        "fitness_median": np.median(fitness, axis=1),
        "structure_mode": names.structures[counts.argmax(axis=1)],
        "structure_share": counts.max(axis=1) / final[0].size,
    }


def trials_table(history: dict[str, list[np.ndarray]], trials: int, task, names) -> Columns:
    members = np.concatenate(history["members"])
    final = np.concatenate(history["final"])
    generations = len(history["fitness"])
    data: Columns = {
        "generation": np.repeat(np.arange(1, generations + 1), trials),
        "trial": np.tile(np.arange(trials), generations),
    }
    data |= {f"ind_{name}": members[:, b] for b, name in enumerate(task.behaviours)}
    if "structure_ind" in history:  # the structure individual of each trial (§9)
        data["ind_structure"] = np.concatenate(history["structure_ind"])
    data["fitness"] = np.concatenate(history["fitness"])
    data |= {f"structure_r{i}": names.structures[final[:, i]] for i in range(final.shape[1])}
    data["episode_reward"] = np.concatenate(history["ep"])  # (rows, episodes): a list column
    return data


def champion_of(cfg, task, names, tables, masks, members, fitness, life, q=None, rule=None):
    """The best trial of the final generation, and one replayed episode of it (Fig. 4). With
    learned behaviours ``q`` (T, R, n, W, 2), each robot's own tables, or (T, 1, n, W, 2), the
    team's; with ``rule`` (q_learning) they act only where they apply (docs/method.md §10)."""
    best = int(np.argmax(fitness))
    structures = life.structures[best, -1]
    perms = permutations(task.n)
    states = task.states(cfg.simulator)
    applies = None if rule is None else rule.applicable
    champion = {
        "case": cfg.case,
        "seed": cfg.seed,
        "generation": cfg.ga.generations,
        "trial": best,
        "fitness": float(fitness[best]),
        "behaviour_order": list(task.behaviours),
        "behaviours": {
            name: {
                "individual": int(members[best, b]),
                "q": np.asarray(tables[b][best]).tolist(),
                "activity": greedy_activity(tables[b][best]).tolist(),
            }
            if q is None
            else {  # one table a robot, or the team's one (§10)
                "q": [robot[b, :s].tolist() for robot in q[best]],
                "activity": [_learned(robot[b, :s], applies, b).tolist() for robot in q[best]],
            }
            for (b, name), s in zip(enumerate(task.behaviours), states, strict=True)
        },
        "structures": [[task.behaviours[b] for b in perms[p]] for p in structures],
        "values": life.values[best].tolist(),
    }
    module = kernel_module(task)
    world = module.draw_world(stream(cfg.seed, "replay"), 1, 1, cfg.simulator)
    rec = replay(task, cfg.simulator, masks[best], structures, world,
                 None if q is None else q[best], rule)  # fmt: skip
    layer = rec["ctrl"]  # (steps, R) controlling layer, -1 for none
    steps, robots = layer.shape
    behaviour = perms[structures][np.arange(robots), np.maximum(layer, 0)]
    behaviour = np.where(layer >= 0, behaviour, -1)
    data: Columns = {
        "step": np.repeat(np.arange(steps), robots),
        "robot": np.tile(np.arange(robots), steps),
    }
    data |= {name: rec["trace"][:, :, j].ravel() for j, name in enumerate(trace_names(task))}
    data["layer"] = layer.ravel()
    data["controlling"] = names.control[behaviour.ravel()]
    data["reward"] = rec["reward"].ravel()
    if hasattr(module, "trajectory"):
        data = module.trajectory(data, cfg.simulator)
    labels = getattr(module, "WORLD", [f"world{i}" for i in range(len(world))])
    replayed = {name: np.asarray(a)[0, 0].tolist() for name, a in zip(labels, world, strict=False)}
    champion["replay"] = {**replayed, "episode_reward": rec["episode_reward"]}
    return champion, data


def _learned(table: np.ndarray, applies: np.ndarray | None, b: int) -> np.ndarray:
    """A learned behaviour's activity: eq (16), and 0 where it does not apply (q_learning, §10)."""
    activity = greedy_activity(table)
    return activity if applies is None else activity & applies[b, : len(activity)]
