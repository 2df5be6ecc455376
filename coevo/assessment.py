"""The re-evaluated best-so-far (``ga.assess``, docs/method.md §9): bookkeeping, not search, its
draws from the generation's ``assess`` stream, which nothing else reads; the incumbent chosen by
``ga.incumbent`` ([`BestSoFar`][])."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from coevo.agent.structure import permutations
from coevo.config.schema import Config, Incumbent, Mode, Search
from coevo.evolution.fitness import trial_fitness
from coevo.evolution.prior import inject_candidate, prior_structure
from coevo.lifetime import draw_lifetimes, evaluate, learning_rule
from coevo.streams import stream
from coevo.tasks.contract import Task


def assess(cfg, task, mask, structures, alpha, prior_table, one: np.random.Generator,
           q=None, values=None) -> float:  # fmt: skip
    """Mean trial fitness (eq 13) of one behaviour set (``mask``; or learned behaviours' frozen
    tables ``q`` (R, n, W, 2), §10) on ``ga.assess`` trials drawn from ``one``: with ``structures``
    (one a robot), or learning them from the generation's start (``prior_table``) as its trial, or
    from the robots' own V (``values`` (R, n, n), learned behaviours, §10)."""
    g, st, sim = cfg.ga, cfg.structure, cfg.simulator
    rngs = dict.fromkeys(("world", "search", "ties", "explore"), one)  # in that order
    learn = st.mode == Mode.learned
    exact = st.search == Search.exact
    draws = draw_lifetimes(rngs, task, sim, g.assess, g.episodes, st.candidates, learn=learn,
                           exact=exact, epsilon=st.epsilon)  # fmt: skip
    start = None
    shape = (g.assess, task.robots, task.n, task.n)
    if values is not None and learn:  # each robot starts from its own V, in every trial
        start = np.broadcast_to(np.asarray(values), shape)
    elif prior_table is not None and learn:
        start = np.broadcast_to(st.prior_weight * prior_table, shape)
        if st.search == Search.stochastic:
            inject_candidate(draws.candidates, prior_structure(prior_table, permutations(task.n)))
    masks = np.repeat(np.asarray(mask)[None], g.assess, axis=0)
    frozen = {} if q is None else {"q": np.repeat(np.asarray(q)[None], g.assess, axis=0),
                                   "rule": learning_rule(task, sim, cfg.behaviours)}  # fmt: skip
    life = evaluate(task, sim, masks, draws, alpha, learn=learn, fixed=structures,
                    epsilon=st.epsilon, exact=exact, prior=start, **frozen)  # type: ignore[arg-type]  # fmt: skip
    return float(trial_fitness(life.episode_reward, g.fitness_episodes).mean())


@dataclass
class BestSoFar:
    """The incumbent of a run with ``ga.assess`` > 0 and its value ``best_so_far`` (§9).
    ``assessed_outside_budget``: the set with the highest mean on fresh trials so far, valued on
    as many more; ``best_trial``: the set of the best trial fitness seen in the budget so far (the
    first on a tie), valued on fresh trials when it changes, and nothing simulated otherwise."""

    cfg: Config
    task: Task
    alpha: np.ndarray  # the learning rates of an assessment's episodes
    chosen_by: float = -math.inf  # the incumbent's assessed mean, or its trial fitness
    value: float = -math.inf  # its value on trials of its own: best_so_far
    record: dict | None = None  # the champion's best_so_far

    def update(self, m: int, fitness, masks, final, start_table, members, q=None, values=None):
        """Generation ``m``'s ``assessed``, ``best_so_far`` and ``assess_robot_steps``, from its
        trial fitness (T,), masks, last structures (T, R), the tables its newborns started from,
        its members (T, n) and, for learned behaviours, the robots' tables q and V (§10)."""
        g, rule = self.cfg.ga, self.cfg.ga.incumbent
        best = int(np.argmax(fitness))  # the first on a tie
        one = stream(self.cfg.seed, "assess", m)  # every draw of its assessments
        args = (self.cfg, self.task, masks[best], final[best], self.alpha, start_table, one)
        own = {} if q is None else {"q": q[best], "values": values[best]}  # frozen q (§10)
        lifetimes, assessed = 0, math.nan
        if rule == Incumbent.best_trial:  # chosen in the budget; fresh trials only value it
            new = bool(fitness[best] > self.chosen_by)
            if new:
                chosen = float(fitness[best])
                assessed = value = assess(*args, **own)
                lifetimes = g.assess
        else:  # chosen by fresh trials outside the budget
            assessed = assess(*args, **own)
            lifetimes = g.assess
            new = assessed > self.chosen_by
            if new:  # a new incumbent: its value from draws of its own
                chosen, value = assessed, assess(*args, **own)
                lifetimes += g.assess
        if new:
            self.chosen_by, self.value = chosen, value
            how = {"fitness": chosen} if rule == Incumbent.best_trial else {"assessed": chosen}
            self.record = {"generation": m, "trial": best, "chosen_by": str(rule), **how,
                           "best_so_far": value, "structures": final[best].tolist(),
                           "individuals": members[best].tolist()}  # fmt: skip
            if q is not None:
                self.record["q"] = q[best].tolist()
        steps = lifetimes * g.episodes * self.task.robots * self.cfg.simulator.steps
        return {"assessed": assessed, "best_so_far": self.value, "assess_robot_steps": steps}

    def champion(self, perms: np.ndarray) -> dict | None:
        """The incumbent's record, its structures named (highest layer first)."""
        if self.record is None:
            return None
        out = dict(self.record)
        rows = perms[np.asarray(out.pop("structures"))]
        out["structures"] = [[self.task.behaviours[b] for b in row] for row in rows]
        return out
