"""One run of the method: the generation loop of the paper's Table 1 (docs/method.md §5), with
the alternatives of ``ga.method`` (§8), the evolved structure (§9) and learned behaviours (§10).
The run returns its tables; writing them is [`coevo.results`][]' job."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from coevo import tasks
from coevo.agent.behaviours import greedy_activity, hand_q_tables, percept_masks, stack_activity
from coevo.agent.structure import alpha_schedule, permutations, structure_index
from coevo.assessment import BestSoFar
from coevo.config.schema import Config, Credit, Kind, Method, Mode, Prior, Search, Tables
from coevo.evolution.fitness import (
    lifetime_credit,
    optimistic_fitness,
    share_fitness,
    trial_fitness,
)
from coevo.evolution.joint import breed_sets, draw_sets, set_fitness
from coevo.evolution.pools import Operators, breed, draw_trials, init_pools
from coevo.evolution.prior import inherited_prior, inject_candidate, prior_structure
from coevo.evolution.random_search import random_sets
from coevo.evolution.schedule import fitness_derivative, mutation_on, mutation_rate_step
from coevo.evolution.structures import (
    breed_structures,
    draw_structures,
    random_structures,
    selection,
    structure_rows,
)
from coevo.lifetime import draw_lifetimes, evaluate, learning_rule, prepare, set_threads
from coevo.run_tables import Columns, champion_of, generation_stats, names_of, trials_table
from coevo.streams import generation_streams, stream

GENERATION_COLUMNS = [
    "generation", "fitness_mean", "fitness_std", "fitness_best", "fitness_min", "fitness_median",
    "p_hard", "p_soft", "structure_mode", "structure_share", "seconds", "robot_steps_per_s",
]  # fmt: skip
# with ga.assess > 0 (docs/method.md §9), after the columns above
ASSESS_COLUMNS = ["assessed", "best_so_far", "assess_robot_steps"]


@dataclass
class RunResult:
    """The tables of one run (docs/results.md) as columns, so a run needs no pandas;
    [`generations`][], [`trials`][] and [`trajectory`][] give them as DataFrames."""

    tables: dict[str, Columns]  # "generations", "trials", "trajectory"
    champion: dict
    timings: dict = field(default_factory=dict)
    generations = property(lambda self: frame(self.tables["generations"]))
    trials = property(lambda self: frame(self.tables["trials"]))
    trajectory = property(lambda self: frame(self.tables["trajectory"]))


def frame(columns: Columns):
    """A table as a pandas DataFrame (a 2-D column becomes a column of 1-D arrays)."""
    import pandas as pd

    return pd.DataFrame({k: list(v) if np.ndim(v) == 2 else v for k, v in columns.items()})


def run(
    cfg: Config,
    *,
    threads: int | None = None,
    on_generation: Callable[[dict], None] | None = None,
    announce: Callable[[str], None] | None = None,
):
    """Run one experiment; ``on_generation(row)`` after every generation (``generation``,
    ``generations``, ``fitness_mean``, ``fitness_best``, ``p_hard``, ``p_soft``, ``seconds``,
    ``robot_steps_per_s``). The kernel is compiled (or loaded) first, outside the run's time
    (``announce(line)`` when it compiles)."""
    g, st, sim = cfg.ga, cfg.structure, cfg.simulator
    task = tasks.get(sim.name)
    compile_seconds = prepare(task, announce)
    started = time.perf_counter()
    if threads is not None:
        set_threads(threads)
    perms = permutations(task.n)
    states, state_of_percept = task.states(sim), task.state_of_percept(sim)
    width = max(states)
    evolve = cfg.behaviours.kind == Kind.evolved
    learned = cfg.behaviours.kind == Kind.learned  # docs/method.md §10: one long lifetime a team
    method = g.method if evolve else None  # ga.method: the hand behaviours are not searched
    breeds = method in (Method.esp, Method.joint)
    fixed = structure_index(task.index(st.order), perms)
    alpha = alpha_schedule(st.alpha0, st.alpha_decay, g.episodes)
    steps_per_generation = g.trials * g.episodes * task.robots * sim.steps
    names = names_of(task, perms)
    learn = st.mode == Mode.learned
    inherit = learn and st.prior == Prior.inherited and not learned  # docs/beyond.md
    tally = method == Method.esp and g.credit == Credit.lifetime  # needs the kernel's tally
    prior_table: np.ndarray | None = None  # the inherited table for the next generation
    evolved_structure = st.mode == Mode.evolved  # docs/method.md §9
    structure_pool = evolved_structure and method != Method.random  # random: fresh every trial

    pools = init_pools(stream(cfg.seed, "init"), g.population, states, g.init_sigma)
    spool = None
    if structure_pool:
        spool = random_structures(stream(cfg.seed, "structures"), g.population, task.n)
    best_so_far = BestSoFar(cfg, task, alpha) if g.assess > 0 else None  # docs/method.md §9
    hand = hand_q_tables(task.hand_activity(sim), states)
    rates = [g.p_hard, g.p_soft]  # the adaptive rates p_hard, p_soft (eq 27)
    fbar: list[float] = []
    rows: list[dict] = []
    history: dict[str, list[np.ndarray]] = {"members": [], "fitness": [], "final": [], "ep": []}
    if evolved_structure:
        history["structure_ind"] = []
    kernel_seconds = 0.0
    holders = 1 if cfg.behaviours.tables == Tables.team else task.robots  # a team's or a robot's
    shape_q = (g.trials, holders, task.n, width, 2)
    q_tables = np.zeros(shape_q) if learned else None  # each robot's behaviours (§10)
    rule = learning_rule(task, sim, cfg.behaviours) if learned else None  # bandit: None
    values = None  # the robots' V at the end of the last generation
    lifetime_alpha = alpha_schedule(st.alpha0, st.alpha_decay, g.generations * g.episodes)

    for m in range(1, g.generations + 1):
        t0 = time.perf_counter()
        rng = generation_streams(cfg.seed, m)
        members, tables = _behaviour_sets(method, pools, hand, rng, g, states)
        trial_structures = None  # (T,) the structure individual of each trial (§9)
        if evolved_structure:
            trial_structures, drawn = draw_structures(
                rng["structures"], spool, members, g.trials, g.sampling.value, method
            )
            fixed = np.repeat(structure_rows(drawn, perms)[:, None], task.robots, axis=1)
        activity = stack_activity([greedy_activity(q) for q in tables], width)  # eq (16)
        masks = percept_masks(activity, state_of_percept)
        exact = st.search == Search.exact
        beh = cfg.behaviours  # learned behaviours explore less from generation to generation (§10)
        explore = beh.epsilon * beh.epsilon_decay ** (m - 1) if learned else 0.0
        draws = draw_lifetimes(rng, task, sim, g.trials, g.episodes, st.candidates, learn=learn,
                               exact=exact, epsilon=st.epsilon,
                               behaviour_epsilon=explore)  # fmt: skip
        prior = None
        start_table = prior_table  # the table this generation's newborns start from
        if prior_table is not None:  # newborns start from the previous generation's tables
            shape = (g.trials, task.robots, task.n, task.n)
            prior = np.broadcast_to(st.prior_weight * prior_table, shape)
            if st.search == Search.stochastic:
                inject_candidate(draws.candidates, prior_structure(prior_table, perms))
        living = {}  # learned behaviours: the team lives on from where it was (§10)
        if learned:
            living = dict(q=q_tables, beta=beh.alpha, behaviour_epsilon=explore, rule=rule)
            if learn and values is not None:
                prior = values
        k0 = time.perf_counter()
        life = evaluate(
            task, sim, masks, draws,
            lifetime_alpha[(m - 1) * g.episodes : m * g.episodes] if learned else alpha,
            learn=learn, fixed=fixed, epsilon=st.epsilon, exact=exact, prior=prior,
            credit_window=g.fitness_episodes if tally else None, **living,
        )  # fmt: skip
        kernel_seconds += time.perf_counter() - k0
        q_tables, values = life.q, life.values
        fitness = trial_fitness(life.episode_reward, g.fitness_episodes)  # eq (13)
        if inherit:
            prior_table = inherited_prior(life.values, fitness)
        fbar.append(float(fitness.mean()))
        row = {"generation": m, "fitness_mean": fbar[-1], "fitness_best": float(fitness.max())}
        final = life.structures[:, -1, :]  # (T, R) structure of each robot's last episode
        done = (members, fitness, final, life.episode_reward, trial_structures)
        for key, value in zip(history, done, strict=False):  # structure_ind: evolved only (§9)
            history[key].append(value)
        # the rates that bred this population (row 1: the initial rates)
        bred = [r if mutation_on(m, g.mutation_off_after) else 0.0 for r in rates]
        row["p_hard"], row["p_soft"] = bred if breeds else (math.nan, math.nan)
        if structure_pool and not breeds:  # the structures alone breed: swap at p_hard (§9)
            row["p_hard"] = bred[0]

        if (breeds or structure_pool) and m < g.generations:
            if m >= g.adapt.l2 + 1:  # eqs (26), (27)
                a = g.adapt
                d = fitness_derivative(fbar, m, a.l1, a.l2)
                rates = [mutation_rate_step(p, d, a.eta, a.theta, a.kappa, a.gamma) for p in rates]
            p_hard, p_soft = rates if mutation_on(m + 1, g.mutation_off_after) else (0.0, 0.0)
            operators = Operators(
                g.elites, g.p_crossover, p_hard, p_soft, g.soft_scale, g.init_sigma
            )
            chosen = None
            if method == Method.joint:  # one pool of whole sets (docs/method.md §8)
                own = set_fitness(members[:, 0], fitness, g.population)
                if structure_pool:  # the structure is part of the set: the same parents
                    chosen = selection(own, rng["breed"], g.population - g.elites, g.p_crossover)
                pools = breed_sets(pools, own, rng["breed"], operators, chosen=chosen)
            elif breeds:
                credit = _credit(g, members, fitness, life)
                pools = [
                    breed(pool, credit[b], rng["breed"], operators) for b, pool in enumerate(pools)
                ]
            if structure_pool:  # eq (14) for the structures, then OX and swap mutation (§9)
                own = share_fitness(trial_structures, fitness, g.population)
                spool = breed_structures(spool, own, rng["structures"], operators, chosen=chosen)
        a0 = time.perf_counter()
        if best_so_far is not None:  # bookkeeping, not search: its own stream, its own steps
            row |= best_so_far.update(m, fitness, masks, final, start_table, members,
                                      *((q_tables, values) if learned else ()))  # fmt: skip
        row["seconds"] = a0 - t0  # the search's time (the assessment's is not)
        row["robot_steps_per_s"] = steps_per_generation / row["seconds"]
        rows.append(row)
        if on_generation is not None:
            on_generation({**row, "generations": g.generations})

    champion, trajectory = champion_of(cfg, task, names, tables, masks, members, fitness, life,
                                     q_tables, rule)  # fmt: skip
    if trial_structures is not None:
        champion["structure_individual"] = int(trial_structures[int(np.argmax(fitness))])
    if best_so_far is not None and (incumbent := best_so_far.champion(perms)) is not None:
        champion["best_so_far"] = incumbent
    timings = {
        "seconds": time.perf_counter() - started,
        "kernel_seconds": kernel_seconds,
        "robot_steps": g.generations * steps_per_generation,
        "compile_seconds": compile_seconds,
    }
    stats = generation_stats(np.stack(history["fitness"]), np.stack(history["final"]), names)
    columns = GENERATION_COLUMNS + (ASSESS_COLUMNS if g.assess > 0 else [])
    generations = {
        c: stats[c] if c in stats else np.array([row[c] for row in rows]) for c in columns
    }
    tables = {
        "generations": generations,
        "trials": trials_table(history, g.trials, task, names),
        "trajectory": trajectory,
    }
    return RunResult(tables, champion, timings)


def _credit(g, members: np.ndarray, fitness: np.ndarray, life) -> list[np.ndarray]:
    """Each pool's individual fitness (``ga.credit``): eq (14) on the trial fitness (``shared``), on
    each behaviour's blended lifetime credit (``lifetime``), or the best trial joined
    (``optimistic``)."""
    n = members.shape[1]
    if g.credit == Credit.optimistic:
        return [optimistic_fitness(members[:, b], fitness, g.population) for b in range(n)]
    if g.credit == Credit.lifetime:
        per = lifetime_credit(fitness, life.credit_sum, life.credit_steps, g.credit_weight)
        return [share_fitness(members[:, b], per[:, b], g.population) for b in range(n)]
    return [share_fitness(members[:, b], fitness, g.population) for b in range(n)]  # eq (14)


def _behaviour_sets(method, pools, hand, rng, g, states) -> tuple[np.ndarray, list]:
    """Each trial's behaviour set: the individual drawn from each pool ``(T, n)`` and the Q-tables
    ``[(T, states_b, 2)]``. ``esp``: one draw per pool; ``joint``: one individual (whole set) per
    trial; ``random``: fresh sets from the generation's ``init`` stream (trial t takes set t);
    with no method (the hand-designed behaviours), the hand set (members -1)."""
    if method is None:
        members = np.full((g.trials, len(hand)), -1, dtype=np.int64)
        return members, [np.broadcast_to(q, (g.trials, *q.shape)) for q in hand]
    if method == Method.random:
        return random_sets(rng["init"], g.trials, states, g.init_sigma)
    draw = draw_sets if method == Method.joint else draw_trials
    members = draw(rng["draws"], g.trials, g.population, len(pools), g.sampling.value)
    return members, [pool[members[:, b]] for b, pool in enumerate(pools)]
