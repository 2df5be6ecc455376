"""What makes a run stale, and what every cache is keyed on, the one place that decides it:
[`code_digest`][] (in every manifest), [`installation_digest`][] (compositions, sweep expansions)
and [`kernel_digest`][] (a compiled kernel); what each covers: docs/reproducibility.md."""

from __future__ import annotations

import ast
import hashlib
import importlib.util
import sys
from collections.abc import Iterable
from functools import cache
from pathlib import Path

from coevo import cache as cache_files
from coevo.version import __version__

SCIENCE = "coevo.experiment"  # a run's numbers come from this module and what it imports
PACKAGE = Path(__file__).resolve().parent  # the installed coevo package
_SCOPES = (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)
_RULES = b"2"  # the version of what a memo entry holds (part of its key)


def normalised(text: str) -> str:
    """``ast.dump`` of a module without its docstrings (module, class and function ones)."""
    tree = ast.parse(text)
    for node in ast.walk(tree):
        if isinstance(node, _SCOPES) and ast.get_docstring(node, clean=False) is not None:
            node.body = node.body[1:] or [ast.Pass()]
    return ast.dump(tree, annotate_fields=False, include_attributes=False)


def imports(text: str, module: str, functions: bool = True) -> set[str]:
    """The modules a module's source imports (absolute names; ``from a import b`` gives ``a`` and
    ``a.b``); with ``functions`` False only the module-level ones (what a package's ``__init__``
    runs when any submodule is imported)."""
    out: set[str] = set()
    package = module.rpartition(".")[0]
    tree = ast.parse(text)
    nodes = ast.walk(tree) if functions else _module_level(tree)
    for node in nodes:
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".") if package else []
                parts = parts[: len(parts) - node.level + 1] if node.level > 1 else parts
                base = ".".join([*parts, *([base] if base else [])])
            out.add(base)
            out.update(f"{base}.{alias.name}" for alias in node.names)
    return out


def _module_level(tree: ast.Module):
    """The statements of a module outside its functions (classes and blocks included)."""
    todo = list(tree.body)
    while todo:
        node = todo.pop()
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
            continue
        yield node
        todo.extend(ast.iter_child_nodes(node))  # type: ignore[arg-type]


def module_file(name: str) -> Path | None:
    """The source file of a coevo module (``coevo.a.b``), without importing it."""
    base = PACKAGE.joinpath(*name.split(".")[1:])
    return next((f for f in (base.with_suffix(".py"), base / "__init__.py") if f.is_file()), None)


class _Memo:
    """The normalised tree and imports of each source, remembered by the SHA-256 of its bytes
    (parsing every source costs a tenth of a second a process)."""

    def __init__(self) -> None:
        self.path = cache_files.root() / "digests.json"
        data = cache_files.read(self.path)
        self.known = data if isinstance(data, dict) and len(data) < 20_000 else {}
        self.fresh = dict(self.known)

    def entry(self, path: Path, module: str) -> dict:
        return self.of_bytes(path.read_bytes(), module, functions=path.name != "__init__.py")

    def of_bytes(self, data: bytes, module: str, functions: bool = True) -> dict:
        """The entry of a source given as bytes (a generated kernel's text)."""
        key = hashlib.sha256(data + module.encode() + _RULES).hexdigest()
        if key not in self.fresh:
            text = data.decode("utf-8")
            tree = hashlib.sha256(normalised(text).encode()).hexdigest()
            self.fresh[key] = {"tree": tree, "imports": sorted(imports(text, module, functions))}
        return self.fresh[key]

    def save(self) -> None:
        if self.fresh != self.known:
            cache_files.write(self.path, self.fresh)
            self.known = dict(self.fresh)


def _module_name(path: Path) -> str:
    if PACKAGE not in path.parents:
        return path.stem
    parts = path.relative_to(PACKAGE).with_suffix("").parts
    parts = parts[:-1] if parts[-1] == "__init__" else parts
    return ".".join(("coevo", *parts))


def science_files(roots=(SCIENCE,), memo: _Memo | None = None) -> list[Path]:
    """The modules ``roots`` and every coevo module they import, directly or not (with the
    packages' ``__init__`` files, which every import of a submodule runs)."""
    memo = memo or _Memo()
    seen: dict[str, Path] = {}
    todo = list(roots)
    while todo:
        name = todo.pop()
        path = module_file(name) if name.split(".")[0] == "coevo" else _spec_file(name)
        if path is None or name in seen:
            continue
        seen[name] = path
        parents = [".".join(name.split(".")[:i]) for i in range(1, name.count(".") + 1)]
        found = memo.entry(path, name)["imports"]
        todo.extend([*parents, *(m for m in found if m.split(".")[0] == "coevo")])
    memo.save()
    return sorted(set(seen.values()))


def _spec_file(name: str) -> Path | None:
    try:
        found = importlib.util.find_spec(name)
    except (ImportError, ValueError):
        return None
    return Path(found.origin).resolve() if found is not None and found.origin else None


def task_modules(task) -> list[str]:
    """The modules of a task: its description (where its parameters are defined), its kernel and
    its reference module."""
    names = [task.params.__module__, task.kernel, task.reference]
    return list(dict.fromkeys(n for n in names if n))


def task_files(task) -> list[Path]:
    """Every source of the packages holding a task's modules (the folder of each, not below)."""
    folders = {path.parent for path in map(_spec_file, task_modules(task)) if path is not None}
    return sorted({file for folder in folders for file in folder.glob("*.py")})


def _label(path: Path) -> str:
    """A file's name in a digest: relative to coevo, or package/file for a plug-in's."""
    try:
        return path.relative_to(PACKAGE).as_posix()
    except ValueError:
        return f"{path.parent.name}/{path.name}"


@cache
def code_digest(task_name: str) -> str:
    """12 hex digits: the normalised syntax trees of the science sources and of the task's own
    package (docs/reproducibility.md)."""
    from coevo import tasks

    task = tasks.get(task_name)
    memo = _Memo()
    files = science_files((SCIENCE, *task_modules(task)), memo)
    templates = {t for folder in {f.parent for f in files} for t in folder.glob("*.tmpl.py")}
    files = [*files, *templates, *task_files(task)]
    digest = hashlib.sha256()
    for path in sorted(set(files), key=_label):
        entry = memo.entry(path, _module_name(path))
        digest.update(f"{_label(path)}\0{entry['tree']}\0".encode())
    memo.save()
    return digest.hexdigest()[:12]


def _bytes_digest(files: Iterable[Path], digest):
    for path in sorted(files):
        digest.update(str(path).encode() + b"\0")
        try:
            digest.update(path.read_bytes())
        except OSError:
            digest.update(b"(unreadable)")
    return digest


@cache
def installation_digest() -> str:
    """32 hex digits over the installed coevo package and every loadable task package (bytes),
    coevo's version and the versions of Python, Hydra and OmegaConf."""
    from importlib.metadata import PackageNotFoundError, version

    from coevo import tasks
    from coevo.config.options import conf_dir

    digest = hashlib.sha256(f"{__version__}\0{sys.version}\0".encode())
    for dist in ("hydra-core", "omegaconf"):
        try:
            digest.update(f"{dist}={version(dist)}\0".encode())
        except PackageNotFoundError:
            digest.update(f"{dist}=none\0".encode())
    files = {*PACKAGE.rglob("*.py"), *conf_dir().rglob("*.yaml")}
    for folder in tasks.source_folders():
        files.update(folder.glob("*.py"))
    return _bytes_digest(files, digest).hexdigest()[:32]


def kernel_files(task, text: str) -> list[Path]:
    """The files a task's generated kernel (source ``text``) compiles: the coevo modules the text
    imports, the task's kernel module and what it imports, and the task's own package."""
    memo = _Memo()  # the text's imports are remembered too: parsing it is most of this
    found = memo.of_bytes(text.encode(), "coevo.kernel.lifetime")["imports"]
    roots = [m for m in found if m.split(".")[0] == "coevo"]
    return sorted({*science_files((*roots, task.kernel), memo), *task_files(task)})


@cache
def kernel_digest(task, text: str) -> str:
    """16 hex digits over a generated kernel's text and every file it compiles (bytes); once a
    process, as the kernel is imported once a process."""
    digest = hashlib.sha256(text.encode())
    return _bytes_digest(kernel_files(task, text), digest).hexdigest()[:16]
