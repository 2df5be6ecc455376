"""The code digest: what decides whether a run folder is stale."""

from __future__ import annotations

import shutil
from pathlib import Path

import coevo
from coevo import code_digest
from coevo.digest import source_digest

SOURCE = '''"""Module docstring."""

def f(x):
    """Doc."""
    return x + 1  # a comment


class A:
    """Doc."""

    y = 2
'''


def _tree(tmp_path: Path, text: str) -> Path:
    (tmp_path / "pkg").mkdir(parents=True, exist_ok=True)
    (tmp_path / "pkg" / "m.py").write_text(text)
    return tmp_path


def test_comments_docstrings_and_formatting_do_not_change_the_digest(tmp_path):
    base = source_digest(_tree(tmp_path / "a", SOURCE), ["pkg"])
    reformatted = SOURCE.replace('"""Doc."""', '"""Another doc,\n    on two lines."""')
    reformatted = reformatted.replace("x + 1  # a comment", "(x\n            + 1)")
    reformatted = "# header comment\n" + reformatted.replace("Module docstring.", "Other.")
    assert source_digest(_tree(tmp_path / "b", reformatted), ["pkg"]) == base
    changed = SOURCE.replace("x + 1", "x + 2")
    assert source_digest(_tree(tmp_path / "c", changed), ["pkg"]) != base
    assert source_digest(_tree(tmp_path / "d", SOURCE.replace("y = 2", "y = '2'")), ["pkg"]) != base


def test_a_string_statement_that_is_not_a_docstring_counts(tmp_path):
    base = source_digest(_tree(tmp_path / "a", SOURCE), ["pkg"])
    moved = SOURCE.replace(
        "    return x + 1", '    x = x\n    """not a docstring"""\n    return x + 1'
    )
    assert source_digest(_tree(tmp_path / "b", moved), ["pkg"]) != base


def test_code_digest_ignores_comments_in_the_science_sources(tmp_path, monkeypatch):
    package = Path(coevo.__file__).resolve().parent
    copy = tmp_path / "coevo"
    shutil.copytree(package, copy, ignore=shutil.ignore_patterns("__pycache__", "conf"))
    lifetime = copy / "lifetime.py"
    lifetime.write_text("# a new comment\n" + lifetime.read_text().replace("\n\n", "\n\n\n", 3))
    ours = source_digest(package, coevo._SCIENCE_SOURCES)
    assert ours == code_digest()
    assert source_digest(copy, coevo._SCIENCE_SOURCES) == ours
