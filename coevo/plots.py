"""The paper's figures and a statistical summary, from the Parquet results of a tree of run folders.

``make_figures(root)`` finds every complete run below ``root`` (one run, a sweep, or a tree of
sweeps), groups the runs by case and *variant* (the config keys other than seed and case that differ
between the runs found), and writes into ``root/figures`` (or ``out``):

- ``fig3_fitness``: Fig. 3, the mean over seeds of the generation mean fitness (eq 13) per group,
  with a 95 % bootstrap confidence band of that mean, the mean best trial as a dotted line in the
  same colour, and a marker where mutation switches off;
- ``fig4_trajectory``: Fig. 4, one episode of a run's final champion: the robots' heights, the
  tilt, and which behaviour controls each robot at each step;
- ``structures``: for the learning cases, the share of robots whose final structure puts each
  behaviour in each layer, next to the hand-designed structure;
- ``mutation_rates``: p_hard and p_soft over generations for the evolving cases;
- ``summary.csv`` and ``comparisons.csv``: the numbers behind the figures (see :func:`summarise`
  and :func:`compare` for every statistical choice).

It reads only files (never live objects). Every figure function takes loaded data and returns a
:class:`matplotlib.figure.Figure`, so tests can inspect what is drawn. matplotlib and scipy are
imported lazily: importing this module stays cheap for the CLI.
"""

from __future__ import annotations

import json
import math
import os
import re
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from coevo.config import CASES
from coevo.config import HAND_ORDER as HAND_STRUCTURE
from coevo.results import (
    CONFIG,
    FAILED,
    MANIFEST,
    TABLES,
    Run,
    digest_warning,
    find_runs,
    flatten,
    format_value,
    read_json,
    select,
    write_atomic,
)

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure
    from rich.console import Console

HAND_ORDER = tuple(HAND_STRUCTURE)  # the hand-designed structure, highest layer first
CASE_ORDER = tuple(CASES)
CASE_KEYS = CASES  # (behaviours.kind, structure.mode) each case sets: not a variant key
CASE_LABELS = {  # as in the caption of the paper's Fig. 3
    "evolve_learn": "1) beh. evolution & str. learning",
    "evolve_fixed": "2) beh. evolution & hand-designed str.",
    "hand_learn": "3) hand-designed beh. & str. learning",
    "hand_fixed": "4) hand-designed beh. & str.",
}
BEHAVIOUR_COLOURS = {
    "Stop": "#d62728",
    "SlowDown": "#ff7f0e",
    "HurryUp": "#2ca02c",
    "DontGoFast": "#9467bd",
    "PushMore": "#1f77b4",
    "none": "#dddddd",
}
ABBREV = {"Stop": "St", "SlowDown": "SD", "HurryUp": "HU", "DontGoFast": "DGF", "PushMore": "PM"}
# Robot lines of Fig. 4: kept apart from the behaviour colours of its strip.
ROBOT_STYLES = (("black", "-"), ("#8c564b", "--"), ("#17becf", "-."))
FIGURES = ("fig3_fitness", "fig4_trajectory", "structures", "mutation_rates")
LEVEL = 0.95  # confidence level of every interval
RESAMPLES = 2000  # bootstrap resamples
BOOTSTRAP_SEED = 0  # fixed, so the same results give the same intervals
LAST_K = 6  # "mean over the last 6 generations": the generations bred without mutation
REACH = 0.9  # "first reaches 90 % of its final level"
_GEN_COLUMNS = ["generation", "fitness_mean", "fitness_best", "p_hard", "p_soft"]
_STRUCT_COLUMNS = ["generation", "structure_r0", "structure_r1", "structure_r2"]
_TRAJ_COLUMNS = ["step", "robot", "z", "tilt", "controlling"]
_IGNORED_KEYS = {"seed", "case"}


class PlotError(Exception):
    """Results that cannot be plotted; the message is one line for the user."""


@dataclass
class PlotReport:
    """What :func:`make_figures` did."""

    files: list[Path]  # every file written
    summary: pd.DataFrame  # what summary.csv holds
    comparisons: pd.DataFrame  # pairwise tests (comparisons.csv)
    warnings: list[str]  # one line each (skipped runs, unreadable files ...)
    runs: int  # complete runs used
    skipped: int  # run folders skipped (incomplete, failed, corrupt, duplicate)


@dataclass
class RunData:
    """What the figures need from one complete run."""

    path: Path
    case: str
    seed: int
    config: dict
    generations: pd.DataFrame  # _GEN_COLUMNS, one row per generation 1..G
    structures: np.ndarray | None  # (layer, behaviour in HAND_ORDER) counts, final generation
    modes: pd.Series | None = None  # final-generation count of each whole structure string
    variant: str = ""

    @property
    def final_mean(self) -> float:
        return float(self.generations["fitness_mean"].iloc[-1])


@dataclass
class Group:
    """The runs of one case and variant (they differ only in their seed)."""

    case: str
    variant: str
    runs: list[RunData]
    colour: str = "C0"

    @property
    def key(self) -> str:
        return f"{self.case} [{self.variant}]" if self.variant else self.case

    @property
    def label(self) -> str:
        base = CASE_LABELS.get(self.case, self.case)
        return f"{base} [{self.variant}]" if self.variant else base

    @property
    def config(self) -> dict:
        return self.runs[0].config

    @property
    def evolve(self) -> bool:
        return _get(self.config, "behaviours.kind") == "evolved"

    @property
    def learn(self) -> bool:
        return _get(self.config, "structure.mode") == "learned"

    @property
    def seeds(self) -> list[int]:
        return [r.seed for r in self.runs]

    @property
    def mutation_off_after(self) -> int | None:
        """The last generation bred with mutation, if mutation switches off before the end."""
        off = _get(self.config, "ga.mutation_off_after")
        gens = len(self.runs[0].generations)
        if not self.evolve or off is None or int(off) >= gens:
            return None
        return int(off)

    def matrix(self, column: str) -> tuple[np.ndarray, np.ndarray]:
        """(generations, values) with values of shape (seeds, generations)."""
        gens = self.runs[0].generations["generation"].to_numpy()
        values = np.vstack([r.generations[column].to_numpy(dtype=float) for r in self.runs])
        return gens, values

    def final(self) -> np.ndarray:
        """The final-generation mean fitness of every seed."""
        return np.array([r.final_mean for r in self.runs])

    def structure_counts(self) -> np.ndarray | None:
        """(layer, behaviour) counts of the final-generation robots, pooled over seeds."""
        counts = [r.structures for r in self.runs if r.structures is not None]
        return np.sum(counts, axis=0) if counts else None

    def top_structure(self) -> tuple[str, float] | None:
        """The most common whole final structure of the group's robots, and its share."""
        modes = [r.modes for r in self.runs if r.modes is not None]
        if not modes:
            return None
        total = pd.concat(modes).groupby(level=0).sum().sort_index()
        best = str(total.idxmax())
        return best, float(total[best] / total.sum())


@dataclass
class Results:
    """The usable runs of a results tree, grouped, and what was skipped on the way."""

    root: Path
    groups: list[Group]
    warnings: list[str] = field(default_factory=list)
    skipped: int = 0

    @property
    def runs(self) -> int:
        return sum(len(g.runs) for g in self.groups)


# --------------------------------------------------------------------------- loading


def _get(config: dict, dotted: str) -> Any:
    node: Any = config
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def variant_labels(configs: Sequence[dict]) -> list[str]:
    """A label per config naming the keys that differ between the configs, other than ``seed``,
    ``case`` and the keys the case itself sets (``behaviours.kind``, ``structure.mode``, unless
    overridden away from the case's values), e.g. ``"structure.search=exact"``; ``""`` when the
    config differs in nothing else."""
    flat = []
    for cfg in configs:
        f = {k: v for k, v in flatten(cfg).items() if k not in _IGNORED_KEYS}
        kind, mode = CASE_KEYS.get(cfg.get("case"), (None, None))
        if f.get("behaviours.kind") == kind:
            f.pop("behaviours.kind")
        if f.get("structure.mode") == mode:
            f.pop("structure.mode")
        flat.append(f)
    keys = sorted(set().union(*flat)) if flat else []
    missing = object()
    differing = [k for k in keys if len({_hashable(f.get(k, missing)) for f in flat}) > 1]
    return [", ".join(f"{k}={format_value(f[k])}" for k in differing if k in f) for f in flat]


def _hashable(value: Any) -> Any:
    try:
        hash(value)
    except TypeError:
        return json.dumps(value, sort_keys=True, default=str)
    return value


def _reason(exc: BaseException) -> str:
    """One short line from an exception."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    text = re.sub(r"^Could not open Parquet input source '[^']*': ", "", text)
    return text if len(text) <= 140 else text[:137] + "..."


def _read_table(path: Path, columns: list[str]) -> Any:
    """A pyarrow Table of ``columns``; ValueError (one line) if missing or unreadable."""
    import pyarrow.parquet as pq

    try:
        return pq.read_table(path, columns=columns)
    except FileNotFoundError:
        raise ValueError(f"{path.name} is missing") from None
    except Exception as exc:  # pyarrow raises several types for a corrupt file
        raise ValueError(f"{path.name} is unreadable ({_reason(exc)})") from None


def _read(path: Path, columns: list[str]) -> pd.DataFrame:
    return _read_table(path, columns).to_pandas()


def parse_structure(text: str) -> list[str]:
    """``"Stop>SlowDown>..."`` (highest layer first) as a list; ValueError if not a structure."""
    names = text.split(">")
    if sorted(names) != sorted(HAND_ORDER):
        raise ValueError(f"{text!r} is not a structure of the five behaviours")
    return names


def layer_counts(modes: pd.Series) -> np.ndarray:
    """Counts[layer, behaviour] from the counts of whole structure strings (``modes``: string ->
    count); behaviours in HAND_ORDER, layer 0 = highest."""
    counts = np.zeros((len(HAND_ORDER), len(HAND_ORDER)))
    column = {name: i for i, name in enumerate(HAND_ORDER)}
    for text, n in modes.items():
        for layer, name in enumerate(parse_structure(str(text))):
            counts[layer, column[name]] += n
    return counts


def load_run(run: Run) -> RunData:
    """Read what the figures need from one complete run; ValueError (one line) if unusable."""
    import pyarrow.parquet as pq

    config = run.config if isinstance(run.config, dict) else {}
    case = str(config.get("case", run.manifest.get("case", "")))
    seed = config.get("seed", run.manifest.get("seed"))
    if not case or seed is None:
        raise ValueError("config.yaml has no case or seed")
    gens = _read(run.path / "generations.parquet", _GEN_COLUMNS)
    expected = _get(config, "ga.generations")
    if gens.empty:
        raise ValueError("generations.parquet has no rows")
    gens = gens.sort_values("generation", ignore_index=True)
    if not np.array_equal(gens["generation"].to_numpy(), np.arange(1, len(gens) + 1)) or (
        expected is not None and len(gens) != int(expected)
    ):
        raise ValueError(f"generations.parquet has {len(gens)} of {expected} generations")
    structures = modes = None
    if _get(config, "structure.mode") == "learned":
        last = int(gens["generation"].iloc[-1])
        modes = _final_structures(run.path / "trials.parquet", last)
        try:
            structures = layer_counts(modes)
        except ValueError as exc:
            raise ValueError(f"trials.parquet: {exc}") from None
    for name in TABLES:  # every table must at least be a readable Parquet file
        path = run.path / f"{name}.parquet"
        try:
            pq.read_metadata(path)
        except FileNotFoundError:
            raise ValueError(f"{path.name} is missing") from None
        except Exception as exc:
            raise ValueError(f"{path.name} is unreadable ({_reason(exc)})") from None
    return RunData(run.path, case, int(seed), config, gens, structures, modes)


def _final_structures(path: Path, generation: int) -> pd.Series:
    """How many robots (all robots of all trials of ``generation``) ended in each structure."""
    import pyarrow as pa
    import pyarrow.compute as pc

    table = _read_table(path, _STRUCT_COLUMNS)
    mask = pc.equal(table["generation"], generation)
    chunks = [c for name in _STRUCT_COLUMNS[1:] for c in pc.filter(table[name], mask).chunks]
    counts = pa.chunked_array(chunks, type=table.schema.field("structure_r0").type).value_counts()
    if len(counts) == 0:
        raise ValueError(f"trials.parquet has no rows for generation {generation}")
    values = [str(v) for v in counts.field("values").to_pylist()]
    return pd.Series(counts.field("counts").to_numpy(), index=values).sort_index()


def _skip_reason(path: Path) -> str:
    failed = read_json(path / FAILED)
    if failed is not None:
        error = " ".join(str(failed.get("error", "")).split())
        error = error if len(error) <= 100 else error[:97] + "..."
        return f"failed ({error})" if error else "failed"
    manifest = read_json(path / MANIFEST)
    if manifest is not None and manifest.get("status") == "complete":
        return "config.yaml is unreadable"
    if (path / MANIFEST).exists():
        return "manifest.json is unreadable or not complete"
    return "incomplete (no manifest.json)"


def _group_sort_key(case: str, variant: str) -> tuple:
    index = CASE_ORDER.index(case) if case in CASE_ORDER else len(CASE_ORDER)
    return (index, case, variant)


def _palette(n: int) -> list[str]:
    if n <= 10:
        return [f"C{i}" for i in range(n)]
    from matplotlib import colormaps

    cmap = colormaps["tab20"]
    return [cmap(i % 20) for i in range(n)]


def load_results(root: Path | str, where: Sequence[tuple[str, str]] = ()) -> Results:
    """Every usable run below ``root`` (matching ``where``, see :func:`coevo.results.select`),
    grouped by case and variant (paper order). Incomplete, failed, damaged, corrupt and duplicate
    runs are skipped with a warning each, runs of several code digests get one; PlotError if none
    is left."""
    root = Path(root)
    if not root.exists():
        raise PlotError(f"{root} does not exist")
    if not root.is_dir():
        raise PlotError(f"{root} is not a folder")
    found = find_runs(root)
    complete, other = select(found.complete, where), found.other
    warnings = [f"skipped {p}: {_skip_reason(p)}" for p in other]
    warnings += [f"skipped {p}: damaged ({why})" for p, why in found.damaged]
    warnings += [w for w in [digest_warning(complete)] if w]
    skipped = len(other) + len(found.damaged)
    loaded: list[RunData] = []
    for run in complete:
        try:
            loaded.append(load_run(run))
        except ValueError as exc:
            warnings.append(f"skipped {run.path}: {exc}")
            skipped += 1
    if not loaded:
        if where and found.complete and not complete:
            raise PlotError(f"no complete run under {root} matches --where {where}")
        if not complete and not other and not found.damaged:
            raise PlotError(f"no run folders under {root} (looked for <case>/seed=<k>/ folders)")
        detail = f": {warnings[0].removeprefix('skipped ')}" if warnings else ""
        more = f" (and {skipped - 1} more)" if skipped > 1 else ""
        raise PlotError(f"no complete runs under {root}{detail}{more}")
    for data, label in zip(loaded, variant_labels([d.config for d in loaded]), strict=True):
        data.variant = label
    by_key: dict[tuple[str, str], list[RunData]] = {}
    for data in loaded:
        runs = by_key.setdefault((data.case, data.variant), [])
        twin = next((r for r in runs if r.seed == data.seed), None)
        if twin is not None:  # same case, variant and seed: the same deterministic run twice
            warnings.append(f"skipped {data.path}: duplicate of {twin.path}")
            skipped += 1
            continue
        if runs and len(data.generations) != len(runs[0].generations):
            warnings.append(
                f"skipped {data.path}: {len(data.generations)} generations, its group's first "
                f"run {runs[0].path} has {len(runs[0].generations)}"
            )
            skipped += 1
            continue
        runs.append(data)
    keys = sorted(by_key, key=lambda k: _group_sort_key(*k))
    groups = [Group(c, v, sorted(by_key[(c, v)], key=lambda r: r.seed)) for c, v in keys]
    cases = [g.case for g in groups]  # one group per paper case: each case keeps its colour
    by_case = all(c in CASE_ORDER for c in cases) and len(set(cases)) == len(cases)
    colours = [f"C{CASE_ORDER.index(c)}" for c in cases] if by_case else _palette(len(groups))
    for g, colour in zip(groups, colours, strict=True):
        g.colour = colour
    return Results(root, groups, warnings, skipped)


# --------------------------------------------------------------------------- statistics


def bootstrap_ci(
    values: np.ndarray,
    level: float = LEVEL,
    resamples: int = RESAMPLES,
    seed: int = BOOTSTRAP_SEED,
) -> tuple[np.ndarray, np.ndarray]:
    """Percentile bootstrap interval of the mean over axis 0 (the seeds).

    ``values`` has shape (seeds,) or (seeds, generations). The seeds are resampled with
    replacement ``resamples`` times (rows jointly, with ``numpy.random.default_rng(seed)``: the
    indices are ``rng.integers(0, n, size=(resamples, n))``); the interval is the
    ``(1-level)/2`` and ``(1+level)/2`` quantiles (numpy's default linear interpolation) of the
    resampled means. With one seed the interval is that seed's value."""
    values = np.asarray(values, dtype=float)
    n = values.shape[0]
    if n < 2:
        return values.mean(axis=0), values.mean(axis=0)
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, n, size=(resamples, n))
    means = values[idx].mean(axis=1)
    low, high = np.quantile(means, [(1 - level) / 2, (1 + level) / 2], axis=0)
    return low, high


def generation_to_reach(
    curve: np.ndarray, generations: np.ndarray, share: float = REACH, noise: float = 0.0
) -> int | None:
    """The first generation at which ``curve`` has covered ``share`` of its way from its first
    value to its last: the first g with curve(g) - curve(1) >= share * (curve(G) - curve(1)).

    Fitness (eq 13) starts negative and may end near zero, so "90 % of the final level" is taken
    relative to the starting level rather than as a ratio to the final value. A curve that does
    not rise by more than ``noise`` (the seed-to-seed spread of its final value) is flat: there is
    no generation to report (None), as for the hand-designed cases."""
    curve = np.asarray(curve, dtype=float)
    rise = curve[-1] - curve[0]
    if not rise > max(noise, 0.0):
        return None
    reached = np.flatnonzero(curve - curve[0] >= share * rise)
    return int(generations[reached[0]])


def summarise(groups: Sequence[Group]) -> pd.DataFrame:
    """One row per group (case and variant), over its seeds:

    - ``final_mean``: mean over seeds of the final generation's mean trial fitness (eq 13);
      ``final_std`` the sample standard deviation over seeds; ``final_ci_low``/``_high`` its 95 %
      percentile bootstrap interval (:func:`bootstrap_ci`, the band of Fig. 3 at the last
      generation);
    - ``final_best_mean``: mean over seeds of the final generation's best trial (the dotted line);
    - ``last6_mean``: mean over seeds of each seed's mean over its last 6 generations (the ones
      bred without mutation in the paper's setting);
    - ``best_trial`` with ``best_seed``, ``best_generation``: the best single trial of the group;
    - ``gen_to_90``: :func:`generation_to_reach` on the curve of Fig. 3 (mean over seeds); empty
      when the curve rises by no more than ``final_std`` (flat, as the hand cases)."""
    rows = []
    for g in groups:
        gens, mean = g.matrix("fitness_mean")
        _, best = g.matrix("fitness_best")
        final = mean[:, -1]
        low, high = bootstrap_ci(final)
        i, j = np.unravel_index(np.nanargmax(best), best.shape)
        rows.append(
            {
                "case": g.case,
                "variant": g.variant,
                "label": g.label,
                "seeds": len(g.runs),
                "generations": int(gens[-1]),
                "final_mean": float(final.mean()),
                "final_std": float(final.std(ddof=1)) if len(final) > 1 else math.nan,
                "final_ci_low": float(low),
                "final_ci_high": float(high),
                "final_best_mean": float(best[:, -1].mean()),
                "last6_mean": float(mean[:, -min(LAST_K, mean.shape[1]) :].mean(axis=1).mean()),
                "best_trial": float(best[i, j]),
                "best_seed": int(g.seeds[i]),
                "best_generation": int(gens[j]),
                "gen_to_90": generation_to_reach(
                    mean.mean(axis=0), gens, noise=float(final.std(ddof=1)) if len(final) > 1 else 0
                ),
            }
        )
    frame = pd.DataFrame(rows)
    if len(frame):
        frame["gen_to_90"] = frame["gen_to_90"].astype("Int64")  # empty for flat curves
    return frame


def holm(pvalues: Sequence[float]) -> np.ndarray:
    """Holm-Bonferroni adjusted p-values (NaN stays NaN and is not counted)."""
    p = np.asarray(pvalues, dtype=float)
    out = np.full_like(p, np.nan)
    ok = np.flatnonzero(~np.isnan(p))
    m = len(ok)
    order = ok[np.argsort(p[ok], kind="stable")]
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p[i]))
        out[i] = running
    return out


def compare(groups: Sequence[Group]) -> pd.DataFrame:
    """Every pair of groups (a, b), compared on their per-seed final-generation mean fitness.

    - ``U``, ``p_mwu``: two-sided Mann-Whitney U test (``scipy.stats.mannwhitneyu``: exact when
      a group has at most 8 seeds and there are no ties, else the normal approximation with tie
      and continuity corrections), U counted for a; ``p_holm``: Holm-adjusted over all pairs in
      the table;
    - ``a12``: Vargha-Delaney A = U / (n_a n_b), the probability that a seed of a ends higher
      than a seed of b (ties count half); ``rank_biserial`` = 2 A - 1;
    - ``t_welch``, ``p_welch``: Welch's unequal-variance t test, two-sided;
    - ``hedges_g``: (mean_a - mean_b) / pooled sd, times the small-sample correction
      1 - 3 / (4 (n_a + n_b) - 9).
    Seeds are treated as independent samples, although cases share initial draws per seed
    (common random numbers): ignoring that (positive) pairing makes these tests conservative."""
    from scipy import stats

    rows = []
    for ia, a in enumerate(groups):
        for b in groups[ia + 1 :]:
            x, y = a.final(), b.final()
            na, nb = len(x), len(y)
            u, p = stats.mannwhitneyu(x, y, alternative="two-sided")
            with np.errstate(all="ignore"):
                if na > 1 and nb > 1:
                    t, pw = stats.ttest_ind(x, y, equal_var=False)
                else:
                    t, pw = math.nan, math.nan
                pooled = (
                    math.sqrt(((na - 1) * x.var(ddof=1) + (nb - 1) * y.var(ddof=1)) / (na + nb - 2))
                    if na + nb > 2
                    else math.nan
                )
                d = (x.mean() - y.mean()) / pooled if pooled > 0 else math.nan
                g = d * (1 - 3 / (4 * (na + nb) - 9)) if na + nb > 2 else math.nan
            rows.append(
                {
                    "a": a.key,
                    "b": b.key,
                    "n_a": na,
                    "n_b": nb,
                    "mean_a": float(x.mean()),
                    "mean_b": float(y.mean()),
                    "diff": float(x.mean() - y.mean()),
                    "U": float(u),
                    "p_mwu": float(p),
                    "a12": float(u) / (na * nb),
                    "rank_biserial": 2 * float(u) / (na * nb) - 1,
                    "t_welch": float(t),
                    "p_welch": float(pw),
                    "hedges_g": float(g),
                }
            )
    columns = ["a", "b", "n_a", "n_b", "mean_a", "mean_b", "diff", "U", "p_mwu", "p_holm", "a12"]
    columns += ["rank_biserial", "t_welch", "p_welch", "hedges_g"]
    frame = pd.DataFrame(rows, columns=[c for c in columns if c != "p_holm"])
    frame.insert(columns.index("p_holm"), "p_holm", holm(frame["p_mwu"].to_numpy()))
    return frame


# --------------------------------------------------------------------------- figures


def _figure(**kwargs: Any) -> Figure:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    return Figure(**kwargs)


def _mutation_markers(ax: Any, groups: Sequence[Group]) -> None:
    offs = sorted({g.mutation_off_after for g in groups if g.mutation_off_after is not None})
    for off in offs:
        ax.axvline(
            off + 0.5,
            color="0.35",
            linestyle="--",
            linewidth=1,
            gid=f"mutation_off:{off}",
            label=f"mutation off (generations {off + 1}+)",
        )


def fig3(groups: Sequence[Group], band: str = "ci") -> Figure:
    """Fig. 3: per group, the mean over seeds of the generation mean fitness (solid, gid
    ``mean:<key>``), a shaded band (gid ``band:<key>``): ``"ci"`` the 95 % percentile bootstrap
    interval of that mean over seeds, or ``"std"`` +-1 sample standard deviation over seeds; the
    mean over seeds of the best trial (dotted, gid ``best:<key>``); a dashed vertical line between
    the last generation bred with mutation and the first bred without (gid
    ``mutation_off:<g>``)."""
    if band not in ("ci", "std"):
        raise ValueError(f"band must be 'ci' or 'std', not {band!r}")
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    fig = _figure(figsize=(8, 6.2), layout="constrained")
    ax = fig.add_subplot()
    handles: list[Any] = []
    for g in groups:
        gens, mean = g.matrix("fitness_mean")
        _, best = g.matrix("fitness_best")
        centre = mean.mean(axis=0)
        if band == "ci":
            low, high = bootstrap_ci(mean)
        else:
            sd = mean.std(axis=0, ddof=1) if len(mean) > 1 else np.zeros_like(centre)
            low, high = centre - sd, centre + sd
        if len(mean) > 1:
            ax.fill_between(
                gens, low, high, color=g.colour, alpha=0.2, linewidth=0, gid=f"band:{g.key}"
            )
        (line,) = ax.plot(
            gens,
            centre,
            color=g.colour,
            linewidth=2,
            gid=f"mean:{g.key}",
            label=f"{g.label} (n={len(mean)})",
        )
        ax.plot(
            gens,
            best.mean(axis=0),
            color=g.colour,
            linestyle=":",
            linewidth=1.6,
            gid=f"best:{g.key}",
            label="_best",
        )
        handles.append(line)
    _mutation_markers(ax, groups)
    handles += [h for h in ax.get_lines() if (h.get_gid() or "").startswith("mutation_off")]
    what = "95 % bootstrap CI of the mean over seeds" if band == "ci" else "±1 s.d. over seeds"
    handles += [
        Line2D([], [], color="0.3", linestyle=":", linewidth=1.6, label="mean best trial"),
        Patch(color="0.3", alpha=0.2, linewidth=0, label=f"shaded: {what}"),
    ]
    gens_max = max(int(g.runs[0].generations["generation"].iloc[-1]) for g in groups)
    ax.set_xlim(0.5, gens_max + 0.5)
    ax.set_xlabel("generation")
    ax.set_ylabel("fitness: mean team reward per step, last 6 episodes (eq. 13)")
    ax.set_title("Fig. 3: average fitness over generations (mean over seeds)")
    ax.grid(alpha=0.3)
    fig.legend(
        handles=handles,
        loc="outside lower center",
        ncol=_legend_columns(handles),
        fontsize="small",
        frameon=False,
    )
    return fig


def _legend_columns(handles: Sequence[Any]) -> int:
    """Two legend columns while the labels are short enough to fit side by side, else one."""
    return 2 if max(len(str(h.get_label())) for h in handles) <= 48 else 1


def trajectory_arrays(traj: pd.DataFrame) -> dict[str, np.ndarray]:
    """From a trajectory table: ``steps`` (S+1,), ``z`` (robots, S+1), ``tilt`` (S+1,),
    ``controlling`` (robots, S+1) behaviour names."""
    traj = traj.sort_values(["step", "robot"])
    z = traj.pivot(index="robot", columns="step", values="z")
    ctrl = traj.pivot(index="robot", columns="step", values="controlling")
    tilt = traj.groupby("step")["tilt"].first()
    return {
        "steps": z.columns.to_numpy(),
        "z": z.to_numpy(dtype=float),
        "tilt": tilt.to_numpy(dtype=float),
        "controlling": ctrl.to_numpy(dtype=object),
    }


def _abbrev(structure: str) -> str:
    """``"Stop>SlowDown>..."`` as ``"St>SD>..."``."""
    return ">".join(ABBREV.get(n, n) for n in structure.split(">"))


def _abbrev_label(name: str) -> str:
    return f"{name} ({ABBREV[name]})" if name in ABBREV else name


def fig4(
    traj: pd.DataFrame,
    z_goal: float,
    tau0: float,
    title: str = "",
    structures: Sequence[str] | None = None,
) -> Figure:
    """Fig. 4: one episode of a champion. Top: each robot's height z (gid ``z:<robot>``) with the
    goal height (gid ``z_goal``); middle: the tilt in degrees (gid ``tilt``) with tau0 (gid
    ``tau0``); bottom: one strip per robot coloured by its controlling behaviour at each step (an
    image of behaviour codes, ``HAND_ORDER`` index, ``len(HAND_ORDER)`` for none; gid
    ``controlling``). ``structures``: each robot's structure, shown under the strip."""
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    a = trajectory_arrays(traj)
    steps, z, tilt, ctrl = a["steps"], a["z"], a["tilt"], a["controlling"]
    names = [*HAND_ORDER, "none"]
    code = {name: i for i, name in enumerate(names)}
    codes = np.vectorize(lambda s: code.get(str(s), len(HAND_ORDER)), otypes=[int])(ctrl)

    fig = _figure(figsize=(8, 7.5), layout="constrained")
    ax_z, ax_t, ax_c = fig.subplots(3, 1, sharex=True, height_ratios=[3, 2, 1])
    for r in range(z.shape[0]):
        colour, style = ROBOT_STYLES[r % len(ROBOT_STYLES)]
        ax_z.plot(
            steps,
            z[r],
            color=colour,
            linestyle=style,
            linewidth=1.8,
            gid=f"z:{r}",
            label=f"robot {r}",
        )
    ax_z.axhline(
        z_goal,
        color="tab:red",
        linestyle=":",
        linewidth=1.5,
        gid="z_goal",
        label=f"goal height z = {z_goal:g}",
    )
    ax_z.set_ylabel("height z")
    ax_z.legend(loc="lower right", fontsize="small")
    ax_z.grid(alpha=0.3)
    ax_t.plot(steps, tilt, color="0.2", linewidth=1.8, gid="tilt", label="tilt")
    ax_t.axhline(
        tau0, color="tab:red", linestyle=":", linewidth=1.5, gid="tau0", label=f"τ0 = {tau0:g}°"
    )
    ax_t.set_ylabel("tilt τ (degrees)")
    ax_t.legend(loc="upper right", fontsize="small")
    ax_t.grid(alpha=0.3)
    cmap = ListedColormap([BEHAVIOUR_COLOURS[n] for n in names])
    norm = BoundaryNorm(np.arange(len(names) + 1) - 0.5, len(names))
    ax_c.imshow(
        codes,
        aspect="auto",
        interpolation="nearest",
        cmap=cmap,
        norm=norm,
        extent=(steps[0] - 0.5, steps[-1] + 0.5, z.shape[0] - 0.5, -0.5),
        gid="controlling",
    )
    ax_c.set_yticks(range(z.shape[0]), [f"robot {r}" for r in range(z.shape[0])])
    ax_c.set_xlabel("step")
    used = [n for n in names if (codes == code[n]).any()]
    fig.legend(
        handles=[Patch(color=BEHAVIOUR_COLOURS[n], label=_abbrev_label(n)) for n in used],
        loc="outside lower center",
        ncol=len(used),
        fontsize="small",
        frameon=False,
    )
    heading = "controlling behaviour"
    if structures:
        ax_s = ax_c.twinx()
        ax_s.set_gid("structures")
        ax_s.set_ylim(ax_c.get_ylim())
        ax_s.set_yticks(range(len(structures)), [_abbrev(s) for s in structures], fontsize=8)
        heading += " (right: each robot's structure, highest layer first)"
    ax_c.set_title(heading, fontsize="small", loc="left")
    fig.suptitle(title or "Fig. 4: a sample trajectory", fontsize="medium")
    return fig


def structures_figure(groups: Sequence[Group]) -> Figure:
    """One heatmap per learning group: the share of the robots (all robots of all trials of the
    final generation, pooled over seeds) whose final structure has behaviour b (columns, in the
    hand structure's order) in layer l (rows, highest first); each panel's image array is that
    share (gid of the axes: ``structure:<key>``). The last panel is the hand-designed structure
    (gid ``structure:hand``), the identity in this column order."""
    learning = [(g, g.structure_counts()) for g in groups if g.learn]
    learning = [(g, c) for g, c in learning if c is not None]
    panels = len(learning) + 1
    fig = _figure(figsize=(3.3 * panels + 0.8, 4.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, panels, sharey=True))
    hand = np.eye(len(HAND_ORDER))
    image = None
    for ax, (g, counts) in zip(axes, [*learning, (None, hand)], strict=True):
        share = counts / counts.sum(axis=1, keepdims=True)
        image = ax.imshow(share, vmin=0, vmax=1, cmap="Blues")
        for (i, j), value in np.ndenumerate(share):
            ax.text(
                j,
                i,
                f"{100 * value:.0f}",
                ha="center",
                va="center",
                fontsize=8,
                color="white" if value > 0.6 else "black",
            )
        ax.set_xticks(range(len(HAND_ORDER)), HAND_ORDER, rotation=40, ha="right")
        ax.set_yticks(range(len(HAND_ORDER)), [f"layer {k + 1}" for k in range(len(HAND_ORDER))])
        if g is None:
            ax.set_gid("structure:hand")
            ax.set_title("hand-designed structure\n(Table 2)", fontsize="small")
        else:
            ax.set_gid(f"structure:{g.key}")
            top = g.top_structure()
            robots = int(counts[0].sum())
            common = f"most common ({100 * top[1]:.0f} %):\n{top[0]}" if top else ""
            ax.set_title(
                "\n".join(textwrap.wrap(g.label, 44))
                + f"\nn={len(g.runs)} seeds, {robots} robots; {common}",
                fontsize="x-small",
            )
    axes[0].set_ylabel("layer (1 = highest priority)")
    fig.colorbar(
        image,
        ax=list(axes),
        shrink=0.8,
        label="share of robots (%)",
        format=lambda x, _: f"{100 * x:.0f}",
    )
    heading = "Learned structures at the final generation (% of robots)"
    if not learning:
        heading = "No structure-learning runs in these results: the hand-designed structure"
    fig.suptitle(heading, fontsize="medium")
    return fig


def mutation_figure(groups: Sequence[Group]) -> Figure:
    """p_hard and p_soft over generations for the evolving groups: mean over seeds (gid
    ``p_hard:<key>`` / ``p_soft:<key>``) with the 95 % bootstrap band over seeds (gid
    ``band_p_hard:<key>`` ...), and the mutation-off marker. A row g is the rate that bred
    generation g's population (row 1: the initial rates)."""
    evolving = [g for g in groups if g.evolve]
    fig = _figure(figsize=(10, 4.4), layout="constrained")
    axes = fig.subplots(1, 2, sharex=True)
    for ax, column, title in zip(
        axes, ("p_hard", "p_soft"), ("hard (eq. 17)", "soft (eq. 18)"), strict=True
    ):
        for g in evolving:
            gens, values = g.matrix(column)
            if len(values) > 1:
                low, high = bootstrap_ci(values)
                ax.fill_between(
                    gens,
                    low,
                    high,
                    color=g.colour,
                    alpha=0.2,
                    linewidth=0,
                    step="mid",
                    gid=f"band_{column}:{g.key}",
                )
            ax.plot(
                gens,
                values.mean(axis=0),
                color=g.colour,
                linewidth=2,
                drawstyle="steps-mid",
                gid=f"{column}:{g.key}",
                label=f"{g.label} (n={len(values)})",
            )
        _mutation_markers(ax, evolving)
        ax.set_title(f"{column}: {title} mutation rate", fontsize="medium")
        ax.set_xlabel("generation (rate that bred it)")
        ax.set_ylabel(column)
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
    if evolving:
        fig.legend(
            handles=axes[0].get_lines(),
            loc="outside lower center",
            ncol=_legend_columns(axes[0].get_lines()),
            fontsize="small",
            frameon=False,
        )
        fig.suptitle(
            "Mutation rates (mean over seeds; shaded: 95 % bootstrap CI)", fontsize="medium"
        )
    else:
        for ax in axes:
            ax.text(
                0.5,
                0.5,
                "no evolving runs in these results",
                transform=ax.transAxes,
                ha="center",
                va="center",
            )
    return fig


# --------------------------------------------------------------------------- orchestration


def _save(fig: Figure, out: Path, name: str, dpi: int = 150) -> list[Path]:
    import matplotlib

    written = []
    with matplotlib.rc_context({"svg.hashsalt": "coevo", "svg.fonttype": "none"}):
        for ext, meta in (("png", {"Software": None}), ("svg", {"Date": None})):
            path = out / f"{name}.{ext}"
            write_atomic(
                path,
                lambda tmp, ext=ext, meta=meta: fig.savefig(
                    tmp, format=ext, dpi=dpi, metadata=meta, bbox_inches="tight"
                ),
            )
            written.append(path)
    return written


def _write_csv(frame: pd.DataFrame, path: Path) -> Path:
    write_atomic(path, lambda tmp: frame.to_csv(tmp, index=False))
    return path


def _load_trajectory(path: Path) -> pd.DataFrame:
    frame = _read(path / "trajectory.parquet", _TRAJ_COLUMNS)
    if frame.empty:
        raise ValueError("trajectory.parquet has no rows")
    return frame


def _champion_structures(path: Path) -> list[str] | None:
    """Each robot's structure in the champion's replay: the final-generation best trial's
    ``structure_r*`` in trials.parquet (first maximum, as the run picks it)."""
    try:
        trials = pd.read_parquet(
            path / "trials.parquet", columns=["generation", "fitness", *_STRUCT_COLUMNS[1:]]
        )
    except Exception:
        return None
    last = trials[trials["generation"] == trials["generation"].max()].reset_index(drop=True)
    if last.empty:
        return None
    best = last.iloc[int(last["fitness"].to_numpy().argmax())]
    return [str(best[c]) for c in _STRUCT_COLUMNS[1:]]


def _fig4_source(
    results: Results, run: Path | None, warnings: list[str]
) -> tuple[pd.DataFrame, dict, str, Path]:
    """The trajectory, config and title for Fig. 4: ``run`` if given (PlotError if unusable),
    else the best seed (highest final mean fitness) of the first case present in paper order."""
    if run is not None:
        run = Path(run)
        complete = find_runs(run).complete if run.is_dir() else []
        match = [r for r in complete if r.path.resolve() == run.resolve()]
        if not match:
            if not run.is_dir():
                raise PlotError(f"--run {run} does not exist")
            marked = any((run / n).exists() for n in (CONFIG, MANIFEST, FAILED))
            why = _skip_reason(run) if marked else "no config.yaml or manifest.json in it"
            raise PlotError(f"--run {run} is not a complete run folder: {why}")
        try:
            data = load_run(match[0])
            traj = _load_trajectory(run)
        except ValueError as exc:
            raise PlotError(f"--run {run}: {exc}") from None
        label = CASE_LABELS.get(data.case, data.case)
        return traj, data.config, _fig4_title(label, data), run
    candidates: list[tuple[Group, RunData]] = []
    first = results.groups[0].case
    for g in results.groups:
        if g.case == first:
            candidates += [(g, r) for r in g.runs]
    candidates.sort(key=lambda gr: (-gr[1].final_mean, gr[1].seed))
    for g, data in candidates:
        try:
            traj = _load_trajectory(data.path)
        except ValueError as exc:
            warnings.append(f"Fig. 4: {data.path}: {exc}; trying the next best seed")
            continue
        return traj, data.config, _fig4_title(g.label, data), data.path
    raise PlotError(f"Fig. 4: no readable trajectory.parquet among the {first} runs")


def _fig4_title(label: str, data: RunData) -> str:
    g = int(data.generations["generation"].iloc[-1])
    return (
        f"Fig. 4: {label}, seed {data.seed} (final mean fitness {data.final_mean:+.3f})\n"
        f"champion (best trial of generation {g}) replayed for one episode"
    )


def make_figures(
    root: Path,
    out: Path | None = None,
    run: Path | None = None,
    dpi: int = 150,
    where: Sequence[tuple[str, str]] = (),
) -> PlotReport:
    """Read every run below ``root`` and write the four figures (PNG and SVG), ``summary.csv``
    and ``comparisons.csv`` into ``out`` (default ``root/figures``). ``run``: the run folder for
    Fig. 4 (default: the best seed of the first case present, in paper order); ``dpi``: of the
    PNG files. PlotError (one line) for a missing folder, no usable run, an unusable ``run`` or an
    unwritable ``out``."""
    root = Path(root)
    results = load_results(root, where)
    warnings = list(results.warnings)
    traj, traj_config, title, traj_path = _fig4_source(results, run, warnings)
    out = Path(out) if out is not None else root / "figures"
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PlotError(f"--out {out} cannot be created: {exc.strerror or exc}") from None
    if not os.access(out, os.W_OK):
        raise PlotError(f"--out {out} cannot be written")
    groups = results.groups
    sim = traj_config.get("simulator", {}) if isinstance(traj_config, dict) else {}
    structures = _champion_structures(traj_path)
    built = {
        "fig3_fitness": lambda: fig3(groups),
        "fig4_trajectory": lambda: fig4(
            traj, float(sim.get("z_goal", 3.0)), float(sim.get("tau0", 5.0)), title, structures
        ),
        "structures": lambda: structures_figure(groups),
        "mutation_rates": lambda: mutation_figure(groups),
    }
    files: list[Path] = []
    try:
        for name in FIGURES:
            files += _save(built[name](), out, name, dpi)
        summary = summarise(groups)
        comparisons = compare(groups)
        files.append(_write_csv(summary, out / "summary.csv"))
        files.append(_write_csv(comparisons, out / "comparisons.csv"))
    except OSError as exc:
        raise PlotError(f"cannot write into {out}: {exc.strerror or exc}") from None
    return PlotReport(files, summary, comparisons, warnings, results.runs, results.skipped)


# --------------------------------------------------------------------------- terminal


def _num(x: float, fmt: str = "+.3f") -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, fmt)


def _p(x: float) -> str:
    if math.isnan(x):
        return "-"
    return f"{x:.1e}" if x < 1e-3 else f"{x:.3f}"


def print_report(report: PlotReport, console: Console, warn: Console | None = None) -> None:
    """The summary and the pairwise comparisons as rich tables, and what was written, on
    ``console``; the warnings (at most 10 shown) on ``warn`` (default: ``console``)."""
    warn = warn or console
    from rich.markup import escape
    from rich.table import Table

    t = Table(title="Final fitness per case (mean over seeds)", title_justify="left")
    for name, justify in (
        ("case", "left"),
        ("variant", "left"),
        ("seeds", "right"),
        ("final mean [95% CI]", "right"),
        ("last 6 gens", "right"),
        ("best trial", "right"),
        ("gen. to 90%", "right"),
    ):
        t.add_column(name, justify=justify)  # type: ignore[arg-type]
    for r in report.summary.itertuples(index=False):
        t.add_row(
            escape(str(r.case)),
            escape(str(r.variant)) or "-",
            str(r.seeds),
            f"{_num(r.final_mean)} [{_num(r.final_ci_low)}, {_num(r.final_ci_high)}]",
            _num(r.last6_mean),
            f"{_num(r.best_trial)} (seed {r.best_seed}, g{r.best_generation})",
            "-" if pd.isna(r.gen_to_90) else str(r.gen_to_90),
        )
    console.print(t)
    if len(report.comparisons):
        c = Table(
            title="Pairwise: final-generation per-seed means (Mann-Whitney U, two-sided)",
            title_justify="left",
        )
        for name in ("a", "b", "diff a-b", "U", "p", "p Holm", "A12", "p Welch", "Hedges g"):
            c.add_column(name, justify="left" if name in ("a", "b") else "right")
        for r in report.comparisons.itertuples(index=False):
            c.add_row(
                escape(str(r.a)),
                escape(str(r.b)),
                _num(r.diff),
                f"{r.U:g}",
                _p(r.p_mwu),
                _p(r.p_holm),
                _num(r.a12, ".2f"),
                _p(r.p_welch),
                _num(r.hedges_g, "+.2f"),
            )
        console.print(c)
    for line in report.warnings[:10]:
        warn.print(f"[yellow]warning:[/] {escape(line)}", highlight=False, soft_wrap=True)
    if len(report.warnings) > 10:
        warn.print(f"[yellow]warning:[/] ... and {len(report.warnings) - 10} more")
    where = report.files[0].parent if report.files else "?"
    console.print(
        escape(f"{report.runs} runs used, {report.skipped} skipped; {len(report.files)} files in ")
        + escape(str(where)),
        soft_wrap=True,
    )
