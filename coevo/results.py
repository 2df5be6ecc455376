"""Run folders: layout, durable writes, completeness, swaps, and loading a tree of runs.

A run folder is ``<out>/<case>/[<variant>/]seed=<k>/`` and holds ``config.yaml``,
``overrides.yaml``, ``generations.parquet``, ``trials.parquet``, ``trajectory.parquet``,
``champion.json`` and, written last, ``manifest.json``, which records every other file's size and
SHA-256. A run is built in a hidden sibling folder (``.seed=<k>.new-<pid>``): every file is written
to a temporary name, flushed to disk (fsync) and moved into place, the folder is flushed, then the
manifest is written and flushed, and only then is the new folder swapped in for the old one with
renames, so that at every instant the folder holds either the complete old run or the complete new
one. A folder without a manifest is incomplete (it is redone, never read); a folder whose files do
not match its manifest is damaged."""

from __future__ import annotations

import ctypes
import datetime as _dt
import errno
import glob
import hashlib
import json
import os
import re
import shutil
import tempfile
from collections import Counter
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from coevo import __version__, code_digest

TABLES = ("generations", "trials", "trajectory")
MANIFEST = "manifest.json"
FAILED = "failed.json"
CONFIG = "config.yaml"
OVERRIDES = "overrides.yaml"
CHAMPION = "champion.json"
_OWN_KEYS = {"case", "seed"}  # what the folder layout encodes itself


class ResultsError(ValueError):
    """A results folder that cannot be used; the message is one line for the user."""


def override_key(override: str) -> str:
    """The key of a Hydra override (``+a.b=1`` -> ``a.b``)."""
    return override.split("=", 1)[0].lstrip("+~")


def flatten(node: Any, prefix: str = "") -> dict[str, Any]:
    """A nested config as ``{"a.b.c": value}``."""
    if not isinstance(node, dict):
        return {prefix: node}
    out: dict[str, Any] = {}
    for key, value in node.items():
        out.update(
            flatten(value, f"{prefix}{key}." if isinstance(value, dict) else f"{prefix}{key}")
        )
    return out


def format_value(value: Any) -> str:
    """A config value as in an override: ``true``, ``[a,b]``, ``0.1``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list | tuple):
        return "[" + ",".join(format_value(v) for v in value) + "]"
    return str(value)


DEFAULT_TASK = "lifting"  # the paper's task: its runs' variants do not name it


def variant(config: dict, reference: dict) -> str | None:
    """The readable folder segment of a config: its keys that differ from ``reference`` (the
    defaults of its case and task), sorted, as ``key=value,...``, after ``simulator=<task>`` for a
    task other than the paper's; None when only case and seed differ. Named from the resolved
    config, so ``ga.generations=40`` (the default) is no variant."""
    ours, theirs = flatten(config), flatten(reference)
    keys = (ours.keys() | theirs.keys()) - _OWN_KEYS
    diff = sorted(k for k in keys if ours.get(k) != theirs.get(k))
    task = config.get("simulator", {}).get("name", DEFAULT_TASK)
    parts = [] if task == DEFAULT_TASK else [f"simulator={task}"]
    parts += [f"{k}={format_value(ours.get(k, '~'))}" for k in diff]
    if not parts:
        return None
    name = ",".join(parts)
    name = re.sub(r"[/\\\s]+", "_", name)
    if len(name) > 120:  # too long for a folder name: keep a readable head and a hash
        digest = hashlib.sha256(name.encode()).hexdigest()[:10]
        name = f"{name[:80]}..{digest}"
    return name


def run_dir(out: Path | str, case: str, seed: int, variant: str | None = None) -> Path:
    """The folder of one run: ``<out>/<case>/[<variant>/]seed=<k>``."""
    path = Path(out) / case
    if variant:
        path = path / variant
    return path / f"seed={seed}"


def write_atomic(path: Path, write) -> None:
    """``write(tmp)`` to a temporary name in the same folder, flush it to disk (fsync), then move
    it into place."""
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        write(tmp)
        _fsync(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def _fsync(path: Path) -> None:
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
    (in a quarter of the time; the same text as PyYAML's own for printable ASCII, as configs are,
    and always the same data: libyaml folds long escaped strings at other places)."""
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
    digest = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return {"size": path.stat().st_size, "sha256": digest.hexdigest()}


def damage(path: Path, manifest: dict, hashes: bool = False) -> str | None:
    """Why a run folder's files do not match its manifest (sizes; with ``hashes`` also SHA-256),
    or None when they match. A manifest that records no sizes (older coevo) cannot be checked."""
    files = manifest.get("files")
    if not isinstance(files, dict):
        return None
    for name, record in sorted(files.items()):
        file = path / name
        if not file.is_file():
            return f"{name} is missing"
        record = record if isinstance(record, dict) else {}
        size = file.stat().st_size
        if record.get("size") not in (None, size):
            return f"{name} has {size} bytes, its manifest says {record['size']}"
        if hashes and record.get("sha256") != file_record(file)["sha256"]:
            return f"{name} does not match its SHA-256 in the manifest"
    return None


def other_code(manifest: dict) -> bool:
    """Whether a manifest was written by other coevo code (another code digest or version)."""
    return manifest.get("code_digest") != code_digest() or (
        manifest.get("coevo_version", __version__) != __version__
    )


# The states of a run folder, and what a run or a sweep does with each (see :func:`status`).
REDO = frozenset({"absent", "incomplete", "failed", "stale", "damaged"})  # (re)computed
REFUSE = frozenset({"mismatch", "unreadable"})  # stop, unless --force


def status(path: Path, config_hash: str) -> str:
    """The state of a run folder for a config:

    - ``absent``; ``incomplete`` (no manifest yet, same config or none); ``failed`` (marked so);
    - ``complete`` (same config, same code, every file the size its manifest says);
    - ``stale`` (made by other coevo code, another digest or version, whatever its config: the
      numbers may differ, and an upgrade may add config keys);
    - ``damaged`` (same config and code, but a file is missing or has another size);
    - ``unreadable`` (its manifest.json or config.yaml cannot be read: what it holds is unknown);
    - ``mismatch`` (the folder holds another config, made by this code).
    """
    if not path.exists():
        return "absent"
    if (path / MANIFEST).exists():
        manifest = read_json(path / MANIFEST)
        if manifest is None or manifest.get("status") != "complete":
            return "unreadable"
        if other_code(manifest):
            return "stale"
        if manifest.get("config_hash") != config_hash:
            return "mismatch"
        return "damaged" if damage(path, manifest) else "complete"
    if (path / CONFIG).exists():
        stored = folder_hash(path)
        if stored is None:
            return "unreadable"
        if stored != config_hash:
            return "mismatch"
    return "failed" if (path / FAILED).exists() else "incomplete"


def explain(path: Path, state: str) -> str:
    """One line for the user: why a folder in state ``state`` is not simply (re)done."""
    if state == "mismatch":
        return f"{path} holds the results of another config; use --force to replace them"
    if state == "unreadable":
        what = MANIFEST if (path / MANIFEST).exists() else CONFIG
        return f"{path} is damaged: its {what} is unreadable; use --force to replace it"
    if state == "damaged":
        manifest = read_json(path / MANIFEST) or {}
        return f"{path} is damaged: {damage(path, manifest) or 'its files changed'}"
    return f"{path} is {state}"


def folder_hash(path: Path) -> str | None:
    """The config hash of a folder's ``config.yaml``, or None when it has none."""
    from coevo.config import config_hash

    try:
        data = load_yaml(path / CONFIG)
    except (OSError, yaml.YAMLError, ValueError):
        return None
    try:
        return config_hash(data) if isinstance(data, dict) else None
    except (TypeError, ValueError):  # not JSON-able: not a config of ours
        return None


def check_writable(out: Path | str) -> None:
    """Raise ResultsError unless ``out`` could be created and written; leaves nothing behind."""
    out = Path(out).absolute()
    existing = out
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise ResultsError(f"--out {out} cannot be written: {existing} is not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise ResultsError(f"--out {out} cannot be written: {existing} is not writable")
    try:  # os.access says yes to root everywhere, even in /proc: try it
        os.rmdir(tempfile.mkdtemp(prefix=".coevo-probe-", dir=existing))
    except OSError as exc:
        raise ResultsError(
            f"--out {out} cannot be written: {existing} takes no new folder ({_reason(exc)})"
        ) from None


def check_folder(path: Path) -> None:
    """Raise ResultsError unless a run folder (if present) and its parent can be written, so
    that a redo can build beside it and swap it out."""
    for folder in (path, path.parent):
        if folder.exists() and not os.access(folder, os.W_OK | os.X_OK):
            raise ResultsError(f"{path} cannot be written: {folder} is read-only")


def _reason(exc: OSError) -> str:
    return exc.strerror or str(exc) or type(exc).__name__


def disk_full(exc: BaseException) -> bool:
    """Whether an error means the disk (or the user's quota) is full."""
    if not isinstance(exc, OSError):
        return False
    return exc.errno in (errno.ENOSPC, errno.EDQUOT) or "No space left" in str(exc)


def prepare(path: Path, config: dict, overrides: Sequence[str]) -> None:
    """Make ``path`` a fresh folder for this config: clear what an earlier attempt left in it,
    write the config. Jobs call it on the hidden build folder, never on a complete run."""
    path.mkdir(parents=True, exist_ok=True)
    for name in (MANIFEST, FAILED, CHAMPION, *(f"{t}.parquet" for t in TABLES)):
        (path / name).unlink(missing_ok=True)
    for stale in path.glob(".*.tmp-*"):  # left by a process killed while writing
        stale.unlink(missing_ok=True)
    write_text(path / CONFIG, dump_yaml(config))
    write_text(path / OVERRIDES, dump_yaml(list(overrides)))


def build_dir(path: Path) -> Path:
    """The hidden sibling folder in which a new run of ``path`` is built."""
    return path.with_name(f".{path.name}.new-{os.getpid()}")


def write_run(path: Path, result, config: dict, config_hash: str, overrides: Sequence[str]) -> dict:
    """Write a finished run's tables and champion into a folder made by :func:`prepare`, flush
    them, then the manifest (sizes and SHA-256 of every file), last; returns the manifest."""
    for name in TABLES:
        table = arrow_table(result.tables[name])
        write_atomic(path / f"{name}.parquet", lambda tmp, t=table: write_parquet(t, tmp))
    write_json(path / CHAMPION, result.champion)
    _fsync(path)
    last = {k: v[-1] for k, v in result.tables["generations"].items()}
    timings = dict(result.timings)
    if timings.get("seconds"):
        timings["robot_steps_per_s"] = timings["robot_steps"] / timings["seconds"]
    files = {
        p.name: file_record(p)
        for p in sorted(path.iterdir())
        if p.is_file() and not p.name.startswith(".") and p.name != MANIFEST
    }
    manifest = {
        "status": "complete",
        "coevo_version": __version__,
        "code_digest": code_digest(),
        "config_hash": config_hash,
        "case": config["case"],
        "seed": config["seed"],
        "overrides": list(overrides),
        "finished": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "final_fitness_mean": float(last["fitness_mean"]),
        "final_fitness_best": float(last["fitness_best"]),
        "timings": timings,
        "files": files,
    }
    write_json(path / MANIFEST, manifest)
    _fsync(path)
    return manifest


def write_parquet(table, path: Path) -> None:
    """Write a table to Parquet, dictionary-encoding its string columns only: the float columns
    (fitness, the episode rewards) hardly repeat, and trying costs half the write."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    strings = [
        f.name
        for f in table.schema
        if pa.types.is_large_string(f.type) or pa.types.is_string(f.type)
    ]
    pq.write_table(table, path, use_dictionary=strings)


def arrow_table(columns: dict):
    """A run's table (ordered NumPy columns; a 2-D one is a list column) as a pyarrow Table with
    the schema pandas' ``to_parquet`` wrote. Built from the arrays' buffers: ``pa.array`` would
    import pandas (0.3 s) to check its input's type, and a run needs no pandas."""
    import pyarrow as pa

    return pa.Table.from_arrays([_arrow_array(v) for v in columns.values()], names=list(columns))


def _arrow_array(values):
    import numpy as np
    import pyarrow as pa

    values = np.asarray(values)
    if values.ndim == 2:  # a list column: one list of ``width`` values per row
        rows, width = values.shape
        offsets = np.arange(0, rows * width + 1, width, dtype=np.int32)
        return pa.ListArray.from_arrays(_arrow_array(offsets), _arrow_array(values.ravel()))
    n = len(values)
    if values.dtype == object or values.dtype.kind == "U":  # as pandas writes strings
        # a table repeats few strings (case, variant, structures): encode each distinct one once
        if n and (values == values[0]).all():  # a constant column (case, variant, hash)
            one = str(values[0]).encode()
            offsets = np.arange(n + 1, dtype=np.int64) * len(one)
            buffers = [None, pa.py_buffer(offsets), pa.py_buffer(one * n)]
            return pa.Array.from_buffers(pa.large_string(), n, buffers)
        index: dict = {}
        inverse = np.fromiter(
            (index.setdefault(v, len(index)) for v in values.tolist()), np.int64, n
        )
        encoded = [str(v).encode() for v in index]
        offsets = np.zeros(n + 1, np.int64)
        np.cumsum(np.array([len(e) for e in encoded], np.int64)[inverse], out=offsets[1:])
        data = b"".join([encoded[i] for i in inverse.tolist()])
        buffers = [None, pa.py_buffer(offsets), pa.py_buffer(data)]
        return pa.Array.from_buffers(pa.large_string(), n, buffers)
    if values.dtype == np.bool_:
        bits = np.packbits(values, bitorder="little")
        return pa.Array.from_buffers(pa.bool_(), n, [None, pa.py_buffer(bits)])
    if values.dtype.kind in "iuf":
        data = pa.py_buffer(np.ascontiguousarray(values))
        return pa.Array.from_buffers(pa.from_numpy_dtype(values.dtype), n, [None, data])
    return pa.array(values)


_RENAME_EXCHANGE = 2  # renameat2(2) flag (Linux >= 3.15)
_AT_FDCWD = -100


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths in one atomic step (Linux ``renameat2(RENAME_EXCHANGE)``); False where the
    OS or the file system cannot."""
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


def swap_in(new: Path, path: Path) -> None:
    """Put the complete folder ``new`` at ``path`` and remove what was there. With
    ``RENAME_EXCHANGE`` one of the two complete folders is at ``path`` at every instant; without
    it (e.g. NFS) the old one is renamed away first, and a crash between the two renames leaves
    the new run complete in ``new``, which :func:`clean_leftovers` moves into place."""
    if path.exists() and _exchange(new, path):
        old: Path | None = new
    else:
        old = None
        if path.exists():
            old = path.with_name(f".{path.name}.old-{os.getpid()}")
            os.rename(path, old)
        os.rename(new, path)
    _fsync(path.parent)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def leftovers(path: Path) -> list[Path]:
    """Hidden build or old folders beside ``path`` that a killed process left."""
    base = f".{glob.escape(path.name)}"
    return sorted(path.parent.glob(f"{base}.new-*")) + sorted(path.parent.glob(f"{base}.old-*"))


def clean_leftovers(path: Path) -> None:
    """Remove what killed processes left beside ``path`` (call it under the folder's lock); a
    complete run left there by a crash in the middle of a swap is moved into place first."""
    found = [p for p in leftovers(path) if p.is_dir()]
    if found and not (path / MANIFEST).exists():
        for candidate in found:
            manifest = read_json(candidate / MANIFEST)
            if manifest is not None and not damage(candidate, manifest):
                swap_in(candidate, path)
                break
    for folder in found:
        if folder.exists():
            shutil.rmtree(folder, ignore_errors=True)


def mark_failed(path: Path, error: str, overrides: Sequence[str], detail: str = "") -> None:
    """Mark a folder as failed (no manifest, so it is redone next time). A folder that holds a
    run (a manifest) is left as it is: a failed redo never costs the old results."""
    if (path / MANIFEST).exists():
        return
    path.mkdir(parents=True, exist_ok=True)
    record = {"status": "failed", "error": error, "overrides": list(overrides), "detail": detail}
    write_json(path / FAILED, record)


@dataclass
class Run:
    """A complete run folder found under a results tree."""

    path: Path
    manifest: dict
    config: dict


@dataclass
class Found:
    """The run folders below a root: complete ones, damaged ones (with the reason), and the
    others (incomplete or failed). Unpacks as ``complete, others`` (damaged ones counted among
    the others), as ``find_runs`` returned before damaged runs were told apart."""

    complete: list[Run] = field(default_factory=list)
    other: list[Path] = field(default_factory=list)
    damaged: list[tuple[Path, str]] = field(default_factory=list)

    def __iter__(self) -> Iterator[Any]:
        yield self.complete
        yield sorted([*self.other, *(p for p, _ in self.damaged)])


def find_runs(root: Path | str, hashes: bool = False) -> Found:
    """Every run folder below ``root`` (sorted by path), sorted into complete, damaged and other
    ones. A complete run's files have the sizes its manifest records; ``hashes``: their SHA-256
    too (what ``coevo verify`` checks)."""
    found = Found()
    for folder in sorted(_run_folders(Path(root))):
        if not (folder / MANIFEST).exists():
            found.other.append(folder)
            continue
        manifest = read_json(folder / MANIFEST)
        if manifest is None or manifest.get("status") != "complete":
            found.damaged.append((folder, f"{MANIFEST} is unreadable"))
            continue
        try:
            config = load_yaml(folder / CONFIG)
        except (OSError, yaml.YAMLError, ValueError):
            found.damaged.append((folder, f"{CONFIG} is unreadable"))
            continue
        reason = damage(folder, manifest, hashes=hashes)
        if reason:
            found.damaged.append((folder, reason))
            continue
        found.complete.append(Run(folder, manifest, config))
    return found


def digest_counts(runs: Sequence[Run]) -> Counter:
    """How many runs each code digest made (None: a manifest that records none)."""
    return Counter(r.manifest.get("code_digest") for r in runs)


def digest_warning(runs: Sequence[Run]) -> str | None:
    """One line when the runs were made by more than one version of coevo's code."""
    counts = digest_counts(runs)
    if len(counts) < 2:
        return None
    parts = ", ".join(f"{n} by {d or 'unknown'}" for d, n in counts.most_common())
    return (
        f"these runs were made by {len(counts)} versions of coevo's code ({parts}); pick one "
        "with --digest DIGEST"
    )


def parse_where(items: Sequence[str]) -> list[tuple[str, str]]:
    """``KEY=VALUE`` filters (flattened config keys such as ``structure.search``, or the
    manifest's ``code_digest`` or ``coevo_version``); ResultsError for a malformed one."""
    out = []
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ResultsError(f"--where {item}: expected KEY=VALUE, e.g. structure.search=exact")
        out.append((key.strip(), value.strip()))
    return out


_MANIFEST_KEYS = ("code_digest", "coevo_version")
_MISSING = object()


def select(runs: Sequence[Run], where: Sequence[tuple[str, str]]) -> list[Run]:
    """The runs matching every ``(key, value)`` filter (values compared as override text)."""

    def value(run: Run, key: str) -> Any:
        if key in _MANIFEST_KEYS:
            return run.manifest.get(key)
        return flatten(run.config if isinstance(run.config, dict) else {}).get(key, _MISSING)

    for key, _ in where:
        if runs and all(value(r, key) is _MISSING for r in runs):
            known = sorted({k for r in runs for k in flatten(r.config or {})} | set(_MANIFEST_KEYS))
            raise ResultsError(f"--where {key}: no run has this key; keys: {', '.join(known)}")
    return [r for r in runs if all(format_value(value(r, k)) == v for k, v in where)]


def _run_folders(root: Path) -> Iterator[Path]:
    markers = {MANIFEST, FAILED, CONFIG}
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = [d for d in dirnames if not d.startswith(".") and d != "figures"]
        if markers.intersection(filenames):
            yield Path(dirpath)
            dirnames[:] = []


def load_champion(path: Path | str) -> dict:
    """The champion of a run: Q-tables, activity tables, V tables and learned structures."""
    data = read_json(Path(path) / CHAMPION)
    if data is None:
        raise ResultsError(f"{path} has no readable {CHAMPION}")
    return data
