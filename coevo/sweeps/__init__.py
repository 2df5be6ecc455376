"""Sweeps: Hydra sweep overrides -> runs -> joblib workers (loky here, dask on a cluster).

- :mod:`~coevo.sweeps.expand`: the cartesian product of the axes (pure);
- :mod:`~coevo.sweeps.plan`: every run composed and placed before any work; the resume decision;
- :mod:`~coevo.sweeps.execute`: the runs sent to the workers, their outcomes.
"""

from coevo.sweeps.execute import Outcome, check_scheduler, execute, threads_per_worker, worker
from coevo.sweeps.expand import MAX_RUNS, desugar_seeds, expand
from coevo.sweeps.plan import decide, plan, states_of

__all__ = [
    "MAX_RUNS", "Outcome", "check_scheduler", "decide", "desugar_seeds", "execute", "expand",
    "plan", "states_of", "threads_per_worker", "worker",
]  # fmt: skip
