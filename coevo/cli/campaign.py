"""``coevo tune`` and ``coevo compare``: a campaign's equal tuning and its held-out claims
(docs/campaigns.md)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape

from coevo.cli.common import Quiet, Threads, err, fail, out

TUNE_HELP = (
    "Tune every method of a campaign with the same budget: Optuna proposes tuning.trials "
    "configurations of each method's search space (its declared defaults first), each run on the "
    "campaign's tuning seeds, never its evaluation seeds. The study is stored in the results tree, "
    "so running the same command again resumes; the tuned overrides go to tuned.yaml."
)
COMPARE_HELP = (
    "Run every method of a campaign, as declared and as tuned, on its held-out evaluation seeds, "
    "and write claims.csv: each method against each reference, paired by seed, on each declared "
    "statistic, Holm-adjusted within a family, with its verdict (a > b, a < b, level, or no "
    "difference shown). Running it again keeps the complete runs."
)
EPILOG = (
    "\b\nExamples:\n"
    "  coevo tune campaign=alternatives        (then: coevo compare campaign=alternatives)\n"
    "  coevo compare campaign=smoke            (a minute: the protocol end to end)\n"
    "  coevo tune campaign=beyond tuning.trials=4 --storage sqlite:///tuning.db\n"
    "  coevo compare campaign=alternatives tasks=[lifting] --jobs 2"
)
WORDS_HELP = "campaign=NAME, then overrides of the campaign's keys (evaluation_seeds=300-329)"
OUT_HELP = "Results folder: the campaign's folder is OUT/NAME."
STORAGE_HELP = "An Optuna storage URL (sqlite:///x.db, postgresql://...) for several machines."
Words = Annotated[list[str] | None, typer.Argument(help=WORDS_HELP)]
Out = Annotated[Path, typer.Option("--out", "-o", help=OUT_HELP)]
Jobs = Annotated[int, typer.Option("--jobs", "-j", min=0, help="Parallel workers (0: all cores).")]
Backend = Annotated[str, typer.Option("--backend", "-b", help="joblib backend: loky or dask.")]
Scheduler = Annotated[
    str | None, typer.Option("--scheduler", help="Dask scheduler address (with --backend dask).")
]


def _check_backend(backend: str, scheduler: str | None) -> None:
    if backend not in ("loky", "dask"):
        fail(f"--backend {backend} is unknown; choose one of: loky, dask")
    if scheduler and backend != "dask":
        fail("--scheduler needs --backend dask")


def tune(
    words: Words = None,
    out_dir: Out = Path("outputs/campaigns"),
    jobs: Jobs = 0,
    backend: Backend = "loky",
    scheduler: Scheduler = None,
    threads: Threads = 0,
    storage: Annotated[str | None, typer.Option("--storage", help=STORAGE_HELP)] = None,
    quiet: Quiet = False,
) -> None:
    from coevo.campaigns.run import tune_campaign

    _check_backend(backend, scheduler)

    def said(task: str, method: str, number: int, value: float) -> None:
        if not quiet:
            err.print(escape(f"{task} {method} trial {number}: {value:+.4f}"))

    tuned = tune_campaign(words or [], out_dir, jobs=jobs, backend=backend, scheduler=scheduler,
                          threads=threads, storage=storage, on_trial=said)  # fmt: skip
    for task, methods in tuned.items():
        for method, t in methods.items():
            words_, was = " ".join(t["overrides"]), t["default_value"]
            out.print(escape(f"{task} {method}: {t['value']:+.4f} (declared {was:+.4f}, "
                             f"{t['trials']} trials) {words_}"))  # fmt: skip
    if not tuned:
        out.print("no method of this campaign declares a search space: nothing to tune")


def compare(
    words: Words = None,
    out_dir: Out = Path("outputs/campaigns"),
    jobs: Jobs = 0,
    backend: Backend = "loky",
    scheduler: Scheduler = None,
    threads: Threads = 0,
    quiet: Quiet = False,
) -> None:
    from coevo.campaigns.run import compare_campaign

    _check_backend(backend, scheduler)

    def said(overrides: list[str]) -> None:
        if not quiet:
            err.print(escape("done: " + " ".join(overrides)))

    table = compare_campaign(words or [], out_dir, jobs=jobs, backend=backend,
                             scheduler=scheduler, threads=threads, on_sweep=said)  # fmt: skip
    shown = table[table.verdict != "no difference shown"] if len(table) else table
    for r in shown.itertuples():
        out.print(escape(f"{r.task} {r.statistic} ({r.setting}): {r.method_a} vs {r.method_b}: "
                         f"{r.estimate:+.4f} [{r.ci_low:+.4f}, {r.ci_high:+.4f}], Holm p "
                         f"{r.p_holm:.2g}: {r.verdict}"))  # fmt: skip
    rest = len(table) - len(shown)
    where = out_dir / (table.campaign.iloc[0] if len(table) else "") / "claims.csv"
    out.print(escape(f"{len(table)} claims ({rest} with no difference shown): {where}"))
