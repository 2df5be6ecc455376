"""What ``coevo plot`` does: [`analyse`][] a results folder, plan its figures ([`figure_jobs`][],
each a ``matplotlib.figure.Figure`` from loaded data) and [`make_figures`][] (PNG, SVG and the
tables written, stale figures removed). Library warnings are silenced: what the user needs to
know is in the ``warnings`` lines."""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pandas as pd

from coevo import results as R
from coevo.analysis import AnalysisError
from coevo.analysis.cases import case_label
from coevo.analysis.draw import FigureJob, FigurePlan, drawn_in_parallel, quiet
from coevo.analysis.groups import Group, check_by, make_groups, tasks_of
from coevo.analysis.load import Results, load, skip_reason
from coevo.analysis.outdir import FIGURES as FIGURES  # where it was
from coevo.analysis.outdir import earlier_tasks, prepare_out, stale_figures
from coevo.analysis.parquet import final_structure_values, read_parquet, structure_counts
from coevo.analysis.stats import compare, summarise

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure


@dataclass
class Analysis:
    """A results tree read, selected and grouped, with its statistics."""

    root: Path
    results: Results
    groups: list[Group]
    summary: pd.DataFrame
    comparisons: pd.DataFrame
    by: str = "variant"
    where: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    @property
    def tasks(self) -> list[str]:
        return tasks_of(self.groups)

    @property
    def runs(self) -> int:
        return sum(g.n for g in self.groups)

    @property
    def skipped(self) -> int:
        return sum(w.startswith("skipped ") for w in self.warnings)

    def of(self, task: str) -> list[Group]:
        return [g for g in self.groups if g.task == task]


def analyse(root: Path | str, where: Sequence[str] = (), by: str = "variant") -> Analysis:
    """Load, select, group and summarise; AnalysisError (one line) for a folder with no usable
    run, a bad ``--where`` or ``--by``."""
    root = Path(root)
    with quiet():
        results = load(root)
        warnings = list(results.warnings)
        if where:
            results = results.where(*where)
        runs = results.runs.assign(code_digest=results.runs["code_digest"].fillna("unknown"))
        for task, digests in runs.groupby("task", sort=True)["code_digest"]:
            counts = digests.value_counts()  # a task's own sources are in its digest: per task
            if len(counts) > 1:  # runs of several code versions: say so once a task
                parts = ", ".join(f"{n} by {d}" for d, n in counts.items())
                warnings.append(
                    f"{task}: these runs were made by {len(counts)} versions of coevo's code "
                    f"({parts}); pick one with --digest DIGEST"
                )
        groups = make_groups(results, warnings)
        if not groups:
            raise AnalysisError(f"no usable runs under {root}: {warnings[-1] if warnings else ''}")
        check_by(by, groups)
        _attach_structures(groups, warnings)
        _attach_optima(root, groups)
        summary = summarise(groups)
        comparisons = compare(groups)
    return Analysis(root, results, groups, summary, comparisons, by, list(where), warnings)


def analyse_warming(
    root: Path | str, where: Sequence[str] = (), by: str = "variant", jobs: int | None = None
) -> Analysis:
    """[`analyse`][], computed in a forked process while this one imports matplotlib and loads
    its fonts ([`coevo.analysis.draw.warm_up`][]); here with ``jobs=1`` or where
    [`coevo.analysis.draw.in_background`][] does not fork. The same Analysis either way."""
    from coevo.analysis import draw

    fork = jobs != 1 and draw.can_fork(jobs)
    pending = draw.in_background(analyse, root, where, by, fork=fork)
    if fork:
        draw.warm_up()
    return pending()


def _attach_structures(groups: Sequence[Group], warnings: list[str]) -> None:
    """Each learning group's final structures, pooled over its seeds (a run whose trials cannot
    be read is left out of them, with a warning)."""
    for g in groups:
        if not g.learn:
            continue
        columns = []  # every run's robots' structures, counted once for the group
        for path in g.runs["path"]:
            try:
                columns += final_structure_values(Path(path) / "trials.parquet", g.last)
            except ValueError as exc:
                warnings.append(f"structures: left out {path}: {exc}")
        if columns:
            g.structures = structure_counts(columns)


def _attach_optima(root: Path, groups: Sequence[Group]) -> None:
    """Each group's optimum, the ``optimum.json`` below ``root`` of its config (the tree read
    once); coevo.optimum (0.6 s to import) is imported only when the tree holds one."""
    if not _has_optimum(root):
        return
    from coevo.optimum import match_optimum, scan_optima

    optima = scan_optima(root)
    for g in groups:
        g.optimum = match_optimum(optima, g.config)


OPTIMUM_JSON = "optimum.json"  # coevo.optimum.JSON_NAME (a test checks that they agree)


def _has_optimum(root: Path) -> bool:
    """Whether some folder below ``root`` (hidden ones skipped, symbolic links followed, as
    [`coevo.optimum.scan_optima`][] does) holds an ``optimum.json``."""
    return any(OPTIMUM_JSON in names for _, _, names in R.walk_followed(root))


# --------------------------------------------------------------------------- the trajectory


@dataclass
class Champion:
    """A run whose final champion the trajectory figure replays."""

    path: Path
    task: str
    config: dict
    title: str


def check_run(run: Path | str) -> Champion:
    """The ``--run`` folder as a Champion; AnalysisError (one line) unless it is a complete,
    readable run folder."""
    run = Path(run)
    if not run.is_dir():
        raise AnalysisError(f"--run {run} does not exist")
    complete = R.find_runs(run).complete
    if not any(r.path.resolve() == run.resolve() for r in complete):
        marked = any((run / n).exists() for n in (R.CONFIG, R.MANIFEST, R.FAILED))
        why = skip_reason(run) if marked else "no config.yaml or manifest.json in it"
        raise AnalysisError(f"--run {run} is not a complete run folder: {why}")
    try:
        one = load(run)
    except AnalysisError as exc:
        reason = str(exc).split(": ", 2)[-1]
        raise AnalysisError(f"--run {run}: {reason}") from None
    row = one.runs.iloc[0]
    name = case_label(row["case"]) + (f" [{row['variant']}]" if row["variant"] else "")
    return Champion(run, row["task"], one.config(row["config_hash"]), _title(name, row))


def _title(name: str, row: Any) -> str:
    mean = row["final_fitness_mean"]
    fitness = f" (final mean fitness {mean:+.3f})" if mean is not None else ""
    return (
        f"Fig. 4: {name}, seed {row['seed']}{fitness}\n"
        "champion (best trial of the last generation) replayed for one episode"
    )


def _champions(analysis: Analysis, task: str) -> list[Champion]:
    """The runs to try for a task's trajectory figure: the seeds of its first group (the first
    case in the paper's order, its defaults first), best final mean fitness first."""
    first = analysis.of(task)[0]
    final, seeds = first.final(), first.seeds
    order = sorted(range(first.n), key=lambda i: (-final[i], seeds[i]))
    rows = first.runs[["path", "config_hash", "seed"]].to_dict("records")
    out = []
    for i in order:
        row = {**rows[i], "final_fitness_mean": float(final[i])}
        config = analysis.results.config(row["config_hash"])
        out.append(Champion(Path(row["path"]), task, config, _title(first.name, row)))
    return out


def trajectory_figure(
    analysis: Analysis, task: str, run: Champion | None, warnings: list[str]
) -> Figure | None:
    """The task's trajectory figure of ``run`` (if given and of this task) or of the best seed
    that can be drawn (a warning for each that cannot); None for a task without one."""
    from coevo import tasks

    try:
        spec = tasks.get(task).presentation.figure  # "module:function", or None
        if spec is None:
            return None
        module, _, name = spec.partition(":")
        draw = getattr(importlib.import_module(module), name)
    except (tasks.TaskError, ImportError, AttributeError) as exc:
        warnings.append(f"no trajectory figure for task {task}: {exc}")
        return None
    chosen = run is not None and run.task == task
    candidates = [run] if chosen else _champions(analysis, task)
    for champion in candidates:
        try:
            frame = read_parquet(champion.path / "trajectory.parquet").to_pandas()
            champion_data = R.read_json(champion.path / R.CHAMPION) or {}
            structures = champion_data.get("structures")
            return draw(frame, champion.config, structures, champion.title)
        except (ValueError, KeyError, TypeError) as exc:
            if chosen:
                raise AnalysisError(f"--run {champion.path}: {exc}") from None
            warnings.append(f"Fig. 4: {champion.path}: {exc}; trying the next best seed")
    warnings.append(f"Fig. 4: no run of task {task} has a trajectory that can be drawn")
    return None


# --------------------------------------------------------------------------- figures


def figure_jobs(
    analysis: Analysis, run: Champion | None = None
) -> list[tuple[str, str, FigureJob]]:
    """(file stem, task, job) for every figure of every task (a tree of one task gets the paper's
    names, ``fig3_fitness``; several tasks get ``fig3_fitness_<task>``): each job draws its figure
    (None when there is none to draw) and appends its warnings to the list it is given, so that
    jobs can run in other processes."""
    from coevo import tasks
    from coevo.analysis.fig_best import assessed, best_figure
    from coevo.analysis.fig_final import final_figure
    from coevo.analysis.fig_fitness import TITLE, fitness_figure
    from coevo.analysis.fig_mutation import mutation_figure
    from coevo.analysis.fig_structures import structures_figure

    several = len(analysis.tasks) > 1
    out: list[tuple[str, str, FigureJob]] = []
    for task in analysis.tasks:
        groups = analysis.of(task)
        suffix = f"_{task}" if several else ""
        prefix = f"{task}: " if several else ""

        def fig3(_, groups=groups, prefix=prefix):
            return fitness_figure(groups, by=analysis.by, title=prefix + TITLE)

        def final(_, groups=groups, prefix=prefix):
            return final_figure(groups, title=prefix + "Final fitness per group")

        def fig4(warnings, task=task):
            return trajectory_figure(analysis, task, run, warnings)

        out.append(("fig3_fitness" + suffix, task, fig3))
        out.append(("final_fitness" + suffix, task, final))
        out.append(("fig4_trajectory" + suffix, task, fig4))
        try:
            description = tasks.get(task)
        except tasks.TaskError:
            description = None
        if description is not None and any(g.learn for g in groups):

            def structures(warnings, groups=groups, description=description, task=task):
                try:
                    return structures_figure(groups, description)
                except ValueError as exc:  # structures that are not orders of its behaviours
                    warnings.append(f"structures: no figure for task {task}: {exc}")
                    return None

            out.append(("structures" + suffix, task, structures))
        if any(g.breeds for g in groups):
            out.append(("mutation_rates" + suffix, task, lambda _, g=groups: mutation_figure(g)))
        if any(assessed(g) for g in groups):  # runs with ga.assess > 0
            out.append(("best_so_far" + suffix, task, lambda _, g=groups: best_figure(g)))
    return out


def plan_figures(
    root: Path, where: Sequence[str], by: str, run: Path | str | None, jobs: int | None
) -> tuple[Analysis, FigurePlan]:
    """[`analyse_warming`][] and the figure jobs of the analysis; the ``--run`` folder is checked
    ([`check_run`][]) and its trajectory figure drawn here, first, so that their AnalysisError
    comes before anything is written."""
    analysis = analyse_warming(root, where, by, jobs)
    champion = check_run(run) if run is not None else None
    plan = FigurePlan(figure_jobs(analysis, champion))
    if champion is not None:
        for i, (stem, task, job) in enumerate(plan.jobs):
            if stem.startswith("fig4_trajectory") and task == champion.task:
                with quiet():
                    plan.ready[i] = job(analysis.warnings)
    return analysis, plan


@dataclass
class PlotReport:
    """What [`make_figures`][] did: its analysis (tables, runs, warnings), every file written
    into ``out``, and the stale figures of an earlier plot removed."""

    analysis: Analysis
    files: list[Path]
    out: Path
    removed: list[Path] = field(default_factory=list)


def make_figures(
    root: Path | str,
    out: Path | str | None = None,
    where: Sequence[str] = (),
    by: str = "variant",
    run: Path | str | None = None,
    dpi: int = 150,
    jobs: int | None = None,
) -> PlotReport:
    """Write the figures (PNG, SVG), ``summary.csv`` and ``comparisons.csv`` of the runs below
    ``root`` (``coevo plot``'s options; ``jobs``: processes drawing, default one per core) into
    ``out`` (default ``root/figures``). AnalysisError (one line) for bad input or an unwritable
    ``out``; nothing is written then."""
    from coevo.analysis import draw

    root = Path(root)
    analysis, plan = plan_figures(root, where, by, run, jobs)
    out = prepare_out(Path(out) if out is not None else root / "figures")
    before = earlier_tasks(out)
    try:
        saved = drawn_in_parallel(
            analysis.warnings, plan, lambda name, fig: draw.save(fig, out, name, dpi), jobs
        )
        files = [path for _, _, paths in saved for path in paths]
        for name, table in (("summary", analysis.summary), ("comparisons", analysis.comparisons)):
            files.append(out / f"{name}.csv")  # written atomically, without the index
            R.write_atomic(files[-1], lambda tmp, table=table: table.to_csv(tmp, index=False))
        removed = stale_figures(out, files, [*analysis.tasks, *before])
        for path in removed:
            path.unlink(missing_ok=True)
    except OSError as exc:
        raise AnalysisError(f"cannot write into {out}: {exc.strerror or exc}") from None
    return PlotReport(analysis, files, out, removed)
