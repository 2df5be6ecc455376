"""The re-evaluated best-so-far (``ga.assess``, docs/method.md §9): bookkeeping, not search, its
draws from the generation's ``assess`` stream, which nothing else reads."""

from __future__ import annotations

import numpy as np

from coevo.agent.structure import permutations
from coevo.config.schema import Mode, Search
from coevo.evolution.fitness import trial_fitness
from coevo.evolution.prior import inject_candidate, prior_structure
from coevo.lifetime import draw_lifetimes, evaluate


def assess(cfg, task, mask, structures, alpha, prior_table, one: np.random.Generator,
           q=None) -> float:  # fmt: skip
    """Mean trial fitness (eq 13) of one behaviour set (``mask``; or learned behaviours' frozen
    tables ``q`` (R, n, W, 2), §10) on ``ga.assess`` trials drawn from ``one``: with ``structures``
    (one a robot), or learning them from the generation's start (``prior_table``) as its trial."""
    g, st, sim = cfg.ga, cfg.structure, cfg.simulator
    rngs = dict.fromkeys(("world", "search", "ties", "explore"), one)  # in that order
    learn = st.mode == Mode.learned
    exact = st.search == Search.exact
    draws = draw_lifetimes(rngs, task, sim, g.assess, g.episodes, st.candidates, learn=learn,
                           exact=exact, epsilon=st.epsilon)  # fmt: skip
    start = None
    if prior_table is not None and learn:
        shape = (g.assess, task.robots, task.n, task.n)
        start = np.broadcast_to(st.prior_weight * prior_table, shape)
        if st.search == Search.stochastic:
            inject_candidate(draws.candidates, prior_structure(prior_table, permutations(task.n)))
    masks = np.repeat(np.asarray(mask)[None], g.assess, axis=0)
    frozen = {} if q is None else {"q": np.repeat(np.asarray(q)[None], g.assess, axis=0)}
    life = evaluate(task, sim, masks, draws, alpha, learn=learn, fixed=structures,
                    epsilon=st.epsilon, exact=exact, prior=start, **frozen)  # type: ignore[arg-type]  # fmt: skip
    return float(trial_fitness(life.episode_reward, g.fitness_episodes).mean())
