"""Writes that survive a crash: flushed temporary files moved into place, the folder swap
(docs/reliability.md)."""

from __future__ import annotations

import ctypes
import errno
import hashlib
import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

import yaml

from coevo.errors import ResultsError


def write_atomic(path: Path, write) -> None:
    """``write(tmp)`` to a temporary name beside ``path``, flush it (fsync), move it into place."""
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        write(tmp)
        fsync(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def fsync(path: Path) -> None:
    """Flush a file, or a folder's entries, to disk (a no-op where the OS cannot)."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    except OSError as exc:  # some file systems cannot fsync a folder
        if exc.errno not in (errno.EINVAL, errno.ENOTSUP, errno.EBADF):
            raise
    finally:
        os.close(fd)


def write_text(path: Path, text: str) -> None:
    write_atomic(path, lambda tmp: tmp.write_text(text))


def write_json(path: Path, data: Any) -> None:
    write_text(path, json.dumps(data, indent=2, sort_keys=False) + "\n")


def dump_yaml(data: Any) -> str:
    """YAML text of plain data, keys in their order, with libyaml's C emitter when there is one
    (4x faster; for printable ASCII, as configs are, the same text as PyYAML's own)."""
    return yaml.dump(data, Dumper=getattr(yaml, "CSafeDumper", yaml.SafeDumper), sort_keys=False)


def load_yaml(path: Path) -> Any:
    """A YAML file, with libyaml's C loader when there is one."""
    return yaml.load(path.read_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))


def read_json(path: Path) -> dict | None:
    """A JSON object, or None when the file is missing, unreadable or not an object."""
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def file_record(path: Path) -> dict:
    """What a manifest records of a file: its size and SHA-256."""
    with path.open("rb") as f:
        digest = hashlib.file_digest(f, "sha256").hexdigest()
    return {"size": path.stat().st_size, "sha256": digest}


def disk_full(exc: BaseException) -> bool:
    """Whether an error means the disk (or the user's quota) is full."""
    if not isinstance(exc, OSError):
        return False
    return exc.errno in (errno.ENOSPC, errno.EDQUOT) or "No space left" in str(exc)


def reason(exc: OSError) -> str:
    """An OSError in a few words, with the file it names."""
    where = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
    return f"{exc.strerror or exc or type(exc).__name__}{where}"


_RENAME_EXCHANGE = 2  # renameat2(2) flag (Linux >= 3.15)
_AT_FDCWD = -100


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths in one atomic step (Linux ``renameat2(RENAME_EXCHANGE)``, through ctypes);
    False where the OS or the file system cannot."""
    try:
        renameat2 = ctypes.CDLL(None, use_errno=True).renameat2
    except (AttributeError, OSError):
        return False
    if renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP, errno.ENOENT):
        return False
    raise OSError(code, os.strerror(code), str(b))


def swap(new: Path, path: Path) -> Path | None:
    """Put the complete folder ``new`` at ``path``; return where the old one went (to ``new``, or
    without ``RENAME_EXCHANGE`` to ``<new>.old``) for the caller to remove, or None. A crash between
    the two renames leaves the new run in ``new`` ([`coevo.results.state.recover`][])."""
    if path.exists() and _exchange(new, path):
        old: Path | None = new
    else:
        old = None
        if path.exists():
            old = new.with_name(f"{new.name}.old")
            shutil.rmtree(old, ignore_errors=True)
            os.rename(path, old)
        os.rename(new, path)
    fsync(path.parent)
    return old


def check_writable(out: Path | str) -> None:
    """Raise ResultsError unless ``out`` could be created and written; leaves nothing behind."""
    out = Path(out).absolute()
    existing = next(p for p in (out, *out.parents) if p.exists())  # the root always exists
    if not existing.is_dir():
        raise ResultsError(f"--out {out} cannot be written: {existing} is not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise ResultsError(f"--out {out} cannot be written: {existing} is not writable")
    try:  # os.access says yes to root everywhere, even in /proc: try it
        os.rmdir(tempfile.mkdtemp(prefix=".coevo-probe-", dir=existing))
    except OSError as exc:
        raise ResultsError(
            f"--out {out} cannot be written: {existing} takes no new folder ({exc.strerror or exc})"
        ) from None


def check_folder(path: Path) -> None:
    """Raise ResultsError unless a run folder (if any) and its parent can be written (a swap)."""
    for folder in (path, path.parent):
        if folder.exists() and not os.access(folder, os.W_OK | os.X_OK):
            raise ResultsError(f"{path} cannot be written: {folder} is read-only")
