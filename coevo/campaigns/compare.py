"""``coevo compare``: the held-out comparison (docs/campaigns.md, "Claims"). Every method, as
declared and as tuned, runs on the evaluation seeds; every method is then tested against each
reference of ``against``, paired by seed, on each declared statistic; Holm's correction runs
within a family (task, statistic, setting, reference); the verdict says ``a > b``, ``a < b``,
``level`` (only with the equivalence CI inside the margin) or ``no difference shown``."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from coevo.analysis import claims_stats
from coevo.campaigns import figures
from coevo.campaigns.scores import curves, run_scores
from coevo.campaigns.spec import SETTINGS, CampaignConf, run_overrides
from coevo.campaigns.tune import folder
from coevo.results.durable import write_atomic, write_text

CLAIMS = "claims.csv"
CLAIMS_TEX = "claims.tex"
SCORES = "scores.csv"  # one row a run: task, method, setting, seed and every statistic
CURVES = "curves.csv"  # one row a run and generation, against robot-steps
SUMMARY = "summary.csv"  # per task, setting, method and statistic: mean and IQM with its CI
RUNS = "runs"  # the evaluation's run folders, below the campaign's folder
CLAIM_COLUMNS = [
    "campaign", "task", "statistic", "setting", "family", "method_a", "method_b", "n", "mean_a",
    "mean_b", "estimate", "ci_low", "ci_high", "p", "p_holm", "equivalence_low",
    "equivalence_high", "margin", "equivalent", "mde", "n_ties", "p_improvement", "pi_low",
    "pi_high", "verdict", "seeds",
    "overrides_a", "overrides_b",
]  # fmt: skip


@dataclass(frozen=True)
class Entry:
    """One method on one task in one setting, with every override that runs it."""

    task: str
    method: str
    setting: str  # "default" or "tuned"
    overrides: tuple[str, ...]


def plan(c: CampaignConf, tuned: dict) -> list[Entry]:
    """Every (task, method, setting) of the evaluation. A method with no tuned overrides (no search
    space, or not tuned yet) runs as declared in the ``tuned`` setting too."""
    entries = []
    for task in c.tasks:
        for method in c.methods:
            extra = tuned.get(task, {}).get(method, {}).get("overrides", [])
            for setting in SETTINGS:
                words = run_overrides(c, method, task, extra if setting == "tuned" else ())
                entries.append(Entry(task, method, setting, tuple(words)))
    return entries


def evaluate(
    c: CampaignConf, entries: list[Entry], run: Callable[[list[str]], object]
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Run every entry on the evaluation seeds (``run(overrides)`` returns its
    [`Results`][coevo.analysis.load.Results]); the scores (a row a run) and the curves."""
    scores, lines = [], []
    done: dict[tuple[str, ...], tuple[pd.DataFrame, pd.DataFrame]] = {}
    for e in entries:
        if e.overrides not in done:  # the tuned setting of an untuned method: the same runs
            curve = curves(run([*e.overrides, f"seeds={c.evaluation_seeds}"]))
            done[e.overrides] = (curve, run_scores(curve))
        curve, score = done[e.overrides]
        tag = {"method": e.method, "setting": e.setting, "overrides": " ".join(e.overrides)}
        scores.append(score.assign(**tag))
        lines.append(curve.assign(**tag))
    return pd.concat(scores, ignore_index=True), pd.concat(lines, ignore_index=True)


def claims(c: CampaignConf, scores: pd.DataFrame) -> pd.DataFrame:
    """The claims table: every method against each reference, per task, statistic and setting,
    paired by seed; Holm within each family."""
    rows: list[dict] = []
    for (task, setting), block in scores.groupby(["task", "setting"], sort=False):
        for statistic in c.statistics:
            table = block.pivot_table(index="seed", columns="method", values=statistic)
            over = block.drop_duplicates("method").set_index("method").overrides
            for ref in c.against:
                family = f"{task}/{statistic}/{setting}/vs {ref}"
                start = len(rows)
                for method in c.methods:
                    if method == ref or method not in table or ref not in table:
                        continue
                    pair = table[[method, ref]].dropna()
                    if len(pair) < 2:
                        continue
                    a, b = pair[method].to_numpy(), pair[ref].to_numpy()
                    got = claims_stats.paired_claim(a, b, margin=c.margin, alpha=c.alpha)
                    pi = claims_stats.probability_of_improvement({task: a}, {task: b})
                    got.update(zip(("p_improvement", "pi_low", "pi_high"), pi, strict=True))
                    rows.append({"campaign": c.name, "task": task, "statistic": statistic,
                                 "setting": setting, "family": family, "method_a": method,
                                 "method_b": ref, **got, "margin": c.margin,
                                 "seeds": c.evaluation_seeds, "overrides_a": over[method],
                                 "overrides_b": over[ref]})  # fmt: skip
                adjusted = claims_stats.holm([r["p"] for r in rows[start:]])
                for r, p in zip(rows[start:], adjusted, strict=True):
                    r["p_holm"] = float(p)
                    r["verdict"] = claims_stats.verdict(r["estimate"], r["p_holm"],
                                                        r["equivalent"], c.alpha)  # fmt: skip
    frame = pd.DataFrame(rows)
    return frame.reindex(columns=[k for k in CLAIM_COLUMNS if k in frame or not rows])


def latex(table: pd.DataFrame) -> str:
    """The claims table as a LaTeX tabular (booktabs), numbers to three significant digits."""
    cols = ["task", "statistic", "setting", "method_a", "method_b", "estimate", "ci_low",
            "ci_high", "p_holm", "mde", "verdict"]  # fmt: skip
    view = table[cols].copy()
    for k in ("estimate", "ci_low", "ci_high"):
        view[k] = view[k].map("{:+.3f}".format)
    view["mde"] = view.mde.map("{:.3f}".format)
    view["p_holm"] = view.p_holm.map(lambda v: f"{v:.2g}")
    view["verdict"] = view.verdict.str.replace(">", "$>$").str.replace("<", "$<$")
    for k in ("method_a", "method_b", "statistic", "task", "setting"):
        view[k] = view[k].str.replace("_", r"\_")
    return view.to_latex(index=False, escape=False)


def write(c: CampaignConf, out: Path | str, scores: pd.DataFrame, lines: pd.DataFrame,
          table: pd.DataFrame) -> Path:  # fmt: skip
    """claims.csv, claims.tex, scores.csv and curves.csv into the campaign's folder, atomically."""
    here = folder(out, c)
    here.mkdir(parents=True, exist_ok=True)
    for name, frame in ((SCORES, scores), (CURVES, lines), (CLAIMS, table)):
        write_atomic(here / name, lambda f, frame=frame: frame.to_csv(f, index=False))
    parts = [summary(scores, s).assign(statistic=s) for s in c.statistics]
    means = pd.concat(parts, ignore_index=True)
    write_atomic(here / SUMMARY, lambda f: means.to_csv(f, index=False))
    if len(table):
        write_text(here / CLAIMS_TEX, latex(table))
    figures.draw_all(c, here, scores, lines)
    return here / CLAIMS


def final_frame(scores: pd.DataFrame, statistic: str) -> pd.DataFrame:
    """``task, method, seed, score`` of one statistic (the profiles' input)."""
    frame = scores[["task", "method", "setting", "seed", statistic]]
    return frame.rename(columns={statistic: "score"}).assign(score=lambda f: f.score.astype(float))


def summary(scores: pd.DataFrame, statistic: str) -> pd.DataFrame:
    """Per task, setting and method: seeds, mean and IQM of one statistic, with the IQM's 95 %
    stratified-bootstrap interval."""
    rows = []
    for (task, setting, method), g in scores.groupby(["task", "setting", "method"], sort=False):
        x = g[statistic].to_numpy(dtype=float)
        x = x[np.isfinite(x)]
        if len(x) == 0:
            continue
        est, lo, hi = claims_stats.stratified_bootstrap_ci({task: x}, claims_stats.iqm)
        rows.append({"task": task, "setting": setting, "method": method, "seeds": len(x),
                     "mean": float(x.mean()), "iqm": est, "iqm_low": lo,
                     "iqm_high": hi})  # fmt: skip
    return pd.DataFrame(rows)
