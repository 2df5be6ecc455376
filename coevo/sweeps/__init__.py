"""Sweeps: Hydra sweep overrides -> runs -> joblib workers (loky here, dask on a cluster).

- [`grid`][coevo.sweeps.grid]: the cartesian product of the axes (pure);
- [`planning`][coevo.sweeps.planning]: every run composed and placed before any work; the resume
  decision;
- [`workers`][coevo.sweeps.workers]: the runs sent to the workers, their outcomes.
"""

from coevo.exports import lazy

__getattr__, __dir__ = lazy(
    "coevo.sweeps",
    {
        "Outcome": "workers",
        "check_scheduler": "workers",
        "execute": "workers",
        "threads_per_worker": "workers",
        "worker": "workers",
        "MAX_RUNS": "grid",
        "desugar_seeds": "grid",
        "expand": "grid",
        "decide": "planning",
        "plan": "planning",
        "states_of": "planning",
    },
)
