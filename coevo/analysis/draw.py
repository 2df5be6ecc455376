"""What the figures share: a matplotlib Figure without pyplot, line styles, the mutation-off
marker, the fitness axis label, legends that sit outside the axes, saving, warnings silenced
([`quiet`][]), and jobs run in forked workers ([`in_parallel`][], [`drawn_in_parallel`][])."""

from __future__ import annotations

import contextlib
import gc
import io
import os
import textwrap
import warnings as _warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from coevo.results import write_atomic

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from coevo.analysis.groups import Group

# Line styles telling apart the variants drawn in one panel ("-" first). Dotted is kept for the
# best trial.
STYLES: tuple[Any, ...] = ("-", "--", "-.", (0, (5, 1.5, 1, 1.5, 1, 1.5)), (0, (8, 2)), (0, (3, 3)))
LEGEND_CHAR_PT = 4.2  # rough width of a character of the legend's "small" font, in points


@contextlib.contextmanager
def quiet() -> Iterator[None]:
    """No numpy, scipy or matplotlib warning reaches the terminal."""
    import logging

    import numpy as np

    log = logging.getLogger("matplotlib")
    level = log.level
    log.setLevel(logging.ERROR)
    try:
        with _warnings.catch_warnings(), np.errstate(all="ignore"):
            _warnings.simplefilter("ignore")
            yield
    finally:
        log.setLevel(level)


def figure(**kwargs: Any) -> Figure:
    """A Figure of its own (no pyplot state), drawn by the Agg backend when saved."""
    from matplotlib.figure import Figure

    kwargs.setdefault("layout", "constrained")
    return Figure(**kwargs)


def style(index: int) -> Any:
    return STYLES[index % len(STYLES)]


def wrap(text: str, width: int = 44) -> str:
    return "\n".join(textwrap.wrap(text, width, break_on_hyphens=False)) or text


def all_runs(groups: Sequence[Group], width: int = 110) -> str:
    """``"\\nall runs: key=value, ..."`` (wrapped) for a figure's title: what the ``groups``
    share that is not at the defaults ([`coevo.analysis.groups.common_changes`][]); or ``""``."""
    from coevo.analysis.groups import common_changes

    common = common_changes(groups)
    return "\n" + wrap("all runs: " + ", ".join(common), width) if common else ""


def fitness_label(groups: Sequence[Group]) -> str:
    """The fitness axis label, with the runs' own ``ga.fitness_episodes``."""
    ks = sorted({g.fitness_episodes for g in groups if g.fitness_episodes is not None})
    if not ks:
        return "fitness (eq. 13)"
    if len(ks) == 1:
        last = "the last episode" if ks[0] == 1 else f"last {ks[0]} episodes"
    else:
        last = f"last K episodes (K = {', '.join(map(str, ks))})"
    return f"fitness: mean team reward per step, {last} (eq. 13)"


def mutation_offs(groups: Sequence[Group]) -> list[int]:
    """The distinct ``ga.mutation_off_after`` of the evolving groups that switch mutation off."""
    return sorted({g.mutation_off_after for g in groups if g.mutation_off_after is not None})


def band(
    ax: Any, group: Group, gens: Any, values: Any, gid: str, sd: bool = False, **kwargs: Any
) -> bool:
    """The 95 % bootstrap band over seeds of ``values`` (seeds, generations), or with ``sd`` the
    mean +-1 s.d.; whether drawn (not for one run)."""
    from coevo.analysis.stats import bootstrap_ci

    if group.n < 2:
        return False
    if sd:
        centre, spread = values.mean(axis=0), values.std(axis=0, ddof=1)
        low, high = centre - spread, centre + spread
    else:
        low, high = bootstrap_ci(values)
    ax.fill_between(gens, low, high, color=group.colour, alpha=0.18, linewidth=0, gid=gid, **kwargs)
    return True


def note(ax: Any, text: str) -> None:
    """``text`` in the middle of an empty panel."""
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center")


def mark_mutation_off(ax: Any, offs: Sequence[int]) -> None:
    """A dashed vertical line between the last generation bred with mutation and the first bred
    without (gid ``mutation_off:<g>``)."""
    for off in offs:
        ax.axvline(off + 0.5, color="0.35", linestyle="--", linewidth=1, gid=f"mutation_off:{off}")


def mutation_handle(offs: Sequence[int]) -> Any:
    from matplotlib.lines import Line2D

    label = f"mutation off after generation {', '.join(map(str, offs))} (ga.mutation_off_after)"
    return Line2D([], [], color="0.35", linestyle="--", linewidth=1, label=label)


def legend_below(fig: Figure, handles: Sequence[Any], title: str | None = None) -> Any:
    """A legend in a row of its own below the axes (never over data or labels), with as many
    columns as fit the figure's width."""
    if not handles:
        return None
    longest = max(len(str(h.get_label())) for h in handles)
    width_pt = fig.get_figwidth() * 72
    ncol = int(max(1, min(len(handles), width_pt // (LEGEND_CHAR_PT * longest + 30))))
    return fig.legend(
        handles=list(handles),
        loc="outside lower center",
        ncol=ncol,
        fontsize="small",
        frameon=False,
        title=title,
        title_fontsize="small",
    )


# savefig's PNG options: no "Software" entry (reproducible bytes), zlib level 3 (60 % of the
# encoding time of the default 6, for files 8 % larger)
PNG = {"metadata": {"Software": None}, "pil_kwargs": {"compress_level": 3}}


def save(fig: Figure, out: Path, name: str, dpi: int = 150) -> list[Path]:
    """``name.png`` and ``name.svg`` in ``out``, each written atomically, reproducible bytes (no
    dates, fixed SVG ids); one layout ([`lay_out`][], at the PNG's ``dpi``) for both: the PNG is
    ``savefig(bbox_inches="tight")``'s to the byte, the SVG within a fraction of a point."""
    import matplotlib

    written = []
    with matplotlib.rc_context({"svg.hashsalt": "coevo", "svg.fonttype": "none"}):
        bbox = lay_out(fig, dpi)
        for ext, options in (("png", PNG), ("svg", {"metadata": {"Date": None}})):
            path = out / f"{name}.{ext}"
            write_atomic(
                path,
                lambda tmp, ext=ext, options=options: fig.savefig(
                    tmp, format=ext, dpi=dpi, bbox_inches=bbox, **options
                ),
            )
            written.append(path)
    return written


def lay_out(fig: Figure, dpi: float) -> Any:
    """Solve the figure's layout (text measured at ``dpi``) and fix it (the engine removed, so
    that saving does not solve it again); returns the bounding box, with savefig's padding,
    that ``bbox_inches="tight"`` would crop to."""
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if not isinstance(fig.canvas, FigureCanvasAgg):  # one renderer (and its text metrics) for
        FigureCanvasAgg(fig)  # the layout and the bounding box, as within one savefig
    own = fig.get_dpi()
    fig.set_dpi(dpi)
    try:
        engine = fig.get_layout_engine()
        if engine is not None:
            engine.execute(fig)
        bbox = fig.get_tightbbox().padded(matplotlib.rcParams["savefig.pad_inches"])
    finally:
        fig.set_dpi(own)
    fig.set_layout_engine(None)
    return bbox


def png_bytes(fig: Figure, dpi: int = 100) -> bytes:
    """The figure as PNG bytes (for the HTML report): ``savefig(bbox_inches="tight")``'s, with
    the layout solved by [`lay_out`][] (one pass fewer)."""
    buffer = io.BytesIO()
    bbox = lay_out(fig, dpi)
    fig.savefig(buffer, format="png", dpi=dpi, bbox_inches=bbox, **PNG)
    return buffer.getvalue()


T = TypeVar("T")
_JOBS: Sequence[Callable[[], Any]] = ()  # what forked workers run (they inherit it)


def cores() -> int:
    """The cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover (not Linux)
        return os.cpu_count() or 1


def in_parallel(
    jobs: Sequence[Callable[[], T]],
    workers: int | None = None,
    meanwhile: Callable[[], Any] | None = None,
) -> list[T]:
    """``[job() for job in jobs]`` in ``workers`` forked processes (default: one per core, at
    most one per job) that inherit the jobs (only results are pickled); here, in order, where
    [`can_fork`][] says no. A job's exception is raised here. ``meanwhile()`` runs here while
    the workers work (after the jobs, without workers)."""
    import multiprocessing

    n = min(len(jobs), cores() if workers is None else max(1, workers))
    if not can_fork(n):  # a pool's worker (a daemon) may not have its own
        done = [job() for job in jobs]
        if meanwhile is not None:
            meanwhile()
        return done
    warm_up()
    global _JOBS
    _JOBS = jobs
    gc.freeze()  # see in_background
    try:
        with multiprocessing.get_context("fork").Pool(n) as pool:
            pending = pool.map_async(_run_job, range(len(jobs)), chunksize=1)
            if meanwhile is not None:
                meanwhile()
            return pending.get()
    finally:
        gc.unfreeze()
        _JOBS = ()


def _run_job(i: int) -> Any:
    return _JOBS[i]()


def can_fork(workers: int | None = None) -> bool:
    """Whether [`in_parallel`][] would fork ``workers`` processes (default: one per core): more
    than one, not in a daemon process (a pool's worker), and where there is fork."""
    import multiprocessing

    n = cores() if workers is None else workers
    daemon = multiprocessing.current_process().daemon
    return n >= 2 and not daemon and "fork" in multiprocessing.get_all_start_methods()


def in_background(fn: Callable[..., T], *args: Any, fork: bool = True) -> Callable[[], T]:
    """``fn(*args)`` (pickled, as its result) started in a forked process; the returned function
    waits and returns the result or raises. Without ``fork``, or where [`can_fork`][] says no,
    it runs here when asked for. Objects stay frozen (``gc.freeze``) until then
    (docs/performance.md)."""
    import multiprocessing

    if not (fork and can_fork()):
        return lambda: fn(*args)
    gc.freeze()
    pool = multiprocessing.get_context("fork").Pool(1)
    pending = pool.apply_async(fn, args)

    def result() -> T:
        try:
            value = pending.get()
        except BaseException:
            pool.terminate()
            raise
        finally:
            gc.unfreeze()
        pool.close()
        pool.join()
        return value

    return result


_WARM = False  # warm_up has run in this process


def warm_up() -> None:
    """Load what matplotlib loads when it first draws text (the font list, the fonts, their
    caches) here, once, rather than in every forked worker."""
    global _WARM
    if _WARM:
        return
    with no_collections():
        fig = figure(figsize=(1, 1))
        ax = fig.add_subplot()
        ax.set_title("warm", fontsize="small")
        ax.set_xlabel("warm $x$")
        lay_out(fig, 72)
        fig.savefig(io.BytesIO(), format="png", dpi=10)
    _WARM = True


@contextlib.contextmanager
def no_collections() -> Iterator[None]:
    """No garbage collection in the block (``gc.disable``), for imports that make many objects
    and no garbage (pandas, matplotlib: docs/performance.md)."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


FigureJob = Callable[[list[str]], Any]  # draws one figure (None: none), appends its warnings


@dataclass
class FigurePlan:
    """The figures to draw ([`figure_jobs`][coevo.analysis.plot.figure_jobs]), with those
    drawn already (by index)."""

    jobs: list[tuple[str, str, FigureJob]]
    ready: dict[int, Any] = field(default_factory=dict)


def drawn_in_parallel(
    warnings: list[str],
    plan: FigurePlan,
    finish: Callable[[str, Any], Any],
    jobs: int | None = None,
    meanwhile: Callable[[], Any] | None = None,
) -> list[tuple[str, str, Any]]:
    """(stem, task, ``finish(stem, figure)``) for every figure of the plan, in its order, drawn
    and finished in ``jobs`` forked processes ([`in_parallel`][], with
    ``meanwhile``); the jobs' warnings are added to ``warnings`` in that order, afterwards."""

    def work(i: int) -> tuple[Any, list[str]]:
        stem, _, job = plan.jobs[i]
        said: list[str] = []
        with quiet():
            fig = plan.ready[i] if i in plan.ready else job(said)
            return (None if fig is None else finish(stem, fig)), said

    done = in_parallel([lambda i=i: work(i) for i in range(len(plan.jobs))], jobs, meanwhile)
    out = []
    for (stem, task, _), (result, said) in zip(plan.jobs, done, strict=True):
        warnings.extend(said)
        if result is not None:
            out.append((stem, task, result))
    return out
