"""The kernel generator (coevo.kernel): numba keys a cached function on its own file only, so each
task's copy of the template is named after every source it compiles, an edited source gives a new
copy (never a stale compiled kernel), and a task's old copies are pruned with their compiled
code."""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path

import pytest

import coevo.kernel as generator
from coevo import identity, tasks

ROOT = Path(__file__).resolve().parents[2]


def test_a_task_kernel_compiles_what_it_imports_and_its_own_package():
    navigation = tasks.get("navigation")
    files = identity.kernel_files(navigation, generator.text(navigation))
    names = {p.relative_to(ROOT / "coevo").as_posix() for p in files}
    assert {"agent/structure.py", "tasks/navigation/kernel.py"} <= names  # read from the imports
    assert "tasks/navigation/__init__.py" in names  # everything beside the task's kernel module
    assert "tasks/lifting/kernel.py" not in names  # but not another task's
    assert "lifetime.py" not in names and "experiment.py" not in names  # the Python side


def test_the_template_is_no_module_and_names_its_task_once():
    assert "." in generator.TEMPLATE.stem  # lifetime.tmpl: `import` cannot reach it
    assert importlib.util.find_spec("coevo.kernel.lifetime") is None
    text = generator.text(tasks.get("lifting"))
    assert generator.TASK_LINE not in text
    assert text.count("import coevo.tasks.lifting.kernel as task") == 1


@pytest.fixture
def sandbox(tmp_path, monkeypatch):
    """The generator writing into an empty folder, compiling one helper file."""
    helper = tmp_path / "helper.py"
    helper.write_text("X = 1\n")
    out = tmp_path / "kernels"
    out.mkdir()
    monkeypatch.setattr(identity, "kernel_files", lambda task, text: [helper])
    monkeypatch.setattr(generator, "folder", lambda: out)
    monkeypatch.setattr(generator, "_modules", {})
    identity.kernel_digest.cache_clear()  # each test a new process
    yield helper, out
    identity.kernel_digest.cache_clear()


def test_an_edited_source_gives_a_new_kernel_and_the_old_one_is_pruned(sandbox, monkeypatch):
    helper, out = sandbox
    lifting, navigation = tasks.get("lifting"), tasks.get("navigation")
    first = generator.module_for(lifting).__name__
    other = generator.module_for(navigation).__name__
    cached = out / "__pycache__"
    cached.mkdir(exist_ok=True)  # Python's bytecode of the modules is there already
    (cached / f"{first}.evaluate-1.py311.nbi").write_text("index")
    (cached / f"{other}.evaluate-1.py311.nbi").write_text("index")
    monkeypatch.setattr(generator, "_modules", {})
    identity.kernel_digest.cache_clear()  # a new process
    helper.write_text("X = 2\n")
    monkeypatch.setattr(generator, "PRUNE_AFTER", 0.0)  # the old one's last use is long past
    second = generator.module_for(lifting).__name__
    assert first != second and first.startswith("coevo_kernel_lifting_")
    assert {p.stem for p in out.glob("coevo_kernel_*.py")} == {second, other}  # pruned: first
    left = {p.name for p in cached.iterdir()}
    assert f"{other}.evaluate-1.py311.nbi" in left  # another task's compiled code stays
    assert not any(name.startswith(first) for name in left)  # the old one's is gone


def test_a_kernel_another_checkout_used_lately_is_kept(sandbox, monkeypatch):
    """Two checkouts of coevo (two versions of a source) share the cache folder: each writing
    its copy must not remove the other's, or they recompile in turn."""
    helper, out = sandbox
    lifting = tasks.get("lifting")
    first = generator.module_for(lifting).__name__
    monkeypatch.setattr(generator, "_modules", {})
    identity.kernel_digest.cache_clear()
    helper.write_text("X = 2\n")  # the other checkout's sources
    second = generator.module_for(lifting).__name__
    assert {first, second} <= {p.stem for p in out.glob("coevo_kernel_lifting_*.py")}
    assert (out / f"{second}.used").exists()
    week = generator.PRUNE_AFTER
    for suffix in (".py", ".used"):  # the first copy unused for more than a week
        path = out / f"{first}{suffix}"
        stat = path.stat()

        os.utime(path, (stat.st_atime - week - 60, stat.st_mtime - week - 60))
    assert generator.prune(lifting, keep=second)
    assert not (out / f"{first}.py").exists() and (out / f"{second}.py").exists()


def test_the_same_sources_give_the_same_kernel_written_once(sandbox, monkeypatch):
    _, out = sandbox
    lifting = tasks.get("lifting")
    path = out / f"{generator.module_for(lifting).__name__}.py"
    stamp = path.stat().st_mtime_ns
    monkeypatch.setattr(generator, "_modules", {})
    assert generator.module_for(lifting).__file__ == str(path)
    assert path.stat().st_mtime_ns == stamp  # never rewritten: numba keys its cache on the stamp


def test_the_compile_line_promises_no_time_and_says_the_last_one(tmp_path, monkeypatch):
    """First use: the line says the kernel compiles once, with the measured time of the last
    compile here when one was recorded, never a guess (issue 26)."""
    from coevo import kernel, lifetime, tasks

    task = tasks.get("lifting")
    lifetime.prepare(task)  # loaded in this process: what follows compiles nothing
    monkeypatch.setenv("COEVO_CACHE_DIR", str(tmp_path))  # a cache with no record
    monkeypatch.setattr(kernel, "is_compiled", lambda task: False)
    lines: list[str] = []
    for _ in range(2):
        monkeypatch.setattr(lifetime, "_prepared", set())
        lifetime.prepare(task, lines.append)
    assert lines[0] == (
        "compiling the lifting kernel once (first use of this code here; later runs load it "
        "from coevo's cache)"
    )
    took = kernel.last_compile(task)
    assert took is not None and f"; it took {took:.1f} s last time;" in lines[1]
    kernel.mark_compiled(task, 48.25)
    assert kernel.last_compile(task) == 48.25
    monkeypatch.setattr(lifetime, "_prepared", set())
    lifetime.prepare(task, lines.append)
    assert "; it took 48 s last time;" in lines[2]
