"""The "Beyond the paper" table and figure (docs/beyond.md), from a results tree.

    coevo sweep seeds=0-29 --out /tmp/beyond --jobs 2            # the paper's four cases
    coevo sweep case=evolve_learn,hand_learn seeds=0-29 structure.prior=inherited \\
        structure.search=stochastic,exact --out /tmp/beyond --jobs 2   # ... and the options
    coevo optimum case=evolve_fixed --out /tmp/beyond/optimum/lifting-fixed   # the yardsticks
    coevo optimum case=evolve_learn --out /tmp/beyond/optimum/lifting-learned
    python scripts/beyond.py /tmp/beyond --out docs/figures/beyond.png

For every case and variant (the keys that differ from the case's defaults): the mean over seeds of
the generation-5 and final generation's mean trial fitness with a 95 % t interval, as a fraction of
the optimum (``coevo.optimum.find_optimum``: of the fixed hand structure, the ceiling, and of the
run's own config), and two-sided Wilcoxon signed-rank tests paired by seed (the cases share their
draws through common random numbers) against the paper's method of the same case and against the
hand-designed structure (evolve_fixed, hand_fixed). Prints a Markdown table, writes it as CSV beside
the figure.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from coevo.config.case_defaults import shared
from coevo.optimum import find_optimum
from coevo.results.layout import variant
from coevo.results.tree import find_runs

LABELS = {
    "": "the paper",
    "ga.credit=lifetime": "lifetime credit (w = 0.5)",
    "ga.credit=lifetime,ga.credit_weight=0.25": "lifetime credit (w = 0.25)",
    "ga.credit=optimistic": "optimistic credit",
    "structure.prior=inherited": "inherited prior",
    "structure.search=exact": "exact search",
    "structure.prior=inherited,structure.search=exact": "inherited prior + exact search",
    "ga.credit=lifetime,structure.prior=inherited,structure.search=exact": (
        "inherited prior + exact search + lifetime credit"
    ),
}
PARTNER = {"evolve_learn": "evolve_fixed", "hand_learn": "hand_fixed"}
CASE_ORDER = ("evolve_learn", "evolve_fixed", "hand_learn", "hand_fixed")


def _rank(var: str) -> int:
    """Rows in the order of LABELS (the paper, single options, combinations), others last."""
    return list(LABELS).index(var) if var in LABELS else len(LABELS)


def _without_task(name: str | None) -> str:
    """A variant's name without its ``simulator=NAME`` part (one tree holds one task)."""
    parts = [p for p in (name or "").split(",") if p and not p.startswith("simulator=")]
    return ",".join(parts)


def load(root: Path) -> pd.DataFrame:
    """One row per run: case, variant, seed, its config and its curve of generation means."""
    runs = find_runs(root).complete
    keys = {(r.config["case"], r.config["simulator"]["name"]) for r in runs}
    defaults = {k: shared(*k) for k in keys}
    rows = []
    for r in runs:
        ref = defaults[(r.config["case"], r.config["simulator"]["name"])]
        g = pd.read_parquet(r.path / "generations.parquet")
        rows.append(
            {
                "case": r.config["case"],
                "variant": _without_task(variant(r.config, ref)),  # "": the paper's method
                "seed": r.config["seed"],
                "config": r.config,
                "curve": g["fitness_mean"].to_numpy(),
            }
        )
    return pd.DataFrame(rows)


def ci(x: np.ndarray) -> tuple[float, float]:
    """Mean and half-width of the 95 % t interval."""
    x = np.asarray(x, dtype=float)
    if x.size < 2:
        return float(x.mean()), math.nan
    return float(x.mean()), float(
        stats.t.ppf(0.975, x.size - 1) * x.std(ddof=1) / math.sqrt(x.size)
    )


def paired(a: pd.Series, b: pd.Series) -> tuple[float, float, int]:
    """Mean paired difference a - b over the common seeds and the Wilcoxon signed-rank p."""
    common = a.index.intersection(b.index)
    d = a[common].to_numpy() - b[common].to_numpy()
    if d.size == 0:
        return math.nan, math.nan, 0
    if not d.any():
        return 0.0, 1.0, d.size
    return float(d.mean()), float(stats.wilcoxon(d).pvalue), d.size


def fixed_twin(config: dict) -> dict:
    """The same config with the structure fixed (its ``structure.order``, the hand one)."""
    return {**config, "structure": {**config["structure"], "mode": "fixed"}}


def table(runs: pd.DataFrame, root: Path) -> pd.DataFrame:
    runs = runs.assign(
        g5=runs["curve"].map(lambda c: c[4]), final=runs["curve"].map(lambda c: c[-1])
    )
    by = {key: grp.set_index("seed").sort_index() for key, grp in runs.groupby(["case", "variant"])}
    out = []
    for (case, var), grp in sorted(
        by.items(), key=lambda kv: (CASE_ORDER.index(kv[0][0]), _rank(kv[0][1]), kv[0][1])
    ):
        own = find_optimum(root, grp["config"].iloc[0])
        own_value = own["best_fitness"] if own else math.nan
        ceiling = find_optimum(root, fixed_twin(grp["config"].iloc[0]))
        top = ceiling["best_fitness"] if ceiling else math.nan
        row = {"case": case, "variant": var, "label": LABELS.get(var, var), "seeds": len(grp)}
        for col in ("g5", "final"):
            m, h = ci(grp[col])
            row[f"{col}_mean"], row[f"{col}_ci"] = m, h
            row[f"{col}_of_optimum"] = m / top
            row[f"{col}_of_own_optimum"] = m / own_value
            paper = by.get((case, ""))
            if var and paper is not None:
                row[f"{col}_vs_paper"], row[f"{col}_p_paper"], _ = paired(grp[col], paper[col])
            partner = by.get((PARTNER.get(case), ""))
            if partner is not None:
                row[f"{col}_vs_hand"], row[f"{col}_p_hand"], _ = paired(grp[col], partner[col])
        row["optimum"], row["own_optimum"] = top, own_value
        out.append(row)
    return pd.DataFrame(out)


def markdown(t: pd.DataFrame) -> str:
    def cell(r, col):
        text = (
            f"{r[f'{col}_mean']:.3f} +- {r[f'{col}_ci']:.3f} ({100 * r[f'{col}_of_optimum']:.1f} %"
        )
        if col == "final" and r["own_optimum"] != r["optimum"]:
            text += f"; of own {100 * r['final_of_own_optimum']:.1f} %"
        return text + ")"

    def test(r, col, which):
        d, p = r.get(f"{col}_vs_{which}"), r.get(f"{col}_p_{which}")
        if d is None or (isinstance(d, float) and math.isnan(d)):
            return ""
        return f"{d:+.3f} (p = {p:.1g})"

    lines = [
        "| case | variant | gen 5 (% of optimum) | final (% of optimum) | final vs the paper | "
        "gen 5 vs hand structure | final vs hand structure |",
        "|---|---|---|---|---|---|---|",
    ]
    for _, r in t.iterrows():
        lines.append(
            f"| {r['case']} | {r['label']} | {cell(r, 'g5')} | {cell(r, 'final')} | "
            f"{test(r, 'final', 'paper')} | {test(r, 'g5', 'hand')} | {test(r, 'final', 'hand')} |"
        )
    return "\n".join(lines)


def figure(runs: pd.DataFrame, t: pd.DataFrame, out: Path, dpi: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(
        1, 2, figsize=(13, 5.2), gridspec_kw={"width_ratios": [1.15, 1]}
    )
    shown = [
        ("evolve_learn", "", "#1f77b4", "--"),
        ("evolve_fixed", "", "#ff7f0e", "--"),
        ("hand_learn", "", "#2ca02c", "--"),
        ("hand_fixed", "", "#d62728", "--"),
        ("evolve_learn", "structure.prior=inherited,structure.search=exact", "#1f77b4", "-"),
        ("hand_learn", "structure.prior=inherited,structure.search=exact", "#2ca02c", "-"),
    ]
    for case, var, colour, style in shown:
        grp = runs[(runs["case"] == case) & (runs["variant"] == var)]
        if grp.empty:
            continue
        curves = np.stack(grp["curve"].to_numpy())
        g = np.arange(1, curves.shape[1] + 1)
        m = curves.mean(axis=0)
        h = (
            stats.t.ppf(0.975, len(curves) - 1)
            * curves.std(axis=0, ddof=1)
            / math.sqrt(len(curves))
        )
        label = f"{case}: {LABELS.get(var, var)} ({len(curves)} seeds)"
        width, z = (2, 2) if style == "-" else (1.2, 3)  # the paper's dashed lines on top
        left.plot(g, m, style, color=colour, lw=width, label=label, zorder=z)
        left.fill_between(g, m - h, m + h, color=colour, alpha=0.15, lw=0)
    top, own = t["optimum"].iloc[0], t.loc[t["case"] == "evolve_learn", "own_optimum"]
    left.axhline(top, color="k", lw=1, ls=":", label=f"optimum, hand structure fixed ({top:.3f})")
    if len(own) and not math.isnan(own.iloc[0]):
        label = f"optimum, structure learned from V = 0 ({own.iloc[0]:.3f})"
        left.axhline(own.iloc[0], color="grey", lw=1, ls="-.", label=label)
    left.axvline(34.5, color="grey", lw=0.6, ls="--")
    left.set(xlabel="generation", ylabel="mean trial fitness (eq 13)", ylim=(-0.3, 1.2),
             title="Mean fitness over seeds (95 % t band)")  # fmt: skip
    left.legend(fontsize=7.5, loc="lower right")
    rows = t[t["case"].isin(["evolve_learn", "hand_learn", "evolve_fixed"])].reset_index(drop=True)
    y = np.arange(len(rows))[::-1]
    for col, colour, dy in (("g5", "#9467bd", 0.18), ("final", "#111111", -0.18)):
        x = 100 * rows[f"{col}_of_optimum"]
        err = 100 * rows[f"{col}_ci"] / rows["optimum"]
        right.errorbar(x, y + dy, xerr=err, fmt="o", color=colour, ms=4, capsize=2,
                       label="generation 5" if col == "g5" else "generation 40")  # fmt: skip
    right.set_yticks(y, [f"{r.case}: {r.label}" for r in rows.itertuples()], fontsize=7.5)
    for case in ("evolve_fixed", "hand_fixed"):
        ref = t[(t["case"] == case) & (t["variant"] == "")]
        if len(ref):
            right.axvline(100 * ref["final_of_optimum"].iloc[0], color="#d62728" if case ==
                          "hand_fixed" else "#ff7f0e", lw=0.8, ls="--",
                          label=f"{case}, the paper, final")  # fmt: skip
    right.axvline(97, color="k", lw=0.6, ls=":", label="97 % of the optimum")
    right.set(xlabel="% of the optimum (hand structure fixed)", title="Generation 5 and final")
    right.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=dpi)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("root", type=Path, help="results tree with the runs and optimum folders")
    parser.add_argument("--out", type=Path, default=Path("docs/figures/beyond.png"))
    parser.add_argument("--dpi", type=int, default=80)
    parser.add_argument("--optima", type=Path, help="where the optimum.json files are [root]")
    args = parser.parse_args()
    runs = load(args.root)
    t = table(runs, args.optima or args.root)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    t.to_csv(args.out.with_suffix(".csv"), index=False, float_format="%.6g")
    print(markdown(t))
    figure(runs, t, args.out, args.dpi)
    print(f"wrote {args.out} and {args.out.with_suffix('.csv')}")


if __name__ == "__main__":
    main()
