"""The docs show the code that runs: every file of the worked example in docs/adding-a-task.md is
exactly the file in examples/corridor/."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_adding_a_task_shows_the_example_files_exactly():
    doc = (ROOT / "docs" / "adding-a-task.md").read_text()
    # a paragraph starting with the file's path, then the next code block
    pattern = r"^`examples/corridor/([^`]+)`.*?^```(?:python|toml)\n(.*?)^```"
    shown = re.findall(pattern, doc, re.S | re.M)
    assert {name for name, _ in shown} == {
        "pyproject.toml",
        "coevo_corridor/__init__.py",
        "coevo_corridor/kernel.py",
        "coevo_corridor/reference.py",
    }
    for name, code in shown:
        assert code == (ROOT / "examples" / "corridor" / name).read_text(), name
