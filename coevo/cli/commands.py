"""The ``coevo`` command line: it parses, reports and exits; every error is one line on stderr and
an exit code ([`coevo.errors`][]; 130: interrupted), click's usage errors too ([`main`][])."""

from __future__ import annotations

import contextlib
import gc
import os
import sys
from typing import Annotated

import typer
from rich.markup import escape

from coevo.cli import bench, cache, campaign, optimum, plot, run, sweep, tasks, verify
from coevo.cli.common import Command, WithGroups, err, fail, out
from coevo.errors import CoevoError
from coevo.version import __version__


class Commands(typer.core.TyperGroup):
    """coevo's commands: a CoevoError from any of them is caught here, once."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except CoevoError as exc:
            fail(str(exc), exc.code)


app = typer.Typer(
    name="coevo",
    cls=Commands,
    help="Hybrid behaviour co-evolution and structure learning (Farahmand et al., IEEE CEC "
    "2006): run the paper's experiments, sweep them, plot them, report them.",
    no_args_is_help=True,
    add_completion=True,
    rich_markup_mode=None,
    context_settings={"help_option_names": ["-h", "--help"]},
)
app.command("run", cls=WithGroups, help=run.HELP, epilog=run.EPILOG)(run.command)
app.command("sweep", cls=WithGroups, help=sweep.HELP, epilog=sweep.EPILOG)(sweep.command)
app.command("plot", cls=Command, help=plot.PLOT_HELP, epilog=plot.PLOT_EPILOG)(plot.plot)
app.command("report", cls=Command, help=plot.REPORT_HELP)(plot.report)
app.command("optimum", cls=Command, help=optimum.HELP, epilog=optimum.EPILOG)(optimum.command)
app.command("tune", cls=Command, help=campaign.TUNE_HELP, epilog=campaign.EPILOG)(campaign.tune)
app.command("compare", cls=Command, help=campaign.COMPARE_HELP, epilog=campaign.EPILOG)(
    campaign.compare
)
app.command("verify", cls=Command, help=verify.HELP)(verify.command)
app.command("tasks", cls=Command, help=tasks.HELP)(tasks.command)
app.command("cache", cls=Command, help=cache.HELP)(cache.command)
app.command("bench", cls=Command, help=bench.HELP)(bench.command)


def _version(value: bool) -> None:
    if value:
        out.print(f"coevo {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Show the version.")
    ] = False,
) -> None:
    pass


def main(args: list[str] | None = None) -> int:
    """Run the command line on ``args`` (default: ``sys.argv``); returns the exit code. numba's
    compiled code goes to coevo's cache folder (``NUMBA_CACHE_DIR``, unless set)."""
    from coevo import cache

    os.environ.setdefault("NUMBA_CACHE_DIR", str(cache.root() / "numba"))
    try:
        code = app(args=args, standalone_mode=False)
    except typer.Exit as exc:
        return exc.exit_code
    except SystemExit as exc:  # typer's completion options leave with sys.exit
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except typer.TyperException as exc:  # click's (vendored by typer) usage and parameter errors
        if type(exc).__name__ == "NoArgsIsHelpError":
            out.print(exc.format_message(), markup=False)
            return 0
        ctx = getattr(exc, "ctx", None)
        hint = f" (see {ctx.command_path} --help)" if ctx is not None else ""
        message = override_hint(exc, sys.argv[1:] if args is None else args)
        err.print(f"[bold red]error:[/] {escape(message or exc.format_message())}{hint}")
        return getattr(exc, "exit_code", 2)
    except (KeyboardInterrupt, typer.Abort):
        err.print("[bold red]interrupted[/]")
        return 130
    except OSError as exc:  # e.g. the output on a full disk: one line, not a traceback
        with contextlib.suppress(OSError, ValueError):
            print(f"error: cannot go on: {exc.strerror or exc}", file=sys.stderr, flush=True)
        return 1
    return code if isinstance(code, int) else 0


def override_hint(exc: Exception, argv: list[str]) -> str | None:
    """``--seeds 0-4``, an override typed as an option: the override to type instead
    (``seeds=0-4``), rather than click's nearest option; None for any other error."""
    name = str(getattr(exc, "option_name", "") or "")
    if type(exc).__name__ != "NoSuchOption" or not name.startswith("--"):
        return None
    from coevo.config.convert import to_dict
    from coevo.config.schema import Config

    key = name[2:]
    if key.split(".")[0] not in {*to_dict(Config()), "seeds"}:
        return None
    value = "VALUE"
    for i, word in enumerate(argv):
        if word == name and i + 1 < len(argv) and not argv[i + 1].startswith("--"):
            value = argv[i + 1]
        elif word.startswith(f"{name}="):
            value = word[len(name) + 1 :]
    return f"{name} is not an option; a config key is set as an override: {key}={value}"


def entry() -> None:
    """The console script (and ``python -m coevo.cli``): [`main`][], then the interpreter's own
    exit, the objects left frozen first (``gc.freeze``: docs/performance.md)."""
    code = main()
    gc.freeze()
    sys.exit(code)


__all__ = ["app", "entry", "main"]
