"""The ranges and rules between keys the schema's types cannot express, checked before any work:
a one-line [`ConfigError`][coevo.errors.ConfigError] naming the key (the one the user set), its
value and what is allowed."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import asdict
from functools import reduce
from typing import Any

from coevo.config.schema import CASES, SEED_MAX, Config
from coevo.errors import ConfigError

AT_LEAST_1 = (lambda v: v >= 1, "must be >= 1")
PROBABILITY = (lambda v: 0 <= v <= 1, "a probability must be in [0, 1]")
UNIT = (lambda v: 0 < v <= 1, "must be in (0, 1]")
NON_NEGATIVE = (lambda v: v >= 0, "must be >= 0")
FRACTION = (lambda v: 0 <= v <= 1, "must be in [0, 1]")
RANGES: dict[str, tuple[Callable[[Any], bool], str]] = {
    "seed": (lambda v: 0 <= v <= SEED_MAX, f"must be in [0, {SEED_MAX}] (int64)"),
    "simulator.steps": AT_LEAST_1,
    "structure.candidates": AT_LEAST_1,
    "behaviours.alpha": FRACTION,
    "behaviours.epsilon": PROBABILITY,
    "behaviours.epsilon_decay": UNIT,
    "behaviours.discount": (lambda v: 0 <= v < 1, "must be in [0, 1)"),
    "structure.epsilon": FRACTION,
    "structure.alpha0": UNIT,
    "structure.alpha_decay": UNIT,
    "structure.prior_weight": NON_NEGATIVE,
    "ga.generations": AT_LEAST_1,
    "ga.population": (lambda v: v >= 2, "must be >= 2"),
    "ga.trials": AT_LEAST_1,
    "ga.episodes": AT_LEAST_1,
    "ga.p_crossover": PROBABILITY,
    "ga.p_hard": PROBABILITY,
    "ga.p_soft": PROBABILITY,
    "ga.soft_scale": NON_NEGATIVE,
    "ga.init_sigma": (lambda v: v > 0, "must be > 0"),
    "ga.credit_weight": FRACTION,
    "ga.mutation_off_after": NON_NEGATIVE,
    "ga.assess": NON_NEGATIVE,
    "ga.adapt.eta": UNIT,
    "ga.adapt.kappa": AT_LEAST_1,
    "ga.adapt.theta": NON_NEGATIVE,
    "ga.adapt.gamma": NON_NEGATIVE,
    "ga.adapt.l1": AT_LEAST_1,
}
# rules between two keys: (key, other, holds(key's value, other's), what is allowed for each)
PAIRS = (
    ("ga.fitness_episodes", "ga.episodes", lambda a, b: 1 <= a <= b,
     "must be in [1, ga.episodes={b}]", "must be >= ga.fitness_episodes={a}"),
    ("ga.elites", "ga.population", lambda a, b: 0 <= a < b,
     "must be in [0, ga.population={b})", "must be > ga.elites={a}"),
    ("ga.adapt.l2", "ga.adapt.l1", lambda a, b: a > b,
     "must be > ga.adapt.l1={b}", "must be < ga.adapt.l2={a}"),
)  # fmt: skip


def _get(cfg: Config, key: str) -> Any:
    return reduce(getattr, key.split("."), cfg)


def _fail(key: str, value: Any, allowed: str) -> None:
    raise ConfigError(f"{key}={value} is out of range: {allowed}")


def validate(cfg: Config, given: Iterable[str] = (), data: dict | None = None) -> None:
    """Raise ConfigError unless ``cfg`` can run. ``given``: the keys the user set (a rule between
    two keys names the one set); ``data``: the composed dict, to tell a deleted key."""
    from coevo.config.options import task_of

    given = set(given)
    if data is not None and (missing := _missing(asdict(cfg), data)):
        raise ConfigError(
            f"{missing} was deleted, but every key of the config is needed; set it instead "
            f"({missing}=...)"
        )
    for key, (ok, allowed) in RANGES.items():
        if not ok(_get(cfg, key)):
            _fail(key, _get(cfg, key), allowed)
    for key, other, holds, allowed, allowed_other in PAIRS:
        a, b = _get(cfg, key), _get(cfg, other)
        if not holds(a, b):
            if other in given and key not in given:  # name the key the user set
                _fail(other, b, allowed_other.format(a=a, b=b))
            _fail(key, a, allowed.format(a=a, b=b))
    case = CASES.get(cfg.case)
    kind, mode = cfg.behaviours.kind.value, cfg.structure.mode.value
    if case is not None and case != (kind, mode):
        meant = next((name for name, c in CASES.items() if c == (kind, mode)), "...")
        raise ConfigError(
            f"case={cfg.case} means behaviours.kind={case.behaviours} and structure.mode="
            f"{case.structure}, but the config has {kind} and {mode}; pick the case with "
            f"case={meant}"
        )
    task = task_of(cfg.simulator.name)
    if task.check is not None:
        try:
            task.check(cfg.simulator)
        except ValueError as exc:
            raise ConfigError(str(exc)) from None
    order = cfg.structure.order
    if order is not None and sorted(order) != sorted(task.behaviours):
        raise ConfigError(
            f"structure.order={list(order)} must list each behaviour once: "
            f"{', '.join(task.behaviours)}"
        )


def _missing(full: dict, given: dict, prefix: str = "") -> str | None:
    """The first key of ``full`` (a nested dict) absent from ``given``, dotted."""
    for key, value in full.items():
        if not isinstance(given, dict) or key not in given:
            return f"{prefix}{key}"
        if isinstance(value, dict) and (deeper := _missing(value, given[key], f"{prefix}{key}.")):
            return deeper
    return None
