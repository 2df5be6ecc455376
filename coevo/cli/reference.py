"""The docs' command reference (docs/reference/commands.md, rendered by ``docs/hooks.py``): for
``coevo`` and each of its commands, what ``coevo COMMAND --help`` prints, read from the click
command that typer builds from [`coevo.cli.commands.app`][]: the help, the usage line, every
argument and option with its help and default, and the epilog (examples, config groups)."""

from __future__ import annotations

import html
import re
import textwrap

import typer

from coevo.cli.commands import app

WIDTH = 100  # the epilog's paragraphs are wrapped at this width (its \b blocks are kept)
_SPECIAL = re.compile(r"([\\`*_\[\]|#])")


def command():
    """The click group of ``coevo`` (``typer.main.get_command``)."""
    return typer.main.get_command(app)


def escape(text: str) -> str:
    """``text`` as Markdown that shows it as typed: Markdown's marks escaped, ``<`` and ``>`` as
    entities (help texts write ``<DIR>-figures``), each run of white space one space."""
    return html.escape(_SPECIAL.sub(r"\\\1", " ".join(text.split())), quote=False)


def _context(cmd, name: str, parent=None):
    """The context ``--help`` formats with, with no arguments parsed and no callback run."""
    return cmd.make_context(name, [], parent=parent, resilient_parsing=True,
                            terminal_width=WIDTH, max_content_width=WIDTH)  # fmt: skip


def _split(help_text: str) -> tuple[str, str]:
    """A help record's text and its bracket (``Results folder.  [default: outputs]``)."""
    m = re.fullmatch(r"(.*?)\s*\[([^\[\]]*(?:\[[^\]]*\][^\[\]]*)*)\]", help_text, re.S)
    return (m[1], m[2]) if m else (help_text, "")


def _params(cmd, ctx, kind: str) -> list[str]:
    """The table of the ``kind`` ("argument" or "option") parameters, as ``--help`` lists them."""
    rows = []
    for param in cmd.get_params(ctx):
        record = param.get_help_record(ctx)
        if record is None or param.param_type_name != kind:
            continue
        names, help_text = record
        text, bracket = _split(help_text)
        names = names.replace("|", "\\|")
        rows.append(f"| `{names}` | {escape(text)} | {escape(bracket)} |")
    if not rows:
        return []
    title = "Arguments" if kind == "argument" else "Options"
    return [f"**{title}:**", "", f"| {kind} | meaning | default, range |", "|---|---|---|",
            *rows, ""]  # fmt: skip


def section(cmd, ctx, path: str) -> list[str]:
    """The Markdown of one command: heading, help, usage, arguments, options, epilog."""
    lines = [f"## {path}", ""]
    paragraphs = (cmd.help or "").split("\n\n")
    lines += [line for p in paragraphs if p.strip() for line in (escape(p.replace("\b", "")), "")]
    usage = cmd.get_usage(ctx).removeprefix("Usage:").strip()
    lines += ["**Usage:**", "", "```text", " ".join(usage.split()), "```", ""]
    lines += _params(cmd, ctx, "argument") + _params(cmd, ctx, "option")
    formatter = ctx.make_formatter()
    cmd.format_epilog(ctx, formatter)
    epilog = textwrap.dedent(formatter.getvalue()).strip("\n")
    if epilog.strip():
        lines += ["```text", epilog, "```", ""]
    return lines


def markdown() -> str:
    """The whole reference: ``coevo`` (its options and a table of its commands), then each
    command in the order ``coevo --help`` lists them."""
    root = command()
    ctx = _context(root, "coevo")
    names = root.list_commands(ctx)
    commands = [(n, root.get_command(ctx, n)) for n in names]
    lines = section(root, ctx, "coevo")
    lines += ["**Commands:**", "", "| command | what it does |", "|---|---|"]
    lines += [f"| [`{n}`](#coevo-{n}) | {escape(c.get_short_help_str(limit=1000))} |"
              for n, c in commands]  # fmt: skip
    lines.append("")
    for name, cmd in commands:
        lines += section(cmd, _context(cmd, name, parent=ctx), f"coevo {name}")
    return "\n".join(lines)
