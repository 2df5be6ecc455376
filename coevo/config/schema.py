"""The config schema: every key, its type and its default (the paper's Table 5, the choices it
leaves open settled as ``docs/method.md`` says), in one place; ``conf/`` only picks group options.
[`CASES`][] is the one definition of the cases."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import NamedTuple

from coevo.tasks.contract import SimulatorConf

SEED_MAX = 2**63 - 1  # seeds are stored as int64


class Kind(StrEnum):
    """Where a run's behaviours come from (``behaviours.kind``)."""

    evolved = "evolved"  # co-evolved Q-tables, one genetic pool per kind (Section III)
    hand = "hand"  # the hand-designed behaviours (Table 2)
    learned = "learned"  # each robot learns its behaviours' tables in its lifetime (§10)


class Rule(StrEnum):
    """How learned behaviours learn (``behaviours.rule``, docs/method.md §10)."""

    bandit = "bandit"  # each state's choice a two-armed bandit on the robot's reward, no discount
    q_learning = "q_learning"  # Q-learning, each behaviour its own reward and applicability ([8])


class Tables(StrEnum):
    """Whose learned behaviours' tables (``behaviours.tables``, docs/method.md §10)."""

    robot = "robot"  # each robot its own tables
    team = "team"  # the robots of a team share one table a behaviour


class Mode(StrEnum):
    """How a robot's structure is made (``structure.mode``)."""

    learned = "learned"  # Zero-Order learning during the lifetime (Section II)
    fixed = "fixed"  # the fixed structure ``structure.order``
    evolved = "evolved"  # inherited: a genetic pool of structures, one drawn a trial (§9)


class Search(StrEnum):
    stochastic = "stochastic"  # the best of K random structures (the paper)
    exact = "exact"  # the optimum of eq (8)


class Sampling(StrEnum):
    random = "random"  # uniform with replacement (the paper)
    balanced = "balanced"  # every individual joins trials // population trials


class Credit(StrEnum):
    shared = "shared"  # eq (14): every behaviour of a trial gets the trial's fitness
    lifetime = "lifetime"  # blended with the rewards received while the behaviour controlled
    optimistic = "optimistic"  # an individual's fitness is the best trial it joined


class Method(StrEnum):
    """How the behaviours are searched (``ga.method``, docs/method.md §8)."""

    esp = "esp"  # one pool per behaviour kind, ESP-style co-evolution (Section III, the paper)
    joint = "joint"  # one pool of whole behaviour sets, bred with the same operators
    random = "random"  # fresh random behaviour sets ~ N(0, init_sigma^2) every trial, no breeding


class Incumbent(StrEnum):
    """How the best-so-far incumbent is chosen (``ga.incumbent``, docs/method.md §9)."""

    # the best set by its re-evaluation on ga.assess fresh trials, outside the run's budget
    assessed_outside_budget = "assessed_outside_budget"
    # the set of the best trial fitness (eq 13) the search saw in its budget
    best_trial = "best_trial"


class Prior(StrEnum):
    none = "none"  # every newborn robot starts with V = 0 (the paper)
    inherited = "inherited"  # newborns start from the previous generation's best learned V


@dataclass
class BehavioursConf:
    kind: Kind = Kind.evolved  # evolved Q-tables, the hand-designed Table 2, or learned (§10)
    alpha: float = 0.1  # learned: each behaviour's learning rate, Q += alpha * (target - Q)
    epsilon: float = 0.1  # learned: a behaviour's chance to explore (acting or not at even odds)
    epsilon_decay: float = 1.0  # learned: generation m explores with epsilon * decay ** (m - 1)
    rule: Rule = Rule.bandit  # learned: the bandit on the robot's reward, or q_learning (§10)
    discount: float = 0.9  # learned, q_learning: gamma, the target r_b + gamma * max Q_b(s', .)
    tables: Tables = Tables.robot  # learned: each robot its own tables, or one shared by a team


@dataclass
class StructureConf:
    mode: Mode = Mode.learned  # learned (Zero-Order, eq 12), fixed (`order`) or evolved (a pool)
    search: Search = Search.stochastic  # the per-episode structure choice (eq 4, 8)
    candidates: int = 20  # K, structures drawn per episode by the stochastic search
    epsilon: float = 0.0  # probability of a uniformly random structure in an episode
    alpha0: float = 0.1  # learning rate: alpha_e = alpha0 * alpha_decay ** e (Table 5)
    alpha_decay: float = 0.99
    order: list[str] | None = None  # the fixed structure, highest first; None: the task's hand one
    prior: Prior = Prior.none  # newborns' initial V: zeros, or inherited (Beyond the paper)
    prior_weight: float = 1.0  # inherited: V0 = prior_weight * the inherited table


@dataclass
class AdaptConf:
    """Mutation-rate adaptation (eqs 26, 27)."""

    eta: float = 0.95  # decrease factor
    theta: float = 0.2  # degradation threshold
    kappa: float = 1.06  # increase factor
    gamma: float = 0.01  # stagnation threshold
    l1: int = 5  # filter windows of eq (26)
    l2: int = 9


@dataclass
class GAConf:
    """Co-evolution (Section III, Table 5)."""

    method: Method = Method.esp  # esp (the paper), joint (one pool of whole sets) or random search
    generations: int = 40
    population: int = 20  # individuals per behaviour pool
    trials: int = 100  # trials per generation (N)
    episodes: int = 20  # the lifetime of a trial
    fitness_episodes: int = 6  # trial fitness: mean reward per step of the last K episodes (eq 13)
    elites: int = 2  # best individuals of each pool copied unchanged
    p_crossover: float = 0.8  # eq (19)
    p_hard: float = 0.2  # initial hard-mutation rate (eq 17)
    p_soft: float = 0.5  # initial soft-mutation rate (eq 18)
    soft_scale: float = 0.1  # soft mutation: sigma = soft_scale * ||Q||_F (eq 18)
    init_sigma: float = 1.0  # initial and hard-mutation tables ~ N(0, init_sigma^2)
    sampling: Sampling = Sampling.random  # how trials draw individuals from the pools
    mutation_off_after: int = 34  # last generation bred with mutation
    credit: Credit = Credit.shared  # per-behaviour fitness: shared (eq 14), lifetime, optimistic
    credit_weight: float = 0.5  # lifetime: weight of the behaviour's own rewards in its credit
    # (docs/method.md §9: the re-evaluation's trials are not counted in the search's steps)
    assess: int = 0  # fresh trials re-evaluating each generation's best set (0: off): best_so_far
    # ga.assess > 0: the incumbent is the best re-evaluated set (assessed_outside_budget: fresh
    # trials choose it) or the set of the best trial so far (best_trial: fresh trials only value it)
    incumbent: Incumbent = Incumbent.assessed_outside_budget  # what picks the best-so-far set (§9)
    adapt: AdaptConf = field(default_factory=AdaptConf)


@dataclass
class Config:
    """A run: its seed, its case, the task and the method's settings."""

    seed: int = 0  # the run's seed: every random stream derives from it
    case: str = "evolve_learn"  # set by the case group
    # the task's parameters: the simulator group puts its own SimulatorConf subclass here
    simulator: SimulatorConf = field(default_factory=SimulatorConf)
    behaviours: BehavioursConf = field(default_factory=BehavioursConf)
    structure: StructureConf = field(default_factory=StructureConf)
    ga: GAConf = field(default_factory=GAConf)


class Case(NamedTuple):
    """A case: the option of the ``behaviours`` group and of the ``structure`` group it picks."""

    behaviours: str
    structure: str


# The paper's four cases, in the order of its Fig. 3 (1-4): what a sweep runs when it names none.
PAPER_CASES = {
    "evolve_learn": Case("evolved", "learned"),
    "evolve_fixed": Case("evolved", "fixed"),
    "hand_learn": Case("hand", "learned"),
    "hand_fixed": Case("hand", "fixed"),
}
# Every case: the paper's, then those with an evolved structure (docs/method.md §9) and those
# with learned behaviours (§10).
CASES = {
    **PAPER_CASES,
    "evolve_evolve": Case("evolved", "evolved"),
    "hand_evolve": Case("hand", "evolved"),
    # behaviours learned in the lifetime, no evolution (docs/method.md §10)
    "learn_fixed": Case("learned", "fixed"),
    "learn_learn": Case("learned", "learned"),
}
