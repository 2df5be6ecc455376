"""The lock file (docs/development.md, Dependencies): compiled from today's pyproject.toml, every
package pinned with its hashes, and a changed dependency list caught with one line."""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
import tomllib
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("lock", ROOT / "tools" / "lock.py")
assert spec is not None and spec.loader is not None
lock = importlib.util.module_from_spec(spec)
spec.loader.exec_module(lock)


def pinned(text: str) -> dict[str, list[str]]:
    """Each ``name==version`` line of a lock (a package may have one per Python range), with the
    hashes that follow it."""
    found: dict[str, list[str]] = {}
    for block in re.split(r"\n(?=\S)", text):
        if m := re.match(r"([A-Za-z0-9._-]+)==(\S+)", block):
            hashes = re.findall(r"--hash=sha256:([0-9a-f]{64})", block)
            found.setdefault(canonicalize_name(m[1]), []).extend(hashes or [""])
    return found


def test_the_lock_is_compiled_from_todays_pyproject():
    assert lock.check() is None
    done = subprocess.run([sys.executable, str(ROOT / "tools" / "lock.py"), "--check"],
                          capture_output=True, text=True)  # fmt: skip
    assert done.returncode == 0 and done.stderr == ""


def test_every_dependency_is_in_the_lock_pinned_with_hashes():
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())
    project = data["project"]
    wanted = [*project["dependencies"], *project["optional-dependencies"]["dev"],
              *data["build-system"]["requires"]]  # fmt: skip
    found = pinned(lock.LOCK.read_text())
    assert len(found) > 50
    for requirement in map(Requirement, wanted):
        assert canonicalize_name(requirement.name) in found, requirement
    assert all(found.values()) and all(all(h) for h in found.values())  # a hash on every pin


def test_a_changed_dependency_list_is_one_line(tmp_path):
    text = (ROOT / "pyproject.toml").read_text()
    copy = tmp_path / "pyproject.toml"
    copy.write_text(text.replace("[project]", "# a comment changes nothing\n[project]", 1))
    assert lock.check(copy, lock.LOCK) is None
    for old, new in [('"numpy>=1.26,<2.5"', '"numpy>=1.26,<2.6"'),  # a bound
                     ('"pytest>=8", ', '"pytest>=8", "requests", '),  # a dev package
                     ('requires-python = ">=3.11"', 'requires-python = ">=3.12"')]:  # fmt: skip
        assert old in text
        copy.write_text(text.replace(old, new))
        message = lock.check(copy, lock.LOCK)
        assert message is not None and "\n" not in message and "make lock" in message
    missing = lock.check(ROOT / "pyproject.toml", tmp_path / "requirements.lock")
    assert missing is not None and "missing" in missing and "make lock" in missing


def test_the_locked_pip_is_a_requirements_file_of_its_own(tmp_path):
    entry = lock.only("pip")
    (requirement,) = [line for line in entry.splitlines() if not line.startswith(" ")]
    assert re.fullmatch(r"pip==[\d.]+ \\", requirement)
    assert entry.count("--hash=sha256:") == len(pinned(lock.LOCK.read_text())["pip"]) >= 1
    assert "#" not in entry and lock.only("no-such-package") == ""
    assert "python_full_version" in lock.only("scipy")  # a package pinned per Python range


def test_the_installed_check_names_what_is_not_as_locked(tmp_path):
    from importlib.metadata import version

    here = tmp_path / "requirements.lock"
    other = "scipy==0.1 ; python_full_version < '3.0' \\\n    --hash=sha256:0\n"
    here.write_text(f"pytest=={version('pytest')} \\\n    --hash=sha256:0\n{other}")
    assert lock.pins(here) == {"pytest": version("pytest")}  # the other is for another Python
    assert lock.installed_problem(here) is None
    here.write_text(here.read_text() + "packaging==0.0.1 \\\n    --hash=sha256:0\n"
                    "no-such-package==1.0 \\\n    --hash=sha256:0\n")  # fmt: skip
    problem = lock.installed_problem(here)
    assert problem is not None and "\n" not in problem and problem.startswith("2 packages")
    assert "packaging " in problem and "(locked: 0.0.1)" in problem
    assert "no-such-package missing (locked: 1.0)" in problem
