"""Sweeps: Hydra sweep overrides -> the runs (the product of the axes) -> a plan (every run
composed and placed before any work, the resume decision) -> joblib workers (loky, or dask)."""

from coevo.exports import lazy

__getattr__, __dir__ = lazy(
    "coevo.sweeps",
    {
        **dict.fromkeys(("check_scheduler", "execute"), "workers"),
        **dict.fromkeys(("MAX_RUNS", "desugar_seeds", "expand"), "grid"),
        **dict.fromkeys(("decide", "plan", "states_of"), "planning"),
    },
)
