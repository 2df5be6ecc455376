"""The one progress display of the commands: a bar per task (a run's generations, a sweep's runs,
an optimum's stages) with its count, its own fields, the time left and the time spent; nothing
at all when quiet."""

from __future__ import annotations

from typing import Any

from coevo.cli.common import err


class Progress:
    """``with Progress(quiet, fields) as p: task = p.add(name, total, **values); p.update(task,
    advance=1, **values)``; ``fields`` is a format string of the task's values, as rich writes
    them (``"mean {task.fields[mean]:+.3f}"``)."""

    def __init__(self, quiet: bool = False, fields: str = "") -> None:
        self.quiet = quiet
        self.fields = fields
        self._progress: Any = None

    def __enter__(self) -> Progress:
        if not self.quiet:
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )
            from rich.progress import Progress as Rich

            columns = [TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn()]
            if self.fields:
                columns.append(TextColumn(self.fields))
            columns += [TextColumn("eta"), TimeRemainingColumn(), TimeElapsedColumn()]
            self._progress = Rich(*columns, console=err)
            self._progress.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def stop(self) -> None:
        if self._progress is not None:
            self._progress.stop()
            self._progress = None

    def add(self, name: str, total: int, **values: Any) -> int:
        return self._progress.add_task(name, total=total, **values) if self._progress else 0

    def update(self, task: int, **values: Any) -> None:
        if self._progress is not None:
            self._progress.update(task, **values)
