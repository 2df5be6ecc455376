"""Run folders: their layout, durable writes, their state (the resume policy), their tables and
manifest, finding them below a root, and their locks (one writer a run folder)."""

from coevo.exports import lazy

__getattr__, __dir__ = lazy(
    "coevo.results",
    {
        **dict.fromkeys(("check_writable", "dump_yaml", "read_json"), "durable"),
        **dict.fromkeys(("write_atomic", "write_json", "write_text"), "durable"),
        **dict.fromkeys(("CHAMPION", "CONFIG", "FAILED", "MANIFEST", "TABLES"), "layout"),
        **dict.fromkeys(("run_dir", "table_file", "variant"), "layout"),
        **dict.fromkeys(("folder_hash", "status"), "state"),
        "IDENTITY": "tables",
        **dict.fromkeys(("Run", "find_runs", "walk_followed"), "tree"),
    },
)
