"""Runs grouped by task, case and variant (runs that differ only in their seed), the labels that
tell groups apart, the families of cases and the panels of a faceted figure (docs/figures.md, "How
runs are grouped")."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from coevo.analysis import AnalysisError
from coevo.analysis.cases import case_colour, case_label, case_rank
from coevo.analysis.load import Results
from coevo.analysis.names import (
    group_key,
    ignored_keys,
    is_default,
    label_order,
    labels,
    variant_keys,
    varying_keys,
)
from coevo.analysis.parquet import run_columns
from coevo.analysis.where import hashable, unknown_key
from coevo.config.convert import format_value

# assessed and best_so_far: NaN for a run without ga.assess (docs/method.md §9)
GEN_COLUMNS = (
    "generation", "fitness_mean", "fitness_best", "p_hard", "p_soft", "assessed", "best_so_far",
)  # fmt: skip


@dataclass
class Group:
    """The runs of one task, case and variant; ``values[column]`` has shape (seeds, generations)
    for the columns of ``GEN_COLUMNS`` (seeds in ``runs`` order, ascending)."""

    task: str
    case: str
    variant: str
    runs: pd.DataFrame  # the group's rows of Results.runs, by seed
    config: dict  # the first run's config.yaml
    defaults: dict | None  # the case's default config (nested), None if unknown
    generations: np.ndarray  # (G,) 1..G
    values: dict[str, np.ndarray]
    label: str = ""  # the variant as told apart from the other groups of the task
    same_as: str | None = None  # key of an earlier group of the case with the same numbers
    structures: pd.Series | None = None  # final structure -> robots, pooled over seeds
    optimum: dict | None = None  # the optimum.json of its config in the tree (coevo optimum)
    flat: dict = field(default_factory=dict)  # the config flattened, without identity keys
    relevant: dict = field(default_factory=dict)  # ``flat`` without the keys the case ignores

    @property
    def key(self) -> str:
        return group_key(self.case, self.variant)

    @property
    def name(self) -> str:
        """The case's paper name and the label, ``3) hand-designed ... [structure.search=exact]``"""
        return f"{case_label(self.case)} [{self.label}]" if self.label else case_label(self.case)

    @property
    def colour(self) -> str:
        return case_colour(self.case)

    @property
    def seeds(self) -> list[int]:
        return [int(s) for s in self.runs["seed"]]

    @property
    def n(self) -> int:
        return len(self.runs)

    @property
    def breeds(self) -> bool:
        """Evolving by a method that breeds (``ga.method`` esp or joint, not random search)."""
        evolve = (self.config.get("behaviours") or {}).get("kind") == "evolved"
        return evolve and (self.config.get("ga") or {}).get("method") != "random"

    @property
    def learn(self) -> bool:
        return (self.config.get("structure") or {}).get("mode") == "learned"

    @property
    def last(self) -> int:
        return int(self.generations[-1])

    @property
    def mutation_off_after(self) -> int | None:
        """The run's ``ga.mutation_off_after`` when mutation switches off before the end."""
        off = self.flat.get("ga.mutation_off_after")
        if not self.breeds or off is None or int(off) >= self.last:
            return None
        return int(off)

    @property
    def fitness_episodes(self) -> int | None:
        value = self.flat.get("ga.fitness_episodes")
        return None if value is None else int(value)

    def final(self) -> np.ndarray:
        """The final generation's mean fitness of every seed, ``(seeds,)``."""
        return self.values["fitness_mean"][:, -1]


def make_groups(results: Results, warnings: list[str]) -> list[Group]:
    """The groups of a tree, in order: task, case (paper order), variant ([`label_order`][]), with
    their labels (the ``label`` of coevo.load's frame) and ``same_as`` set. A run whose
    generations are not 1..G, or whose G differs from its group's first run, is left out with a
    warning."""
    groups = []
    for (task, case, variant), runs in results.runs.groupby(
        ["task", "case", "variant"], sort=False
    ):
        runs = runs.sort_values("seed", kind="stable")
        kept, rows, gens = [], [], None
        for index, path in zip(runs.index, runs["path"], strict=True):
            # each run's own generations.parquet, in one read, straight to arrays
            columns = run_columns(Path(path) / "generations.parquet", GEN_COLUMNS)
            order = np.argsort(columns["generation"], kind="stable")
            g = columns["generation"][order]
            if not np.array_equal(g, np.arange(1, len(g) + 1)):
                warnings.append(f"skipped {path}: generations.parquet is not 1..{len(g)}")
                continue
            if gens is not None and len(g) != len(gens):
                warnings.append(
                    f"skipped {path}: {len(g)} generations, its group's first run "
                    f"{runs.loc[kept[0], 'path']} has {len(gens)}"
                )
                continue
            gens = g.astype(np.int64) if gens is None else gens
            kept.append(index)
            rows.append({c: columns[c][order] for c in GEN_COLUMNS[1:]})
        if not kept:
            continue
        values = {c: np.vstack([r[c] for r in rows]) for c in GEN_COLUMNS[1:]}
        chosen = runs.loc[kept].reset_index(drop=True)
        config = results.config(chosen["config_hash"].iloc[0])
        flat, skip = variant_keys(config, str(case)), ignored_keys(config)
        groups.append(
            Group(
                task=str(task),
                case=str(case),
                variant=str(variant),
                runs=chosen,
                config=config,
                defaults=results.defaults(str(task), str(case)),
                generations=gens,
                values=values,
                flat=flat,
                relevant={k: v for k, v in flat.items() if k not in skip},
            )
        )
    if "label" in results.runs:  # coevo.load's name of the group: the same everywhere
        for g in groups:
            g.label = str(g.runs["label"].iloc[0])
    else:
        label_groups(groups)
    tasks = tasks_of(groups)
    groups.sort(
        key=lambda g: (tasks.index(g.task), case_rank(g.case), g.case, *label_order(g.label))
    )
    mark_identical(groups)
    return groups


def consistent(a: Group, b: Group) -> bool:
    """Whether ``a`` and ``b`` agree on every key both of their cases use."""
    shared = a.relevant.keys() & b.relevant.keys()
    return all(hashable(a.relevant[k]) == hashable(b.relevant[k]) for k in shared)


def case_families(groups: Sequence[Group]) -> list[tuple[Group, list[Group]]]:
    """The families of cases of one task's groups: (anchor, members in case order). Each group
    but a ``same_as`` copy, the most specific first, anchors the groups [`consistent`][] with it:
    two or more cases, at most one group of each, a family met twice kept once."""
    groups = [g for g in groups if not g.same_as]  # a copy stands for nothing new
    out: list[tuple[Group, list[Group]]] = []
    seen: set[tuple[str, ...]] = set()
    for anchor in sorted(groups, key=lambda g: -len(g.relevant)):
        members = [g for g in groups if consistent(anchor, g)]
        cases = [g.case for g in members]
        key = tuple(g.key for g in members)
        if len(members) < 2 or len(set(cases)) < len(cases) or key in seen:
            continue
        seen.add(key)
        out.append((anchor, members))
    return out


def label_groups(groups: Sequence[Group]) -> None:
    """Set every group's label, among the groups of its task ([`labels`][])."""
    for task in tasks_of(groups):
        mine = [g for g in groups if g.task == task]
        named = labels(mine)
        for g in mine:
            g.label = named[g.key]


def common_changes(groups: Sequence[Group]) -> list[str]:
    """``key=value`` for the keys equal in all ``groups`` but not at the cases' defaults."""
    varying = set(varying_keys(groups))
    users: dict[str, list[Group]] = {}  # key -> the groups whose case uses it
    for g in groups:
        for k in g.relevant:
            users.setdefault(k, []).append(g)
    return [
        f"{k}={format_value(mine[0].relevant[k])}"
        for k, mine in users.items()
        if k not in varying
        and not any(is_default(g, k) for g in mine)
        and any(g.defaults is not None for g in mine)
    ]


def mark_identical(groups: Sequence[Group]) -> None:
    """Set ``same_as`` of a group with the same seeds and mean and best fitness in every
    generation as an earlier group of its case (the keys telling them apart had no effect)."""
    seen: dict[tuple, str] = {}
    for g in groups:
        numbers = (g.values["fitness_mean"].tobytes(), g.values["fitness_best"].tobytes())
        print_ = (g.task, g.case, tuple(g.seeds), *numbers)
        if print_ in seen:
            g.same_as = seen[print_]
        else:
            seen[print_] = g.key


def tasks_of(groups: Sequence[Group]) -> list[str]:
    """The tasks of the groups, in order of appearance."""
    return list(dict.fromkeys(g.task for g in groups))


# --------------------------------------------------------------------------- facets

FACETS = ("variant", "case", "none")


@dataclass
class Panel:
    """One panel of a faceted figure: a title and the groups drawn in it, each with a line label
    and a line-style index (0 for all when the panel tells groups apart by colour alone)."""

    title: str
    groups: list[Group]
    lines: dict[str, str]  # group key -> label of its line style ("" if one style)
    styles: dict[str, int]  # group key -> style index


def check_by(by: str, groups: Sequence[Group]) -> None:
    """AnalysisError (one line) unless ``by`` is a facet the groups can be split by."""
    if by in FACETS:
        return
    keys = {k for g in groups for k in g.flat}
    if by not in keys:
        message = unknown_key(by, sorted(keys), "--by")
        raise AnalysisError(f"{message} (or one of: {', '.join(FACETS)})")


def facets(groups: Sequence[Group], by: str = "variant") -> list[Panel]:
    """The panels of one task's groups by ``--by`` (docs/figures.md, ``fig3_fitness``): colour
    tells cases apart, line style whatever else varies, the same style in every panel."""
    check_by(by, groups)
    if by == "variant":  # a panel per family of cases, and one per group in none
        first = {}  # label -> where its first group comes in ``groups`` (case order)
        for i, g in enumerate(groups):
            first.setdefault(g.label, i)
        fams = sorted(
            case_families(groups),
            key=lambda f: (*label_order(f[0].label)[:2], first.get(f[0].label, 0)),
        )
        split = [members for _, members in fams]
        titles = [anchor.label for anchor, _ in fams]
        placed = {g.key for members in split for g in members}
        for g in groups:
            if g.key not in placed and not g.same_as:  # a copy is drawn where its twin is
                split.append([g])
                titles.append(g.label)
        rest = {g.key: "" for g in groups}
    elif by == "case":
        order = list(dict.fromkeys(g.case for g in groups))
        split = [[g for g in groups if g.case == c] for c in order]
        titles = [case_label(c) for c in order]
        rest = {g.key: g.label for g in groups}
    elif by == "none":
        split, titles = [list(groups)], [""]
        rest = {g.key: g.label for g in groups}
    else:
        values = sorted({hashable(g.flat.get(by)) for g in groups}, key=_value_order)
        split = [[g for g in groups if hashable(g.flat.get(by)) == v] for v in values]
        titles = [f"{by}={format_value(s[0].flat.get(by))}" for s in split]
        rest = labels(groups, exclude=[by])
    distinct = list(dict.fromkeys(rest[g.key] for g in groups))
    style = {label: i for i, label in enumerate(distinct)}
    return [
        Panel(
            title,
            members,
            {g.key: rest[g.key] if len(distinct) > 1 else "" for g in members},
            {g.key: style[rest[g.key]] for g in members},
        )
        for title, members in zip(titles, split, strict=True)
    ]


def _value_order(value: Any) -> tuple:
    if isinstance(value, bool) or value is None:
        return (0, str(value))
    if isinstance(value, int | float) and not math.isnan(float(value)):
        return (1, float(value), "")
    return (2, str(value))


def grid(n: int, most: int = 4) -> tuple[int, int]:
    """(rows, columns) for ``n`` panels: at most ``most`` a row, 2 x 2 for four."""
    cols = max(1, min(n if n <= 3 else 2 if n == 4 else math.ceil(math.sqrt(n)), most))
    return math.ceil(n / cols), cols
