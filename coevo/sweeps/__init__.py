"""Sweeps: Hydra sweep overrides -> the runs (the product of the axes) -> a plan (every run
composed and placed before any work, the resume decision) -> joblib workers (loky, or dask)."""

from coevo.exports import lazy

__getattr__, __dir__ = lazy(
    "coevo.sweeps",
    {
        "check_scheduler": "workers",
        "execute": "workers",
        "MAX_RUNS": "grid",
        "desugar_seeds": "grid",
        "expand": "grid",
        "decide": "planning",
        "plan": "planning",
        "states_of": "planning",
    },
)
