"""Run folder locks (``flock`` on ``.seed=<k>.lock`` beside the folder), held while a process
decides on and writes the folder: two processes never write one run; a dead holder's lock drops."""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Iterator
from pathlib import Path

from coevo.errors import RunBusy
from coevo.results.layout import lock_path

try:
    import fcntl
except ImportError:  # not POSIX: no folder locks
    fcntl = None  # type: ignore[assignment]


@contextlib.contextmanager
def locked(path: Path, wait: float = 0.0) -> Iterator[None]:
    """Hold the lock of a run folder (RunBusy if another process still holds it after ``wait``
    seconds). The lock file names the holder's pid."""
    lock = lock_path(path)
    lock.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        deadline = time.monotonic() + wait
        while fcntl is not None:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if time.monotonic() >= deadline:
                    raise RunBusy(f"{path} is being written by another coevo process") from None
                time.sleep(0.02)
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        yield
    finally:
        os.close(fd)


def holder(path: Path) -> int | None:
    """The pid that last took the folder's lock (None if unknown)."""
    try:
        return int(lock_path(path).read_text().strip())
    except (OSError, ValueError):
        return None


def wait_free(path: Path) -> None:
    """Block until no process holds the folder's lock (never call it while holding it)."""
    if fcntl is None or not lock_path(path).exists():
        return
    fd = os.open(lock_path(path), os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_SH)
    finally:
        os.close(fd)
