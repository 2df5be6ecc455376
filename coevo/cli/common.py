"""What every command shares: the consoles, the one-line error, the help text of the config
groups and of the result filters, Ctrl-C that always stops a run, and the progress display."""

from __future__ import annotations

import contextlib
import inspect
import re
import signal
import sys
import threading
from collections.abc import Iterator
from typing import Annotated, Any, NoReturn

import typer
from rich.console import Console
from rich.markup import escape

# Piped output (no terminal) gets 120 columns rather than rich's 80, so tables stay readable.
err = Console(
    stderr=True, highlight=False, soft_wrap=True, width=None if sys.stderr.isatty() else 120
)
out = Console(highlight=False, soft_wrap=True, width=None if sys.stdout.isatty() else 120)


def fail(message: str, code: int = 2) -> NoReturn:
    """One line on stderr (``error: ...``) and the exit code."""
    err.print(f"[bold red]error:[/] {escape(message)}")
    raise typer.Exit(code)


def note(message: str) -> None:
    """One line on stderr that says what coevo does about something."""
    err.print(escape(message))


def groups_help() -> str:
    """The config groups and their options, for the commands' help."""
    try:
        from coevo.config.options import groups

        lines = [f"  {g}: {', '.join(opts)}" for g, opts in groups().items()]
    except Exception:  # the help must render even when conf/ or a plug-in is broken
        return ""
    return "\n\n\b\nConfig groups (group=option):\n" + "\n".join(lines)


class Command(typer.core.TyperCommand):
    """A coevo command: its usage line names a required argument as its help does
    (``coevo plot [OPTIONS] DIR``, not typer's ``{DIR}``)."""

    def collect_usage_pieces(self, ctx) -> list[str]:
        pieces = super().collect_usage_pieces(ctx)
        return [re.sub(r"^\{(.+)\}(\.\.\.)?$", r"\1\2", piece) for piece in pieces]


class WithGroups(Command):
    """A command whose help ends with [`groups_help`][]: the groups are found (the task registry,
    the files of ``conf/``) only when that help is shown, not on every start of coevo."""

    def format_epilog(self, ctx, formatter) -> None:
        epilog = inspect.cleandoc((self.epilog or "") + groups_help())
        if epilog:
            formatter.write_paragraph()
            with formatter.indentation():
                formatter.write_text(epilog)


Threads = Annotated[
    int, typer.Option("--threads", "-t", min=0, help="Numba threads (0: all cores).")
]
Quiet = Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")]

WHERE_HELP = (
    "Only runs with KEY=VALUE: a config key (structure.search, ga.p_hard ...), task, case, "
    "variant, seed or code_digest. Repeat to require several."
)
BY_HELP = (
    "Panels of Fig. 3: variant (a panel per variant, the cases in it), case (a panel per case, "
    "its variants in it), none, or a config key (a panel per value)."
)


@contextlib.contextmanager
def interruptible() -> Iterator[list[int]]:
    """Ctrl-C raises KeyboardInterrupt and is remembered (the yielded list), so one that numba's
    compiler swallows still stops the run at the generation's end (the progress callback checks)."""
    hit: list[int] = []

    def handler(signum, frame):
        hit.append(signum)
        raise KeyboardInterrupt

    if threading.current_thread() is not threading.main_thread():
        yield hit
        return

    def unraisable(info) -> None:  # the swallowed interrupt is reported by us, not traced
        if not isinstance(info.exc_value, KeyboardInterrupt):
            hook(info)

    previous, hook = signal.signal(signal.SIGINT, handler), sys.unraisablehook
    sys.unraisablehook = unraisable
    try:
        yield hit
    finally:
        signal.signal(signal.SIGINT, previous)
        sys.unraisablehook = hook


@contextlib.contextmanager
def progress(quiet: bool, fields: str = "") -> Iterator[Any]:
    """The commands' one progress display (rich's ``Progress`` on stderr, none when quiet): a bar a
    task, its count, ``fields`` (rich's format: ``"mean {task.fields[mean]:+.3f}"``) and times."""
    from rich import progress as rich

    columns = [rich.TextColumn("[bold]{task.description}"), rich.BarColumn()]
    columns += [rich.MofNCompleteColumn(), *([rich.TextColumn(fields)] if fields else [])]
    columns += [rich.TextColumn("eta"), rich.TimeRemainingColumn(), rich.TimeElapsedColumn()]
    with rich.Progress(*columns, console=err, disable=quiet) as bar:
        yield bar
