"""Run folders: their layout, durable writes, their state, their tables and finding them.

- :mod:`~coevo.results.layout`: folder and file names, the variant segment, the staging area;
- :mod:`~coevo.results.durable`: atomic, flushed writes and the folder swap;
- :mod:`~coevo.results.state`: what a folder holds and what is done with it (the resume policy);
- :mod:`~coevo.results.tables`: the tables as Parquet with the run's identity, the manifest;
- :mod:`~coevo.results.tree`: the run folders below a root;
- :mod:`~coevo.results.lock`: one writer a run folder.
"""

from coevo.results.durable import (
    check_writable,
    disk_full,
    dump_yaml,
    load_yaml,
    read_json,
    write_atomic,
    write_json,
    write_text,
)
from coevo.results.layout import (
    CHAMPION,
    CONFIG,
    FAILED,
    MANIFEST,
    OVERRIDES,
    TABLES,
    run_dir,
    table_file,
    variant,
)
from coevo.results.state import REDO, REFUSE, explain, folder_hash, status
from coevo.results.tables import IDENTITY, Identity, identity
from coevo.results.tree import Found, Run, find_runs, load_champion

__all__ = [
    "CHAMPION", "CONFIG", "FAILED", "IDENTITY", "MANIFEST", "OVERRIDES", "REDO", "REFUSE", "TABLES",
    "Found", "Identity", "Run", "check_writable", "disk_full", "dump_yaml", "explain",
    "find_runs", "folder_hash", "identity", "load_champion", "load_yaml", "read_json", "run_dir",
    "status", "table_file", "variant", "write_atomic", "write_json", "write_text",
]  # fmt: skip
