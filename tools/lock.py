"""The environment's lock file, ``requirements.lock`` (docs/development.md, Dependencies).

The lock pins every package of ``.[dev]`` (the package's dependencies and its dev extras, which
include the dask extra) to one version with its SHA-256 hashes, resolved once for every platform
and every Python that ``requires-python`` admits (uv's universal resolution). Its first line
records a hash of the dependency lists it was compiled from, so that a check can tell, with no
network, that pyproject.toml has changed since:

    python tools/lock.py           # compile the lock again (make lock; needs uv and PyPI)
    python tools/lock.py --check   # exit 1 with one line when pyproject.toml and the lock disagree
    python tools/lock.py --only pip  # pip's pin with its hashes (make install puts it in first)
    .venv/bin/python tools/lock.py --installed   # exit 1 unless this Python has every pin
"""

from __future__ import annotations

import argparse
import hashlib
import json
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = ROOT / "pyproject.toml"
LOCK = ROOT / "requirements.lock"
MARK = "# pyproject-dependencies-sha256: "
EXTRAS = ("dev",)


def dependencies_digest(pyproject: Path = PYPROJECT) -> str:
    """A hash of what the lock is compiled from: requires-python, the dependencies, every extra
    and the build backend's requirements, in a canonical JSON form (comments and layout of
    pyproject.toml do not count)."""
    data = tomllib.loads(pyproject.read_text())
    project = data.get("project", {})
    lists = {
        "requires-python": project.get("requires-python"),
        "dependencies": project.get("dependencies", []),
        "optional-dependencies": project.get("optional-dependencies", {}),
        "build-system": data.get("build-system", {}).get("requires", []),
        "extras": list(EXTRAS),
    }
    text = json.dumps(lists, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def recorded_digest(lock: Path = LOCK) -> str | None:
    """The digest written in the lock's header, or None when there is no lock or no mark."""
    if not lock.exists():
        return None
    for line in lock.read_text().splitlines():
        if line.startswith(MARK):
            return line.removeprefix(MARK).strip()
    return None


def check(pyproject: Path = PYPROJECT, lock: Path = LOCK) -> str | None:
    """None when the lock was compiled from pyproject.toml's current dependency lists, else the
    one line that says what is wrong and how to mend it."""
    recorded = recorded_digest(lock)
    if recorded is None:
        return f"{lock.name} is missing or has no '{MARK.strip()}' line: run `make lock`"
    if recorded != dependencies_digest(pyproject):
        return (
            f"{lock.name} was compiled from other dependencies than {pyproject.name} lists now: "
            "run `make lock` and commit both files"
        )
    return None


def only(name: str, lock: Path = LOCK) -> str:
    """The lock's entries of package ``name`` (its ``name==version`` lines, markers and hashes,
    without the comments), as a requirements file of their own; empty when it has none."""
    wanted = re.sub(r"[-_.]+", "-", name).lower()
    kept = []
    for block in re.split(r"\n(?=\S)", lock.read_text()):
        m = re.match(r"([A-Za-z0-9._-]+)==", block)
        if m and re.sub(r"[-_.]+", "-", m[1]).lower() == wanted:
            kept += [line for line in block.splitlines() if not line.strip().startswith("#")]
    return "\n".join(kept) + "\n" if kept else ""


def pins(lock: Path = LOCK) -> dict[str, str]:
    """The lock's ``{name: version}`` for this interpreter (markers evaluated here)."""
    from packaging.markers import Marker
    from packaging.utils import canonicalize_name

    found = {}
    for block in re.split(r"\n(?=\S)", lock.read_text()):
        m = re.match(r"([A-Za-z0-9._-]+)==([^\s;]+)(?:\s*;\s*([^\\]+))?", block)
        if m and (m[3] is None or Marker(m[3].strip()).evaluate()):
            found[canonicalize_name(m[1])] = m[2]
    return found


def installed_problem(lock: Path = LOCK) -> str | None:
    """None when this interpreter has every package of the lock at its locked version, else one
    line naming the first few that are missing or at another version."""
    from importlib.metadata import distributions

    from packaging.utils import canonicalize_name

    have = {canonicalize_name(d.metadata["Name"]): d.version for d in distributions()}
    wrong = [f"{name} {have.get(name, 'missing')} (locked: {version})"
             for name, version in pins(lock).items() if have.get(name) != version]  # fmt: skip
    if not wrong:
        return None
    return f"{len(wrong)} packages are not as {lock.name} pins them: {', '.join(wrong[:5])}"


def compile_lock(uv: str) -> None:
    """Compile the lock with uv (universal, hashed) and write the digest line at its top."""
    command = [
        uv, "pip", "compile", str(PYPROJECT), *(f"--extra={e}" for e in EXTRAS),
        "--universal", "--generate-hashes", "--python-version=3.11", "--quiet",
        "--custom-compile-command=make lock",
    ]  # fmt: skip
    out = subprocess.run(command, cwd=ROOT, check=True, capture_output=True, text=True).stdout
    LOCK.write_text(f"{MARK}{dependencies_digest()}\n{out}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare, do not compile")
    parser.add_argument("--uv", default=None, help="the uv program (default: beside python)")
    parser.add_argument("--only", metavar="NAME", help="print the lock's entry of package NAME")
    parser.add_argument("--installed", action="store_true", help="check this Python's packages")
    args = parser.parse_args(argv)
    if args.installed:
        problem = installed_problem()
        if problem:
            print(f"error: {problem}", file=sys.stderr)
            return 1
        return 0
    if args.only:
        entry = only(args.only)
        if not entry:
            print(f"error: {LOCK.name} has no package {args.only}", file=sys.stderr)
            return 1
        print(entry, end="")
        return 0
    if args.check:
        problem = check()
        if problem:
            print(f"error: {problem}", file=sys.stderr)
            return 1
        return 0
    uv = args.uv or str(Path(sys.executable).with_name("uv"))
    if not Path(uv).exists():
        uv = shutil.which("uv") or ""
    if not uv:
        print("error: uv is not installed: run `make install` first", file=sys.stderr)
        return 1
    compile_lock(uv)
    print(f"wrote {LOCK.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
