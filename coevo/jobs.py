"""One job: a config becomes a run folder. The single code path of ``coevo run`` and of every
sweep worker."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from coevo import results
from coevo.config import config_hash, to_config


@dataclass
class Job:
    """A composed, validated run: plain config dict, the overrides that made it, its folder."""

    config: dict
    overrides: list[str]
    path: Path

    @property
    def hash(self) -> str:
        return config_hash(self.config)

    @property
    def label(self) -> str:
        return " ".join(self.overrides) or "(defaults)"


def make_job(config: dict, overrides: Sequence[str], out: Path | str) -> Job:
    path = results.run_dir(out, config["case"], config["seed"], overrides)
    return Job(config, list(overrides), path)


def execute(job: Job, *, threads: int | None = None, on_generation=None) -> dict:
    """Run ``job`` and write its folder; returns the manifest. The folder is claimed first (config
    written, any earlier manifest removed), so an interrupted job leaves an incomplete folder."""
    from coevo.experiment import run

    cfg = to_config(job.config)
    results.prepare(job.path, job.config, job.overrides)
    result = run(cfg, threads=threads, on_generation=on_generation)
    return results.write_run(job.path, result, job.config, job.hash, job.overrides)
