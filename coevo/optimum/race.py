"""The racing screen of the ceiling (docs/optimum.md, "The ceiling"): every candidate on the
screen's first trials, and only those that can still make the refine stage on the rest.

The exhaustive screen gives every candidate all S common trials and keeps the ``keep`` best
means. The race gives them in rounds: after the first ``t`` trials (each of ``Race.rounds``) it
drops a candidate whose mean is more than ``delta_t = z * sigma * sqrt((S - t) / (S * t))``
below the ``keep``-th best mean so far. ``sqrt((S - t) / (S * t))`` is the standard deviation,
in units of the trial spread ``sigma``, of what the remaining ``S - t`` trials can still move a
mean of ``t`` trials to the mean of all S; ``sigma`` is the median trial spread, over all S trials,
of the ``keep`` best so far (a pilot: they are given every trial at once). The survivors' means
over all S trials are those of the exhaustive screen, bit for bit (the same trials), so the race
keeps the exhaustive screen's best ``keep`` whenever none of them was dropped early."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from coevo.errors import OptimumError

# evaluate(rows, lo, hi, label): the fitness ``(len(rows), hi - lo)`` of candidates ``rows`` on
# screen trials lo .. hi-1; ``label`` names the round (for a progress bar)
Evaluate = Callable[[np.ndarray, int, int, str], np.ndarray]


@dataclass(frozen=True)
class Race:
    """When the racing screen cuts, and how cautiously; ``rounds=()``: the exhaustive screen."""

    rounds: tuple[int, ...] = (1, 2, 4)  # screen trials after which it cuts
    z: float = 4.0  # a candidate is dropped z standard deviations below the cut

    def check(self, trials: int) -> None:
        r = self.rounds
        if any(t < 1 for t in r) or list(r) != sorted(set(r)) or (r and r[-1] >= trials):
            raise OptimumError(
                f"--race-rounds {','.join(map(str, r))} is out of range: increasing trial counts "
                f"from 1 to below --screen-trials {trials}, or none"
            )
        if not self.z > 0:
            raise OptimumError(f"--race-z {self.z} is out of range: must be > 0")


def margin(z: float, sigma: float, t: int, trials: int) -> float:
    """``delta_t``: how far below the cut a mean of ``t`` of ``trials`` trials may lie."""
    return z * sigma * math.sqrt((trials - t) / (trials * t))


def race(evaluate: Evaluate, n: int, trials: int, keep: int, rule: Race):
    """Race ``n`` candidates over ``trials`` screen trials: (the survivors ``(m,)``, their fitness
    on every trial ``(m, trials)``, a log of each cut, the lifetimes simulated)."""
    alive = np.arange(n, dtype=np.int64)
    values = np.full((n, trials), np.nan)
    done = np.zeros(n, dtype=np.int64)  # trials given to each candidate so far
    log: list[dict] = []
    spent = 0

    def give(rows: np.ndarray, upto: int, label: str) -> None:
        nonlocal spent
        for lo in np.unique(done[rows]):
            if lo >= upto:
                continue
            group = rows[done[rows] == lo]
            values[group, lo:upto] = evaluate(group, int(lo), upto, label)
            done[group] = upto
            spent += group.size * (upto - int(lo))

    for t in rule.rounds:
        give(alive, t, f"screen {t}")
        means = values[alive, :t].mean(axis=1)
        order = np.argsort(-means, kind="stable")
        leaders = alive[order[: min(keep, alive.size)]]
        give(leaders, trials, "pilot")  # the pilot of the spread
        sigma = float(np.median(values[leaders].std(axis=1, ddof=1)))
        cut = float(means[order[min(keep, alive.size) - 1]])
        delta = margin(rule.z, sigma, t, trials)
        before = alive.size
        alive = alive[means >= cut - delta]
        log.append({"trials": t, "before": int(before), "after": int(alive.size),
                    "cut": cut, "sigma": sigma, "delta": delta})  # fmt: skip
    give(alive, trials, f"screen {trials}")
    return alive, values[alive], log, spent
