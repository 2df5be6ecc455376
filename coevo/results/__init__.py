"""Run folders: their layout, durable writes, their state (the resume policy), their tables and
manifest, finding them below a root, and their locks (one writer a run folder)."""

from coevo.exports import lazy

__getattr__, __dir__ = lazy(
    "coevo.results",
    {
        "check_writable": "durable",
        "dump_yaml": "durable",
        "read_json": "durable",
        "write_atomic": "durable",
        "write_json": "durable",
        "write_text": "durable",
        "CHAMPION": "layout",
        "CONFIG": "layout",
        "FAILED": "layout",
        "MANIFEST": "layout",
        "TABLES": "layout",
        "run_dir": "layout",
        "table_file": "layout",
        "variant": "layout",
        "folder_hash": "state",
        "status": "state",
        "IDENTITY": "tables",
        "Run": "tree",
        "find_runs": "tree",
        "walk_followed": "tree",
    },
)
