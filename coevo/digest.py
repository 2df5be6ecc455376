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


def source_digest(root: Path | str, names: Iterable[str], memo: Path | None = None) -> str:
    """12 hex digits over the ``*.py`` files named (files, or folders: their ``*.py``, not
    recursive) below ``root``, in name order. ``memo``: a JSON file remembering each file's
    normalised tree by the SHA-256 of its bytes (parsing every source costs 0.15 s a process)."""
    root = Path(root)
    known = _load(memo)
    fresh = dict(known)
    digest = hashlib.sha256()
    for name in names:
        path = root / name
        for file in sorted(path.glob("*.py")) if path.is_dir() else [path]:
            if file.is_file():
                data = file.read_bytes()
                key = hashlib.sha256(data).hexdigest()
                if key not in fresh:
                    tree = normalised(data.decode("utf-8")).encode()
                    fresh[key] = hashlib.sha256(tree).hexdigest()
                digest.update(f"{file.relative_to(root).as_posix()}\0".encode())
                digest.update(fresh[key].encode())
                digest.update(b"\0")
    if memo is not None and fresh != known:
        _save(memo, fresh)
    return digest.hexdigest()[:12]


def _load(memo: Path | None) -> dict[str, str]:
    from coevo import _cache

    data = None if memo is None else _cache.read(memo)
    return data if isinstance(data, dict) and len(data) < 10_000 else {}


def _save(memo: Path, data: dict[str, str]) -> None:
    from coevo import _cache

    _cache.write(memo, data)
