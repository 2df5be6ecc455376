"""Sweeps: Hydra sweep overrides -> runs -> joblib workers (loky here, dask on a cluster).

- :mod:`~coevo.sweep.expand`: the cartesian product of the axes (pure);
- :mod:`~coevo.sweep.plan`: every run composed and placed before any work; the resume decision;
- :mod:`~coevo.sweep.execute`: the runs sent to the workers, their outcomes.
"""

from coevo.sweep.execute import Outcome, check_scheduler, execute, threads_per_worker, worker
from coevo.sweep.expand import MAX_RUNS, desugar_seeds, expand
from coevo.sweep.plan import decide, plan, states_of

__all__ = [
    "MAX_RUNS", "Outcome", "check_scheduler", "decide", "desugar_seeds", "execute", "expand",
    "plan", "states_of", "threads_per_worker", "worker",
]  # fmt: skip
