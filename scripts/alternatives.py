"""The "Against the alternatives" table and figure (docs/alternatives.md), from a results tree.

    python scripts/alternatives.py TREE --out docs/figures/alternatives.png [--ceiling TASK=VALUE]

For every task of the tree and every group (case and variant): the final generation's mean trial
fitness (eq 13) and the best-so-far (the best set found so far, re-evaluated on fresh trials:
``ga.assess``), mean over seeds +- the half-width of the 95 % t interval, as a fraction of the
task's ceiling; and two-sided Wilcoxon signed-rank tests paired by seed against two references,
the paper's method (evolve_learn at its defaults) and the best hybrid variant
(``structure.prior=inherited structure.search=exact``), Holm-adjusted over the tests against each
reference within a task. The ceiling is the largest ``best_fitness`` of the ``optimum.json``
files below the tree for the task (every structure's fixed-structure optimum, when they were
made), or ``--ceiling``. Writes the figure, a CSV beside it, and prints the table as Markdown.

Every method spends the same robot-steps a generation (``ga.trials`` trials of
``ga.episodes`` episodes of ``simulator.steps`` steps, for every robot), so the figure's x axis,
robot-steps, is the generation times that budget; the assessment trials are bookkeeping and are
not counted.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

import coevo
from coevo.analysis.stats import holm, wilcoxon
from coevo.results.tree import walk_followed

PAPER = ("evolve_learn", "")
BEST_HYBRID = ("evolve_learn", "structure.prior=inherited,structure.search=exact")


def ceilings(root: Path, given: dict[str, float]) -> dict[str, float]:
    """The largest optimum found below ``root`` for each task (``given`` wins)."""
    out: dict[str, float] = {}
    for folder, _, files in walk_followed(root):
        if "optimum.json" in files:
            o = json.loads((Path(folder) / "optimum.json").read_text())
            task = o["task"]
            out[task] = max(out.get(task, -math.inf), o["best_fitness"])
    return {**out, **given}


def ci(x: np.ndarray) -> tuple[float, float]:
    """Mean and half-width of the 95 % t interval."""
    from scipy import stats

    x = np.asarray(x, dtype=float)
    if x.size < 2:
        return float(x.mean()), math.nan
    return float(x.mean()), float(stats.t.ppf(0.975, x.size - 1) * x.std(ddof=1) / x.size**0.5)


def budget(config: dict) -> int:
    """Robot-steps a generation: trials x episodes x steps x robots."""
    from coevo import tasks

    robots = tasks.get(config["simulator"]["name"]).robots
    ga = config["ga"]
    return ga["trials"] * ga["episodes"] * config["simulator"]["steps"] * robots


def _without_assess(variant: str) -> str:
    """A variant's name without ``ga.assess=N`` (the assessment only watches the search) and
    ``simulator=NAME``."""
    drop = ("ga.assess=", "simulator=")  # the task is a column of its own
    return ",".join(p for p in variant.split(",") if p and not p.startswith(drop))


def per_run(results) -> pd.DataFrame:
    """One row per run: its group, seed, final fitness, final best-so-far and curves."""
    gens = results.generations
    rows = []
    for (task, case, variant, seed), g in gens.groupby(["task", "case", "variant", "seed"]):
        g = g.sort_values("generation")
        best = g["best_so_far"].to_numpy() if "best_so_far" in g else None
        config = results.config(g["config_hash"].iloc[0])
        rows.append({
            "task": task, "case": case, "variant": _without_assess(variant), "seed": seed,
            "final": g["fitness_mean"].iloc[-1],
            "best_so_far": math.nan if best is None else best[-1],
            "curve": g["fitness_mean"].to_numpy(), "best_curve": best,
            "budget": budget(config),
        })  # fmt: skip
    return pd.DataFrame(rows)


def paired(a: pd.Series, b: pd.Series) -> tuple[float, float]:
    """Mean paired difference a - b over the common seeds, and the Wilcoxon p."""
    common = a.index.intersection(b.index)
    d = a[common].to_numpy() - b[common].to_numpy()
    if d.size == 0:
        return math.nan, math.nan
    return float(d.mean()), wilcoxon(d)["p_wilcoxon"] if d.any() else 1.0


def table(runs: pd.DataFrame, ceiling: dict[str, float]) -> pd.DataFrame:
    out = []
    for task, of_task in runs.groupby("task", sort=False):
        groups = {
            k: g.set_index("seed").sort_index() for k, g in of_task.groupby(["case", "variant"])
        }
        top = ceiling.get(task, math.nan)
        rows = []
        for (case, variant), g in groups.items():
            row = {"task": task, "case": case, "variant": variant or "defaults", "seeds": len(g)}
            for col in ("final", "best_so_far"):
                m, h = ci(g[col].to_numpy())
                row[f"{col}_mean"], row[f"{col}_ci"], row[f"{col}_of_ceiling"] = m, h, m / top
            for name, ref in (("paper", PAPER), ("best_hybrid", BEST_HYBRID)):
                if ref in groups and (case, variant) != ref:
                    row[f"vs_{name}"], row[f"p_{name}"] = paired(g["final"], groups[ref]["final"])
                else:
                    row[f"vs_{name}"], row[f"p_{name}"] = math.nan, math.nan
            rows.append(row)
        frame = pd.DataFrame(rows)
        for name in ("paper", "best_hybrid"):
            frame[f"p_{name}_holm"] = holm(frame[f"p_{name}"].to_numpy())
        out.append(frame.sort_values("final_mean", ascending=False))
    return pd.concat(out, ignore_index=True)


def markdown(t: pd.DataFrame) -> str:
    def pm(m, h):
        return f"{m:.3f}" if math.isnan(h) else f"{m:.3f} +- {h:.3f}"

    def vs(d, p):
        return "" if math.isnan(d) else f"{d:+.3f} (p = {p:.1g})"

    lines = [
        "| task | case | variant | seeds | final (% of ceiling) | best-so-far (% of ceiling) "
        "| vs the paper's method | vs the best hybrid |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in t.itertuples():
        best = ""
        if not math.isnan(r.best_so_far_mean):
            share = 100 * r.best_so_far_of_ceiling
            best = f"{pm(r.best_so_far_mean, r.best_so_far_ci)} ({share:.1f} %)"
        lines.append(
            f"| {r.task} | {r.case} | {r.variant} | {r.seeds} | "
            f"{pm(r.final_mean, r.final_ci)} ({100 * r.final_of_ceiling:.1f} %) | {best} | "
            f"{vs(r.vs_paper, r.p_paper_holm)} | {vs(r.vs_best_hybrid, r.p_best_hybrid_holm)} |"
        )
    return "\n".join(lines)


def figure(runs: pd.DataFrame, ceiling: dict[str, float], out: Path) -> None:
    """Per task, a column: the mean trial fitness (top) and the best-so-far (bottom), mean over
    seeds against robot-steps, the ceiling dash-dotted."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = list(dict.fromkeys(runs["task"]))
    keys = sorted({(c, v) for c, v in zip(runs["case"], runs["variant"], strict=True)})
    colours = {k: plt.get_cmap("tab20")(i % 20) for i, k in enumerate(keys)}
    fig, axes = plt.subplots(2, len(tasks), figsize=(6.5 * len(tasks), 8.2), squeeze=False)
    for col, task in enumerate(tasks):
        of_task = runs[runs["task"] == task]
        for (case, variant), g in of_task.groupby(["case", "variant"]):
            label = case if not variant else f"{case} [{variant}]"
            x = np.arange(1, len(g["curve"].iloc[0]) + 1) * g["budget"].iloc[0] / 1e6
            style = "--" if case.startswith("hand") else "-"
            curve = np.mean(np.stack(g["curve"].to_list()), axis=0)
            axes[0, col].plot(x, curve, color=colours[case, variant], ls=style, lw=1.3,
                              label=label)  # fmt: skip
            if g["best_curve"].notna().all():
                best = np.mean(np.stack(g["best_curve"].to_list()), axis=0)
                axes[1, col].plot(x, best, color=colours[case, variant], ls=style, lw=1.3)
        for row, what in enumerate(("mean trial fitness", "best-so-far, re-evaluated")):
            ax = axes[row, col]
            if task in ceiling:
                ax.axhline(ceiling[task], color="black", ls="-.", lw=1.0)
                ax.annotate(f"ceiling {ceiling[task]:.3f}", (0.01, ceiling[task]), fontsize=8,
                            xycoords=("axes fraction", "data"), va="bottom")  # fmt: skip
            ax.set_title(f"{task}: {what}", fontsize=10)
            ax.set_xlabel("robot-steps (millions)")
            ax.set_ylabel("fitness (eq 13)")
            ax.grid(alpha=0.3)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.12, 1, 1))
    fig.savefig(out, dpi=90)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("root", type=Path)
    parser.add_argument("--out", type=Path, required=True, help="the figure (PNG); a CSV beside it")
    parser.add_argument("--ceiling", action="append", default=[], help="TASK=VALUE")
    args = parser.parse_args()
    given = {k: float(v) for k, v in (c.split("=", 1) for c in args.ceiling)}
    results = coevo.load(args.root)
    runs = per_run(results)
    ceiling = ceilings(args.root, given)
    t = table(runs, ceiling)
    t.to_csv(args.out.with_suffix(".csv"), index=False)
    figure(runs, ceiling, args.out)
    print(markdown(t))
    print(f"wrote {args.out} and {args.out.with_suffix('.csv')}")


if __name__ == "__main__":
    main()
