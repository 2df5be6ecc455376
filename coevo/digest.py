"""A hash of Python sources that sees only what runs: the normalised syntax tree of each file,
with docstrings removed, so comments, docstrings and formatting never change it."""

from __future__ import annotations

import ast
import hashlib
from collections.abc import Iterable
from pathlib import Path

_SCOPES = (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)


def normalised(text: str) -> str:
    """``ast.dump`` of a module without its docstrings (module, class and function ones)."""
    tree = ast.parse(text)
    for node in ast.walk(tree):
        if isinstance(node, _SCOPES) and node.body and _is_docstring(node.body[0]):
            node.body = node.body[1:] or [ast.Pass()]
    return ast.dump(tree, annotate_fields=False, include_attributes=False)


def _is_docstring(statement: ast.stmt) -> bool:
    return (
        isinstance(statement, ast.Expr)
        and isinstance(statement.value, ast.Constant)
        and isinstance(statement.value.value, str)
    )


def source_digest(root: Path | str, names: Iterable[str]) -> str:
    """12 hex digits over the ``*.py`` files named (files, or folders: their ``*.py``, not
    recursive) below ``root``, in name order."""
    root = Path(root)
    digest = hashlib.sha256()
    for name in names:
        path = root / name
        for file in sorted(path.glob("*.py")) if path.is_dir() else [path]:
            if file.is_file():
                digest.update(f"{file.relative_to(root).as_posix()}\0".encode())
                digest.update(normalised(file.read_text(encoding="utf-8")).encode())
                digest.update(b"\0")
    return digest.hexdigest()[:12]
