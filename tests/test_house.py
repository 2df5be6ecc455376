"""The shape of the package: no import cycle (imports inside functions counted), no private part
of a dependency used, no module much over 400 lines."""

from __future__ import annotations

import ast
import sys
from pathlib import Path

from coevo import identity

PACKAGE = identity.PACKAGE
MODULES = {
    identity._module_name(f): f for f in PACKAGE.rglob("*.py") if ".tmpl" not in f.name
}  # fmt: skip


def _imports(name: str, path: Path, functions: bool) -> set[str]:
    """The coevo modules a module imports: ``from a import b`` is ``a.b`` when that is a module,
    else ``a``."""
    tree = ast.parse(path.read_text())
    out = set()
    for node in ast.walk(tree) if functions else identity._module_level(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.split(".")[0] == "coevo")
        elif isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "coevo":
            for a in node.names:
                sub = f"{node.module}.{a.name}"
                out.add(sub if sub in MODULES else node.module)
    out.discard(name)
    return out


def import_graph() -> dict[tuple[str, str], set[tuple[str, str]]]:
    """Importing ``a.b.c`` runs the module-level code of the packages ``a`` and ``a.b`` (node
    kind ``init``) and all of ``a.b.c`` (kind ``full``: its functions may run too)."""
    graph = {}
    for name, path in MODULES.items():
        for kind in ("full", "init"):
            targets = set()
            for m in _imports(name, path, functions=kind == "full"):
                targets.add((m, "full"))
                parts = m.split(".")
                targets.update((".".join(parts[:i]), "init") for i in range(1, len(parts)))
            graph[(name, kind)] = {t for t in targets if t[0] != name and t[0] in MODULES}
    return graph


def cycles(graph) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = set()
            while True:
                w = stack.pop()
                on.discard(w)
                component.add(w[0])
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, 10_000))
    try:
        for v in graph:
            if v not in index:
                visit(v)
    finally:
        sys.setrecursionlimit(limit)
    return out


def test_no_import_cycle_also_inside_functions():
    assert cycles(import_graph()) == []


def test_the_cycle_finder_finds_one():
    graph = {("a", "full"): {("b", "full")}, ("b", "full"): {("a", "full")}, ("c", "full"): set()}
    assert cycles(graph) == [["a", "b"]]


def _private_uses(path: Path) -> list[str]:
    """Every private module or attribute of a dependency a source names."""
    tree = ast.parse(path.read_text())
    found, aliases = [], {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] != "coevo":
                    aliases[a.asname or a.name.split(".")[0]] = a.name
                    if any(p.startswith("_") for p in a.name.split(".")):
                        found.append(a.name)
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            root = (node.module or "").split(".")[0]
            if root in ("coevo", "__future__"):
                continue
            parts = (node.module or "").split(".") + [a.name for a in node.names]
            if any(p.startswith("_") and not p.startswith("__") for p in parts):
                found.append(f"from {node.module} import ...")
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Attribute)
            and isinstance(node.value, ast.Name)
            and node.value.id in aliases
            and node.attr.startswith("_")
            and not node.attr.startswith("__")
        ):
            found.append(f"{aliases[node.value.id]}.{node.attr}")
    return found


def test_no_private_part_of_a_dependency_is_used():
    used = {str(p.relative_to(PACKAGE)): _private_uses(p) for p in PACKAGE.rglob("*.py")}
    assert {k: v for k, v in used.items() if v} == {}


def test_the_private_use_finder_finds_them(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text(
        "import typer\nfrom hydra._internal import x\nimport os\nos._exit(0)\n"
        "from typer import _completion_shared\nfrom coevo import _mine\n"
    )
    assert _private_uses(bad) == ["from hydra._internal import ...",
                                  "from typer import ...", "os._exit"]  # fmt: skip


def test_no_module_is_much_over_400_lines():
    sizes = {str(p.relative_to(PACKAGE)): len(p.read_text().splitlines()) for p in MODULES.values()}
    assert {k: n for k, n in sizes.items() if n > 420} == {}


def test_no_lazy_name_is_also_a_submodule():
    """A package's lazy attribute named like one of its submodules would be the module once the
    submodule is imported (coevo.sweeps.expand, the function, and coevo/sweeps/expand.py)."""
    import importlib

    for init in PACKAGE.rglob("__init__.py"):
        name = identity._module_name(init)
        package = importlib.import_module(name)
        if "__getattr__" not in vars(package):
            continue
        submodules = {p.stem for p in init.parent.glob("*.py")} | {
            p.name for p in init.parent.iterdir() if (p / "__init__.py").exists()
        }
        served = set()
        for attr in set(package.__dir__()) & submodules:  # those __getattr__ answers are lazy
            try:
                vars(package)["__getattr__"](attr)
                served.add(attr)
            except AttributeError:
                pass  # a submodule imported by the package itself (coevo.version)
        assert not served, name


SCIENCE = ("agent", "evolution", "kernel", "lifetime", "experiment", "tasks")
OUTER = ("cli", "api", "sweeps", "results", "analysis")


def science_imports_of_outer_layers() -> list[tuple[str, str]]:
    """(science module, outer module) pairs where the first imports the second, anywhere in it."""
    layer = lambda name: name.split(".")[1] if "." in name else ""  # noqa: E731
    return sorted(
        (name, target)
        for name, path in MODULES.items()
        if layer(name) in SCIENCE
        for target in _imports(name, path, functions=True)
        if layer(target) in OUTER
    )


def test_science_modules_import_nothing_of_the_command_line_sweeps_results_or_analysis():
    """docs/development.md: the method's modules stand below everything that runs, stores or
    shows them."""
    assert science_imports_of_outer_layers() == []
