"""What makes a run stale (coevo.identity.code_digest): the syntax trees of the science sources and
of the task's own package, found by reading the imports; comments, docstrings and formatting do
not count, a plug-in task's code does."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

from coevo import identity

SOURCE = '''"""Module docstring."""

def f(x):
    """Doc."""
    return x + 1  # a comment


class A:
    """Doc."""

    y = 2
'''
ROOT = Path(__file__).resolve().parents[1]


def test_comments_docstrings_and_formatting_do_not_change_the_tree():
    base = identity.normalised(SOURCE)
    reformatted = SOURCE.replace('"""Doc."""', '"""Another doc,\n    on two lines."""')
    reformatted = reformatted.replace("x + 1  # a comment", "(x\n            + 1)")
    reformatted = "# header comment\n" + reformatted.replace("Module docstring.", "Other.")
    assert identity.normalised(reformatted) == base
    assert identity.normalised(SOURCE.replace("x + 1", "x + 2")) != base
    assert identity.normalised(SOURCE.replace("y = 2", "y = '2'")) != base
    moved = SOURCE.replace(
        "    return x + 1", '    x = x\n    """not a docstring"""\n    return x + 1'
    )
    assert identity.normalised(moved) != base  # a string statement that is no docstring counts


def test_imports_are_read_at_module_level_and_in_functions():
    text = "import a\nfrom b import c\n\ndef f():\n    from d.e import g\n"
    assert identity.imports(text, "m") == {"a", "b", "b.c", "d.e", "d.e.g"}
    assert identity.imports(text, "m", functions=False) == {"a", "b", "b.c"}


def test_the_science_sources_are_the_experiments_imports_and_the_tasks():
    names = {
        p.relative_to(identity.PACKAGE).as_posix()
        for p in identity.science_files((identity.SCIENCE, "coevo.tasks.lifting.kernel"))
    }
    science = ("experiment.py", "lifetime.py", "kernel/__init__.py", "agent/structure.py",
              "evolution/pools.py", "streams.py", "crmath.py", "config/schema.py")  # fmt: skip
    for needed in science:
        assert needed in names, needed
    for not_science in ("cli/run.py", "analysis/plot.py", "api.py", "sweeps/grid.py", "job.py"):
        assert not_science not in names, not_science


def _digest(package: Path, task: str = "lifting", extra: str = "") -> str:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env.update(PYTHONPATH=os.pathsep.join([str(package), *([extra] if extra else [])]),
               COEVO_CACHE_DIR=str(package.parent / "cache"))  # fmt: skip
    code = f"from coevo.identity import code_digest; print(code_digest({task!r}))"
    done = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, cwd=package.parent
    )
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


def _copy(tmp_path: Path) -> Path:
    copy = tmp_path / "src"
    shutil.copytree(ROOT / "coevo", copy / "coevo", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "conf", copy / "conf")
    return copy


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text, (path, old)
    path.write_text(text.replace(old, new, 1))


def test_what_changes_the_code_digest_and_what_does_not(tmp_path):
    copy = _copy(tmp_path)
    base = _digest(copy)
    _edit(copy / "coevo" / "lifetime.py", "\n\n", "\n\n# a new comment\n\n")
    _edit(copy / "coevo" / "cli" / "run.py", 'note(f"note: {n}', 'note(f"Note: {n}')
    assert _digest(copy) == base  # a comment, and the command line: no run is stale
    _edit(copy / "coevo" / "kernel" / "lifetime.tmpl.py", "DIRECT = 1024", "DIRECT = 1023")
    template = _digest(copy)
    assert template != base  # the kernel template, read as text
    navigation = _digest(copy, "navigation")
    _edit(copy / "coevo" / "crmath.py", "_F = 160", "_F = 161")
    assert _digest(copy) not in (base, template)  # imported by the lifting task's kernel ...
    assert _digest(copy, "navigation") == navigation  # ... not by navigation's


def test_a_plug_in_tasks_code_is_part_of_its_runs_identity(tmp_path):
    site = tmp_path / "site"
    info = site / "coevo_corridor-0.1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: coevo-corridor\nVersion: 0.1.0\n")
    (info / "entry_points.txt").write_text("[coevo.tasks]\ncorridor = coevo_corridor:TASK\n")
    shutil.copytree(ROOT / "examples" / "corridor" / "coevo_corridor", site / "coevo_corridor",
                    ignore=shutil.ignore_patterns("__pycache__"))  # fmt: skip
    base = _digest(ROOT, "corridor", str(site))
    lifting = _digest(ROOT, "lifting", str(site))
    _edit(site / "coevo_corridor" / "kernel.py", "1.0 if d == 0", "2.0 if d == 0")  # the reward
    assert _digest(ROOT, "corridor", str(site)) != base
    assert _digest(ROOT, "lifting", str(site)) == lifting  # another task's runs are not stale
