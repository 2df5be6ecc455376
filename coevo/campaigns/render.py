"""A claims table as text (docs/campaigns.md, "Claims written from data"): the Markdown table and
the sentences that the docs build and ``coevo report`` print, so that no number is typed by hand
and no sentence says more than its row."""

from __future__ import annotations

import pandas as pd

STATISTIC_WORDS = {
    "final_mean": "the final mean fitness",
    "best_so_far": "the final best-so-far",
    "auc": "the area under the mean curve",
}
VERDICT_WORDS = {
    "a > b": "is above",
    "a < b": "is below",
    "level": "is level with",
    "no difference shown": "shows no difference from",
}


def select(table: pd.DataFrame, where: str | None) -> pd.DataFrame:
    """The rows whose columns equal (``key=value``) or differ from (``key!=value``) each term of
    ``where``, terms joined by commas, ``_`` in a value standing for a space (all when None)."""
    if not where:
        return table
    keep = pd.Series(True, index=table.index)
    for term in where.split(","):
        key, _, value = term.partition("=")
        negate = key.endswith("!")
        key = key.rstrip("!")
        if key not in table:
            raise ValueError(f"claims filter '{term}': no column '{key}'")
        value = value.replace("_", " ") if key == "verdict" else value
        same = table[key].astype(str) == value
        keep &= ~same if negate else same
    return table[keep]


def methods(c) -> str:
    """A campaign's methods as a Markdown table: name, what it is, overrides, search space."""
    lines = ["| method | what it is | overrides | tuned keys |", "|---|---|---|---|"]
    for name, m in c.methods.items():
        space = ", ".join(f"`{k}`" for k in m.space) or "(nothing to tune)"
        words = " ".join(m.overrides)
        lines.append(f"| `{name}` | {m.label} | `{words}` | {space} |")
    return "\n".join(lines)


def p_text(p: float) -> str:
    """A p-value to two significant digits (as every page prints it)."""
    return f"{p:.2g}"


def markdown(table: pd.DataFrame) -> str:
    """The claims as a Markdown table: the pair, the estimate of a - b with its 95 % CI, the Holm
    p, the smallest difference the seeds could detect, and the verdict."""
    head = ["task", "statistic", "setting", "a", "b", "a - b [95 % CI]", "Holm p", "detectable",
            "verdict"]  # fmt: skip
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in table.itertuples():
        cells = [r.task, r.statistic, r.setting, f"`{r.method_a}`", f"`{r.method_b}`",
                 f"{r.estimate:+.3f} [{r.ci_low:+.3f}, {r.ci_high:+.3f}]", p_text(r.p_holm),
                 f"{r.mde:.3f}", r.verdict]  # fmt: skip
        lines.append("| " + " | ".join(str(c) for c in cells) + " |")
    return "\n".join(lines)


def sentence(r) -> str:
    """One claim as a sentence that says what its row says and no more."""
    what = STATISTIC_WORDS.get(r.statistic, r.statistic)
    tail = f"{r.estimate:+.3f} [{r.ci_low:+.3f}, {r.ci_high:+.3f}], Holm p = {p_text(r.p_holm)}"
    if r.verdict == "no difference shown":
        tail += f"; a difference of {r.mde:.3f} or more would likely have been detected"
    if r.verdict == "level":
        tail += f"; the 90 % CI is inside +-{r.margin:g}"
    setting = "tuned" if r.setting == "tuned" else "as declared"
    return (f"On {r.task}, {setting}, `{r.method_a}` {VERDICT_WORDS[r.verdict]} `{r.method_b}` on "
            f"{what} ({tail}; {r.n} held-out seeds).")  # fmt: skip


def sentences(table: pd.DataFrame) -> str:
    """Every claim of ``table`` as a Markdown list of sentences."""
    return "\n".join(f"- {sentence(r)}" for r in table.itertuples())


def summary(frame: pd.DataFrame) -> str:
    """``summary.csv`` rows as a Markdown table: a row a method, a column a statistic, each cell
    the mean over seeds and the IQM with its 95 % stratified-bootstrap interval."""
    stats = list(dict.fromkeys(frame.statistic))
    head = ["method", "seeds", *(f"{s}: mean; IQM [95 % CI]" for s in stats)]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for method, g in frame.groupby("method", sort=False):
        cells = [f"`{method}`", str(int(g.seeds.max()))]
        for s in stats:
            r = g[g.statistic == s]
            if r.empty:
                cells.append("")
                continue
            r = r.iloc[0]
            cells.append(f"{r['mean']:.3f}; {r.iqm:.3f} [{r.iqm_low:.3f}, {r.iqm_high:.3f}]")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
