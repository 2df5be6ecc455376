"""Run folders: their layout, durable writes, their state, their tables and finding them.

- [`layout`][coevo.results.layout]: folder and file names, the variant segment, the staging area;
- [`durable`][coevo.results.durable]: atomic, flushed writes and the folder swap;
- [`state`][coevo.results.state]: what a folder holds and what is done with it (the resume policy);
- [`tables`][coevo.results.tables]: the tables as Parquet with the run's identity, the manifest;
- [`tree`][coevo.results.tree]: the run folders below a root;
- [`lock`][coevo.results.lock]: one writer a run folder.
"""

from coevo.exports import lazy

__getattr__, __dir__ = lazy(
    "coevo.results",
    {
        "check_writable": "durable",
        "disk_full": "durable",
        "dump_yaml": "durable",
        "load_yaml": "durable",
        "read_json": "durable",
        "write_atomic": "durable",
        "write_json": "durable",
        "write_text": "durable",
        "CHAMPION": "layout",
        "CONFIG": "layout",
        "FAILED": "layout",
        "MANIFEST": "layout",
        "OVERRIDES": "layout",
        "TABLES": "layout",
        "run_dir": "layout",
        "table_file": "layout",
        "variant": "layout",
        "REDO": "state",
        "REFUSE": "state",
        "explain": "state",
        "folder_hash": "state",
        "status": "state",
        "IDENTITY": "tables",
        "Identity": "tables",
        "identity": "tables",
        "Found": "tree",
        "Run": "tree",
        "find_runs": "tree",
        "load_champion": "tree",
        "walk_followed": "tree",
    },
)
