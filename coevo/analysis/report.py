"""``coevo report``: one self-contained HTML page of a results tree, to send to a colleague
(what it holds, and why it links to nothing and escapes everything: docs/report.md)."""

from __future__ import annotations

import base64
import datetime as _dt
import shlex
from collections.abc import Callable, Sequence
from pathlib import Path

from coevo import results as R
from coevo.analysis import AnalysisError
from coevo.analysis.cases import CASE_ORDER, case_colour, case_label, case_short
from coevo.analysis.groups import Group, common_changes, ignored_keys
from coevo.analysis.plot import Analysis, drawn_in_parallel, plan_figures
from coevo.analysis.report_tables import COMPARISONS_SHOWN, SUMMARY_SHOWN, table
from coevo.analysis.terminal import DIFFERENCES, family_lines, legend, matrix
from coevo.config.convert import flatten, format_value, seed_list
from coevo.config.overrides import key_of
from coevo.errors import ResultsError
from coevo.version import __version__

TEMPLATE = "report.html.j2"
CAPTIONS = {
    "fig3_fitness": (
        "Fig. 3. The mean over seeds of each generation's mean trial fitness (eq. 13), {by}. "
        "Shaded: the 95 % bootstrap confidence interval of that mean (none for one run); "
        "dotted: the mean best trial; dashed vertical line: mutation switches off "
        "(ga.mutation_off_after)."
    ),
    "final_fitness": (
        "The final generation's mean fitness of every group: a dot per seed, the mean over seeds "
        "(diamond) and its 95 % bootstrap confidence interval (bar). Groups with the same numbers "
        "seed by seed share a row."
    ),
    "fig4_trajectory": (
        "Fig. 4. One episode of a final champion (the best trial of the last generation), "
        "replayed with its learned structures frozen{drawn}"
    ),
    "structures": (
        "Learned structures: the share of the final generation's robots (all robots of all trials, "
        "pooled over seeds) whose final structure puts each behaviour in each layer, next to the "
        "hand-designed structure."
    ),
    "mutation_rates": (
        "The mutation rates p_hard (eq. 17) and p_soft (eq. 18) over generations, mean over seeds; "
        "the value at generation g is the rate that bred generation g's population."
    ),
    "best_so_far": (
        "Best so far (ga.assess, docs/method.md §9): each generation's best trial's set "
        "re-evaluated on fresh trials (dotted), and the best of those so far valued on trials of "
        "its own (solid), mean over "
        "seeds; with ga.incumbent=best_trial the incumbent is the best trial so far, valued on "
        "fresh trials when it changes (no dotted line); the re-evaluations are not part of the "
        "search."
    ),
}
_BY = {
    "variant": "one panel per variant, the cases in it",
    "case": "one panel per case, its variants in it",
    "none": "all groups in one panel",
}
# --------------------------------------------------------------------------- groups


def differences(g: Group) -> list[tuple[str, str, str]] | None:
    """(key, value, paper default) for every key of the group's config that is not at the
    case's default (seed aside); None when the defaults are unknown (a task not installed)."""
    if g.defaults is None:
        return None
    ours, theirs = flatten(g.config), flatten(g.defaults)
    return [
        (k, format_value(v), format_value(theirs[k]) if k in theirs else "(none)")
        for k, v in ours.items()
        if k != "seed" and (k not in theirs or theirs[k] != v)
    ]


def overrides(g: Group, analysis: Analysis) -> list[str]:
    """The overrides that make the group's config from its case's defaults (the words of the
    manifest when the defaults are unknown), without case, seed and the task."""
    diff = differences(g)
    if diff is not None:
        own = {"case", "simulator.name", "behaviours.kind", "structure.mode"}
        return [f"{k}={v}" for k, v, _ in diff if k not in own]
    manifest = analysis.results.manifest(g.runs["config_hash"].iloc[0])
    words = manifest.get("overrides") or []
    return [w for w in words if key_of(w) not in ("seed", "seeds", "case", "simulator")]


def seeds_spec(seeds: Sequence[int]) -> str:
    """The seeds for ``seeds=``: ``0-29`` when contiguous, else ``0,2,5``."""
    seeds = sorted(seeds)
    if len(seeds) > 1 and seeds == list(range(seeds[0], seeds[-1] + 1)):
        return f"{seeds[0]}-{seeds[-1]}"
    return ",".join(map(str, seeds))


def commands(analysis: Analysis) -> list[str]:
    """Command lines that recreate the groups' runs: groups of a task with the same seeds share one
    ``coevo sweep`` when their overrides agree on every key each uses (a key a case ignores does
    not split them); no ``case=`` for the four cases; a group of one run is a ``coevo run``."""
    merged: list[dict] = []  # task, seeds, words {key: word}, cases, ignored sets
    for g in analysis.groups:
        words = {key_of(w): w for w in overrides(g, analysis)}
        skip, seeds = ignored_keys(g.config), seeds_spec(g.seeds)
        for m in merged:
            if m["task"] != g.task or m["seeds"] != seeds or g.case in m["cases"]:
                continue
            agree = all(m["words"].get(k, w) == w for k, w in words.items())
            ours = all(k in words or k in skip for k in m["words"])
            theirs = all(k in m["words"] or k in s for k in words for s in m["skips"])
            if agree and ours and theirs:
                m["words"].update(words)
                m["cases"].append(g.case)
                m["skips"].append(skip)
                break
        else:
            merged.append(
                {"task": g.task, "seeds": seeds, "words": words, "cases": [g.case], "skips": [skip]}
            )
    lines = []
    for m in merged:
        cases, seeds = m["cases"], m["seeds"]
        words = ["coevo"]
        if len(cases) == 1 and seeds.isdigit():
            words += ["run", f"case={cases[0]}", f"seed={seeds}"]
        else:
            words.append("sweep")
            if sorted(cases) != sorted(CASE_ORDER):
                words.append("case=" + ",".join(cases))
            words.append(f"seeds={seeds}")
        if m["task"] != "lifting":
            words.append(f"simulator={m['task']}")
        words += list(m["words"].values())
        lines.append(" ".join(shlex.quote(w) for w in words))
    return lines


def _counts(values) -> str:
    counts = values.astype(str).value_counts()
    return ", ".join(f"{v} ({n} run{'s' * (n != 1)})" for v, n in counts.items())


def group_info(g: Group, analysis: Analysis) -> dict:
    flat = {k: format_value(v) for k, v in flatten(g.config).items() if k != "seed"}
    return {
        "key": g.key,
        "name": g.name,
        "task": g.task,
        "colour": case_colour(g.case),
        "case": case_label(g.case),
        "label": g.label,
        "runs": g.n,
        "seeds": seed_list(g.seeds),
        "same_as": g.same_as,
        "differences": differences(g),
        "config": sorted(flat.items()),
        "digests": _counts(g.runs["code_digest"]),
        "versions": _counts(g.runs["coevo_version"]),
        "folder": str(Path(g.runs["path"].iloc[0]).parent),
    }


# --------------------------------------------------------------------------- the page


def figure_caption(task: str) -> str:
    """What a task's trajectory figure shows: the first paragraph of its function's docstring
    (``Presentation.figure``; docs/adding-a-task.md), read from the source without importing
    it; ``""`` when there is none."""
    import ast
    import importlib.util

    from coevo import tasks

    try:
        module, _, name = (tasks.get(task).presentation.figure or "").partition(":")
        spec = importlib.util.find_spec(module) if module else None
        tree = ast.parse(Path(spec.origin).read_text()) if spec and spec.origin else ast.parse("")
    except Exception:  # a task not installed, a source that cannot be read
        return ""
    found = [n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef) and n.name == name]
    doc = ast.get_docstring(found[0]) if found else None
    return " ".join((doc or "").split("\n\n")[0].split())


def page(analysis: Analysis) -> Callable[[Sequence[tuple[str, str, bytes]]], str]:
    """Everything of the page but its figures (Jinja2 imported, the template compiled, the
    tables made; what [`write_report`][] does while the figures are drawn), and the function
    that renders it with them ((stem, task, PNG bytes) each; the page's time is taken then)."""
    from importlib.resources import files

    from jinja2 import Environment, StrictUndefined

    env = Environment(
        autoescape=True, undefined=StrictUndefined, trim_blocks=True, lstrip_blocks=True
    )
    template = env.from_string((files("coevo.analysis") / "templates" / TEMPLATE).read_text())
    by = _BY.get(analysis.by, f"one panel per value of {analysis.by}")
    captions = {kind: text.replace("{by}", by) for kind, text in CAPTIONS.items()}
    tasks = [
        {
            "name": task,
            "matrix": matrix(analysis.summary, task, analysis.comparisons),
            "lines": family_lines(analysis.summary, analysis.comparisons, task),
            "legend": legend(analysis.summary, analysis.comparisons, task),
            "common": common_changes(analysis.of(task)),
        }
        for task in analysis.tasks
    ]
    runs = analysis.results.runs
    families = []
    for (task, family, within), rows in analysis.comparisons.groupby(
        ["task", "family", "within"], sort=False
    ):
        named = {g.key: g for g in analysis.of(task)}
        if family == "cases":
            label = next((g.label for g in named.values() if g.variant == within), "")
            title = f"{task}: the cases of {label or 'the runs'}"
            names = {k: case_short(g.case) for k, g in named.items()}
        else:
            title = f"{task}: the variants of {case_label(within)}"
            names = {k: g.label for k, g in named.items()}
        rows = rows.assign(a=[names[k] for k in rows["a"]], b=[names[k] for k in rows["b"]])
        families.append({"title": title, "table": table(rows, COMPARISONS_SHOWN)})
    context = {
        "title": f"coevo results: {analysis.root}",
        "root": str(analysis.root),
        "coevo": {"version": __version__, "digest": _digests(analysis.tasks)},
        "runs": analysis.runs,
        "skipped": analysis.skipped,
        "groups_count": len(analysis.groups),
        "where": analysis.where,
        "by": by,
        "digests": _counts(runs["code_digest"]),
        "versions": _counts(runs["coevo_version"]),
        "differences": DIFFERENCES,
        "summary": table(analysis.summary, SUMMARY_SHOWN),
        "families": families,
        "groups": [group_info(g, analysis) for g in analysis.groups],
        "commands": commands(analysis),
        "claims": campaign_claims(Path(analysis.root)),
    }

    def caption(stem: str, task: str) -> str:
        text = next((c for k, c in captions.items() if stem.startswith(k)), "")
        drawn = figure_caption(task)
        return text.replace("{drawn}", f": {drawn[0].lower()}{drawn[1:]}" if drawn else ".")

    def with_figures(pngs: Sequence[tuple[str, str, bytes]]) -> str:
        images = [
            {
                "id": stem,
                "task": task,
                "caption": caption(stem, task),
                "src": "data:image/png;base64," + base64.b64encode(data).decode("ascii"),
            }
            for stem, task, data in pngs
        ]
        shown = [{**t, "figures": [f for f in images if f["task"] == t["name"]]} for t in tasks]
        generated = _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
        return template.render(
            **context, tasks=shown, generated=generated, warnings=analysis.warnings
        )

    return with_figures


CLAIMS_SHOWN = ["task", "statistic", "setting", "method_a", "method_b", "n", "estimate",
                "ci_low", "ci_high", "p_holm", "mde", "verdict"]  # fmt: skip


def campaign_claims(root: Path) -> list[dict]:
    """The claims tables (``claims.csv`` of ``coevo compare``, docs/campaigns.md) below ``root``
    (hidden folders pruned), each with its rows formatted as the docs print them."""
    import os

    import pandas as pd

    found = []
    for here, dirs, files in os.walk(root):
        dirs[:] = sorted(d for d in dirs if not d.startswith("."))
        if "claims.csv" in files:
            frame = pd.read_csv(Path(here, "claims.csv"))
            if frame.empty:
                continue
            for k in ("estimate", "ci_low", "ci_high"):
                frame[k] = frame[k].map("{:+.3f}".format)
            frame["mde"] = frame.mde.map("{:.3f}".format)
            frame["p_holm"] = frame.p_holm.map("{:.2g}".format)
            rows = frame[CLAIMS_SHOWN].astype(str).values.tolist()
            found.append({"path": str(Path(here, "claims.csv")), "campaign": frame.campaign[0],
                          "columns": CLAIMS_SHOWN, "rows": rows})  # fmt: skip
    return found


def _digests(tasks: list[str]) -> str:
    """The code digest this coevo would give each task's runs (``task digest, ...``)."""
    from coevo.errors import TaskError
    from coevo.identity import code_digest

    parts = []
    for task in tasks:
        try:
            parts.append(f"{task} {code_digest(task)}")
        except TaskError:
            parts.append(f"{task} (not installed)")
    return ", ".join(parts)


def write_report(
    root: Path | str,
    out: Path | str | None = None,
    where: Sequence[str] = (),
    by: str = "variant",
    run: Path | str | None = None,
    dpi: int = 90,
    jobs: int | None = None,
) -> Path:
    """Analyse the runs below ``root`` (see [`coevo.analysis.plot.make_figures`][] for
    ``where``, ``by``, ``run`` and ``jobs``) and write the page to ``out`` (default
    ``root/report.html``), atomically. AnalysisError (one line) for bad input or an unwritable
    ``out``; nothing is written then."""
    root = Path(root)
    analysis, plan = plan_figures(root, where, by, run, jobs)  # before anything is written
    out = Path(out) if out is not None else root / "report.html"
    if out.is_dir():
        raise AnalysisError(f"--out {out} is a folder; give the HTML file to write")
    try:
        R.check_writable(out.parent)
    except ResultsError as exc:
        raise AnalysisError(str(exc)) from None
    from coevo.analysis import draw

    prepared = []  # the page but its figures, made here while the workers draw them
    pngs = drawn_in_parallel(
        analysis.warnings,
        plan,
        lambda _, fig: draw.png_bytes(fig, dpi),
        jobs,
        meanwhile=lambda: prepared.append(page(analysis)),
    )
    html = prepared[0](pngs)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        R.write_text(out, html)
    except OSError as exc:
        raise AnalysisError(f"--out {out} cannot be written: {exc.strerror or exc}") from None
    return out
