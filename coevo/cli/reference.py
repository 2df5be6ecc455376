"""The click command that typer builds from [`coevo.cli.commands.app`][], for the docs'
generated command reference (mkdocs-click reads it, so the page is what ``--help`` says)."""

import typer

from coevo.cli.commands import app

command = typer.main.get_command(app)
