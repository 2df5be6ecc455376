"""``coevo tasks``: the tasks coevo can run, their keys, and their conformance check."""

from __future__ import annotations

import math
from typing import Annotated

import typer
from rich.markup import escape

from coevo.cli.common import err, fail, out

HELP = (
    "List the tasks coevo can run: built in, and from installed packages (entry-point group "
    "coevo.tasks; see docs/adding-a-task.md). With NAME, also its simulator.* keys. With "
    "--check, run each task's conformance check: its description and modules, and its kernel "
    "against its plain reference."
)


def command(
    name: Annotated[str | None, typer.Argument(help="Only this task, with its keys.")] = None,
    check: Annotated[bool, typer.Option("--check", help="Run the conformance check.")] = False,
) -> None:
    from rich.table import Table

    from coevo import tasks
    from coevo.errors import TaskError

    names = tasks.names() if name is None else [name]
    table = Table(title="coevo tasks")
    for col in ("task", "robots", "behaviours", "structures", "defined in", "description",
                *(["check"] if check else [])):  # fmt: skip
        table.add_column(col)
    problems: dict[str, list[str]] = {}
    for task_name in names:
        try:
            task = tasks.get(task_name)
        except TaskError as exc:
            if name is not None:
                fail(str(exc))
            table.add_row(task_name, "", "", "", "", "", *(["failed"] * check))
            problems[task_name] = [str(exc)]
            continue
        row = [task.name, str(task.robots), ", ".join(task.behaviours),
               str(math.factorial(task.n)), task.params.__module__, task.description]  # fmt: skip
        if check:
            from coevo.cli.common import note
            from coevo.tasks.check import check_task

            note(
                f"checking {task.name}: its description and modules, then its kernel against its "
                "plain reference in the four cases (the kernel is compiled first if it is not yet)"
            )
            problems[task.name] = check_task(task, announce=note)
            row.append("[red]failed[/]" if problems[task.name] else "[green]ok[/]")
        table.add_row(*row)
    out.print(table)
    if name is not None and name not in problems:
        show_keys(tasks.get(name))
    for task_name, lines in problems.items():
        for line in lines:
            err.print(f"[bold red]{escape(task_name)}:[/] {escape(line)}")
    if any(problems.values()):
        raise typer.Exit(1)


def show_keys(task) -> None:
    """The task's ``simulator.*`` keys: type, default and meaning."""
    from rich.table import Table

    from coevo.config.describe import keys

    table = Table(title=f"simulator={task.name}: its keys")
    for col in ("key", "type", "default", "meaning"):
        table.add_column(col, overflow="fold")
    for k in keys(task.params, "simulator."):
        table.add_row(k.key, k.type, k.default, k.help)
    out.print(table)
