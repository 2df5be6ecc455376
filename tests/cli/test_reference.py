"""The generated command reference (docs/reference/commands.md) against each command's ``--help``:
every argument and option with its help and default, the help text, the usage line and the
epilog (examples, config groups) of every command are on the page."""

from __future__ import annotations

import html
import re

import pytest
from typer.testing import CliRunner

from coevo.cli import app
from coevo.cli.reference import command, markdown

COMMANDS = ["", "run", "sweep", "plot", "report", "optimum", "tune", "compare", "verify", "tasks",
            "cache", "bench"]  # fmt: skip


def plain(text: str) -> str:
    """Markdown as a reader sees it: escapes and entities undone, code marks dropped."""
    return html.unescape(re.sub(r"\\([\\`*_\[\]|#<>])", r"\1", text)).replace("`", "")


def help_of(name: str) -> str:
    r = CliRunner().invoke(app, [*([name] if name else []), "--help"], terminal_width=80)
    assert r.exit_code == 0, r.output
    return r.output


def entries(help_text: str, title: str) -> list[tuple[str, str]]:
    """The (names, help) entries of the ``title:`` section of a ``--help``."""
    lines = help_text.split(f"\n{title}:\n", 1)[1].split("\n\n", 1)[0].splitlines()
    found: list[list[str]] = []
    for line in lines:
        if re.match(r"  \S", line):
            names, _, rest = line.strip().partition("  ")
            found.append([names, rest])
        else:
            found[-1][1] += " " + line
    return [(names, " ".join(rest.split())) for names, rest in found]


def sections() -> dict[str, str]:
    """The page's sections by command (``""``: coevo itself)."""
    parts = re.split(r"^## coevo ?(\w*)\n", markdown(), flags=re.M)[1:]
    return dict(zip(parts[::2], parts[1::2], strict=True))


def test_the_reference_has_every_command_and_only_them():
    ctx = command().make_context("coevo", [], resilient_parsing=True)
    assert list(sections()) == ["", *command().list_commands(ctx)] == COMMANDS


def words(text: str) -> str:
    """``text`` with each run of white space one space, none after a hyphen (``--help`` may
    break a line there)."""
    return re.sub(r"-\s+", "-", " ".join(text.split()))


@pytest.mark.parametrize("name", COMMANDS)
def test_every_option_of_the_help_is_in_the_reference(name):
    page, text = sections()[name], help_of(name)
    titles = [t for t in ("Arguments", "Options") if f"\n{t}:\n" in text]
    assert "Options" in titles
    for title in titles:  # a row an entry, in the order of --help, with its help and default
        table = page.split(f"**{title}:**\n\n", 1)[1].split("\n\n")[0].splitlines()[2:]
        rows = [plain(row.replace(" | ", "  ")).strip("| ") for row in table]
        listed = entries(text, title)
        assert [r.split("  ")[0] for r in rows] == [names for names, _ in listed], title
        for (_, meaning), row in zip(listed, rows, strict=True):
            cut = meaning.rfind("[") if meaning.endswith("]") else len(meaning)
            text_, default = meaning[:cut], meaning[cut:].strip("[]")  # default: its own cell
            assert words(text_) in words(row) and words(default) in words(row), row
    description = text.split("\n\n", 1)[1].split("\nArguments:\n")[0].split("\nOptions:\n")[0]
    assert words(description) in words(plain(page))
    usage = text.splitlines()[0].removeprefix("Usage:").strip()
    assert f"```text\n{usage}\n```" in page
    assert "{" not in usage and "[[" not in usage
    epilog = text.split("\nOptions:\n", 1)[1].partition("\n\n")[2]
    if name:  # the examples and the config groups, as --help prints them
        assert words(epilog) in words(page), "the epilog"
    else:
        assert epilog.startswith("Commands:")


def test_coevo_lists_every_command_with_its_link():
    page = sections()[""]
    for name in COMMANDS[1:]:
        assert f"| [`{name}`](#coevo-{name}) |" in page


def test_required_and_optional_arguments_read_as_typed():
    assert help_of("plot").startswith("Usage: coevo plot [OPTIONS] [DIR]\n")  # outputs/ if none
    assert help_of("compare").startswith("Usage: coevo compare [OPTIONS] [words]...\n")
    assert help_of("cache").startswith("Usage: coevo cache [OPTIONS] [clear]\n")
    assert help_of("run").startswith("Usage: coevo run [OPTIONS] [overrides]...\n")


def test_the_docs_page_is_rendered_from_the_reference():
    import importlib.util
    from pathlib import Path

    docs = Path(__file__).resolve().parents[2] / "docs"
    spec = importlib.util.spec_from_file_location("hooks", docs / "hooks.py")
    assert spec is not None and spec.loader is not None
    hooks = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(hooks)
    page = hooks.on_page_markdown((docs / "reference" / "commands.md").read_text())
    assert markdown() in page and "<!-- coevo:" not in page
