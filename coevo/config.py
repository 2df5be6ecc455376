"""The experiment's configuration: a typed schema, Hydra composition over ``conf/`` and the semantic
checks that run before any work starts.

The schema (the dataclasses below) is registered in Hydra's ConfigStore as ``coevo_schema`` and is
the first entry of ``conf/config.yaml``'s defaults list, so an unknown key or a wrong type is caught
while composing; ranges and cross-field rules are checked by :func:`validate`. Every failure becomes
a :class:`ConfigError` whose message is one line naming what is wrong and what is allowed."""

from __future__ import annotations

import hashlib
import json
import re
import sys
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field, fields, is_dataclass
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Any, get_args, get_origin, get_type_hints

from coevo.conf_files import ConfigError, conf_dir, groups  # noqa: F401  (re-exported)
from coevo.tasks.contract import SimulatorConf
from coevo.tasks.lifting import HAND_ORDER as _LIFTING_ORDER

if TYPE_CHECKING:  # OmegaConf is imported where it is used: a run from the cache needs none
    from omegaconf import DictConfig

HAND_ORDER = list(_LIFTING_ORDER)  # the paper's hand structure (lifting), highest first
# The paper's four cases (Fig. 3): case -> (behaviours.kind, structure.mode).
CASES = {
    "evolve_learn": ("evolved", "learned"),
    "evolve_fixed": ("evolved", "fixed"),
    "hand_learn": ("hand", "learned"),
    "hand_fixed": ("hand", "fixed"),
}


class Kind(StrEnum):
    evolved = "evolved"
    hand = "hand"


class Mode(StrEnum):
    learned = "learned"
    fixed = "fixed"


class Search(StrEnum):
    stochastic = "stochastic"
    exact = "exact"


class Sampling(StrEnum):
    random = "random"
    balanced = "balanced"


class Credit(StrEnum):
    shared = "shared"  # eq (14): every behaviour of a trial gets the trial's fitness
    lifetime = "lifetime"  # blended with the rewards received while the behaviour controlled
    optimistic = "optimistic"  # an individual's fitness is the best trial it joined


class Prior(StrEnum):
    none = "none"  # every newborn robot starts with V = 0 (the paper)
    inherited = "inherited"  # newborns start from the previous generation's best learned V


@dataclass
class BehavioursConf:
    kind: Kind = Kind.evolved  # evolved Q-tables, or the hand-designed Table 2


@dataclass
class StructureConf:
    mode: Mode = Mode.learned  # learned (Zero-Order, eq 12) or fixed (`order`)
    search: Search = Search.stochastic  # per-episode structure choice
    candidates: int = 20  # K for the stochastic search
    epsilon: float = 0.0  # epsilon-greedy exploration
    alpha0: float = 0.1  # alpha_e = alpha0 * alpha_decay ** e
    alpha_decay: float = 0.99
    order: list[str] | None = None  # the fixed structure, highest first; None: the task's hand one
    prior: Prior = Prior.none  # newborns' initial V: zero, or inherited (README, Beyond the paper)
    prior_weight: float = 1.0  # inherited: V0 = prior_weight * the inherited table


@dataclass
class AdaptConf:
    eta: float = 0.95  # decrease factor (eq 27)
    theta: float = 0.2  # degradation threshold
    kappa: float = 1.06  # increase factor
    gamma: float = 0.01  # stagnation threshold
    l1: int = 5  # filter windows of eq 26
    l2: int = 9


@dataclass
class GAConf:
    generations: int = 40
    population: int = 20  # individuals per pool
    trials: int = 100  # trials per generation
    episodes: int = 20  # lifetime of a trial
    fitness_episodes: int = 6  # fitness window (eq 13)
    elites: int = 2
    p_crossover: float = 0.8  # eq 19
    p_hard: float = 0.2  # eq 17, initial rate
    p_soft: float = 0.5  # eq 18, initial rate
    soft_scale: float = 0.1  # sigma = soft_scale * ||Q||_F (eq 18)
    init_sigma: float = 1.0  # N(0, init_sigma^2) initial and hard-mutation tables
    sampling: Sampling = Sampling.random  # trial draws
    mutation_off_after: int = 34  # last generation bred with mutation
    credit: Credit = Credit.shared  # per-behaviour fitness: shared (eq 14), lifetime, optimistic
    credit_weight: float = 0.5  # lifetime: weight of the behaviour's own rewards in its credit
    adapt: AdaptConf = field(default_factory=AdaptConf)


@dataclass
class Config:
    seed: int = 0
    case: str = "evolve_learn"
    # a task's parameters: the simulator group merges a SimulatorConf subclass in (coevo.tasks)
    simulator: SimulatorConf = field(default_factory=SimulatorConf)
    behaviours: BehavioursConf = field(default_factory=BehavioursConf)
    structure: StructureConf = field(default_factory=StructureConf)
    ga: GAConf = field(default_factory=GAConf)


_registered: set[str] = set()


def _register_schema() -> None:
    """Store the schema, and every task's parameters as ``simulator/<name>_schema`` (the base of
    ``conf/simulator/<name>.yaml``) and, for a task with no such file, as ``simulator/<name>``."""
    from hydra.core.config_store import ConfigStore

    from coevo import tasks

    store = ConfigStore.instance()
    if "" not in _registered:
        store.store(name="coevo_schema", node=Config)
        _registered.add("")
    files = {p.stem for p in (conf_dir() / "simulator").glob("*.yaml")}
    for name in tasks.names():
        if name in _registered:
            continue
        try:
            params = tasks.get(name).params
        except tasks.TaskError:
            continue  # reported when the task is asked for
        store.store(group="simulator", name=f"{name}_schema", node=params)
        if name not in files:
            store.store(group="simulator", name=name, node=params)
        _registered.add(name)


def compose(overrides: Sequence[str] = ()) -> DictConfig:
    """Compose and validate one config from Hydra overrides (``key=value``, ``group=option``)."""
    return compose_many([overrides])[0]


def compose_many(override_lists: Iterable[Sequence[str]]) -> list[DictConfig]:
    """Compose and validate several configs with one Hydra initialisation."""
    return _compose(override_lists, defaults=False)[0]


def compose_with_defaults(
    override_lists: Iterable[Sequence[str]], plain: bool = False
) -> tuple[list, dict[tuple[str, str], dict]]:
    """:func:`compose_many`, and in the same Hydra initialisation (it costs a third of a
    second) the default config, as a plain dict, of every (case, task) among them. With
    ``plain`` the configs are plain dicts too (from the cache, without importing OmegaConf)."""
    return _compose(override_lists, defaults=True, plain=plain)


_CASE_ONLY = {"case", "simulator", "seed"}


def _key_of(override: str) -> str:
    """The key an override sets (``+``/``~`` forms included: they count as other keys)."""
    return override.split("=", 1)[0]


SEED_MAX = 2**63 - 1  # seeds are stored as int64


def check_keys(overrides: Sequence[str]) -> None:
    """ConfigError for an override of Hydra's own settings: coevo composes configs with Hydra's
    Compose API only, so ``hydra.*`` keys and groups would be accepted and do nothing."""
    for o in overrides:
        key = _key_of(o).lstrip("+~")
        if key == "hydra" or key.startswith(("hydra.", "hydra/")):
            raise ConfigError(
                f"'{o}': coevo uses Hydra to compose configs only, so hydra settings have no "
                "effect; the results folder is --out"
            )


def _compose(
    override_lists: Iterable[Sequence[str]], defaults: bool, plain: bool = False
) -> tuple[list, dict[tuple[str, str], dict]]:
    override_lists = [list(o) for o in override_lists]
    for overrides in override_lists:
        check_keys(overrides)
    cached = _cached(override_lists, defaults, plain)
    if cached is not None:  # every composition made before by the same configs and code
        return cached
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    _register_schema()
    GlobalHydra.instance().clear()
    out: list[DictConfig] = []
    made: dict[tuple[str, str], dict] = {}

    def one(overrides: list[str]) -> DictConfig:
        try:
            cfg = hydra_compose(config_name="config", overrides=overrides)
            # resolving interpolations (${...}) happens here, and can fail here too
            _task_defaults(cfg)
            validate(cfg, given={o.split("=", 1)[0].lstrip("+~") for o in overrides})
        except ConfigError:
            raise
        except Exception as exc:  # Hydra and OmegaConf errors: report the cause in one line
            raise ConfigError(_explain(exc, overrides)) from None
        return cfg

    with initialize_config_dir(config_dir=str(conf_dir()), version_base="1.3", job_name="coevo"):
        for overrides in override_lists:
            cfg = one(list(overrides))
            out.append(cfg)
            if defaults and all(_key_of(o) in _CASE_ONLY for o in overrides):
                # only case, task and seed set: this is its case's default config (the seed
                # is no part of a run's variant), no need to compose it again
                made.setdefault((str(cfg.case), str(cfg.simulator.name)), to_dict(cfg))
        if defaults:
            for key in sorted({(str(c.case), str(c.simulator.name)) for c in out} - set(made)):
                made[key] = to_dict(one([f"case={key[0]}", f"simulator={key[1]}"]))
    GlobalHydra.instance().clear()
    _store(override_lists, out, made)
    return ([to_dict(c) for c in out] if plain else out), made


# --------------------------------------------------------------------------- composition cache
# A Hydra composition costs 0.07-0.1 s, and its import and initialisation 0.25 s more: most of a
# ``--cfg``, ``--dry-run`` or short run. A composition that involves no interpolation is a pure
# function of its overrides, the conf/ files, this module and the tasks' parameter classes, so it
# is kept in coevo's cache folder under a hash of all of them and read back as a plain config.
# COEVO_COMPOSE_CACHE=0 turns it off.


def _cache_folder() -> Path:
    import os

    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "coevo" / "compose"


_SOURCES: str | None = None


def _sources() -> str:
    """A hash of everything a composition depends on but its overrides."""
    global _SOURCES
    if _SOURCES is None:
        import sys
        from importlib.metadata import version

        from coevo import __version__, tasks

        h = hashlib.sha256(__version__.encode())
        for dist in ("hydra-core", "omegaconf"):  # their upgrades may compose differently
            h.update(version(dist).encode())
        root = conf_dir()
        for f in sorted(root.rglob("*.yaml")):
            h.update(f.relative_to(root).as_posix().encode() + b"\0" + f.read_bytes())
        files = {Path(__file__)}
        for name in tasks.names():
            try:
                params = tasks.get(name).params
            except tasks.TaskError:
                continue
            files.add(Path(sys.modules[params.__module__].__file__ or ""))
            h.update(name.encode())
        for f in sorted(files):
            h.update(f.read_bytes() if f.is_file() else str(f).encode())
        _SOURCES = h.hexdigest()
    return _SOURCES


def _entry(overrides: Sequence[str]) -> Path | None:
    import os

    if os.environ.get("COEVO_COMPOSE_CACHE") == "0" or any("$" in o for o in overrides):
        return None
    key = hashlib.sha256((_sources() + json.dumps(list(overrides))).encode()).hexdigest()
    return _cache_folder() / f"{key[:32]}.json"


def cache_get(words: Sequence[str]) -> Any:
    """What :func:`cache_put` kept under ``words`` (and the current sources), else None."""
    from coevo import _cache

    path = _entry(words)
    return None if path is None else _cache.read(path)


def cache_put(words: Sequence[str], value: Any) -> None:
    """Keep a JSON ``value`` that is a pure function of ``words`` and the sources (best effort)."""
    from coevo import _cache

    path = _entry(words)
    if path is not None:
        _cache.write(path, value)


def _read(overrides: Sequence[str]) -> dict | None:
    data = cache_get(overrides)
    return data if isinstance(data, dict) else None


def _cached(override_lists: list[list[str]], defaults: bool, plain: bool = False):
    """The compositions (and defaults) from the cache, or None unless every one is there;
    DictConfigs, or with ``plain`` the plain dicts."""
    found = []
    for overrides in override_lists:
        data = _read(overrides)
        if data is None:
            return None
        found.append(data)
    made = {}
    if defaults:
        for case, task in sorted({(str(c["case"]), str(c["simulator"]["name"])) for c in found}):
            data = _read([f"case={case}", f"simulator={task}"])
            if data is None:
                return None
            made[(case, task)] = data
    if plain:
        return found, made
    from omegaconf import OmegaConf

    return [OmegaConf.create(data) for data in found], made


def _store(override_lists: list[list[str]], out: list[DictConfig], made: dict) -> None:
    """Keep the compositions (and defaults), unless one involves an interpolation, whose value
    may depend on more than the files (``${oc.env:...}``)."""
    from omegaconf import OmegaConf

    if any("${" in OmegaConf.to_yaml(c) for c in out):  # unresolved: interpolations show
        return
    pairs = [(o, to_dict(c)) for o, c in zip(override_lists, out, strict=True)]
    pairs += [([f"case={c}", f"simulator={t}"], d) for (c, t), d in made.items()]
    for overrides, cfg in pairs:
        cache_put(overrides, cfg)


def _task(name: str):
    from coevo import tasks

    try:
        return tasks.get(name)
    except tasks.TaskError as exc:
        raise ConfigError(str(exc)) from None


def _task_defaults(cfg: DictConfig) -> None:
    """Fill in what defaults to the task's own: ``structure.order`` (the hand structure)."""
    if cfg.structure.get("order") is None:
        cfg.structure.order = list(_task(str(cfg.simulator.name)).hand_order)


def _explain(exc: BaseException, overrides: Sequence[str]) -> str:
    """One line out of a Hydra/OmegaConf composition error."""
    from hydra.errors import MissingConfigException

    if isinstance(exc, MissingConfigException) and exc.options is not None:
        group = (exc.missing_cfg_file or "").split("/")[0] or "group"
        given = next(
            (o.split("=", 1)[1] for o in overrides if o.lstrip("+~").split("=")[0] == group), "?"
        )
        return f"unknown option '{given}' for {group}; choose one of: {', '.join(exc.options)}"
    cause: BaseException = exc
    while cause.__cause__ is not None:
        cause = cause.__cause__
    text = str(cause).strip()
    if text.startswith("Unexpected type for root"):  # an index into a value that is no list
        indexed = [o for o in overrides if re.search(r"\.\d+=", o)]
        if indexed:
            key = _key_of(indexed[0]).lstrip("+~")
            parent = key.rsplit(".", 1)[0]
            return (
                f"'{indexed[0]}': {parent} is not a list here (null: the task's default); set "
                f"it whole, e.g. {parent}=[a,b,c]"
            )
    full_key = getattr(cause, "full_key", None)
    first = text.splitlines()[0] if text else type(cause).__name__
    if "not in struct" in text or ("Key '" in first and "not in" in first):
        key = full_key or first
        return f"unknown key '{key}'; {_known_keys_hint(str(key))}"
    if full_key:
        return f"{full_key}: {first}"
    if text.startswith("Could not override") or "Error parsing override" in text:
        return " ".join(line.strip() for line in text.splitlines() if line.strip())
    return " ".join(line.strip() for line in str(exc).splitlines() if line.strip())


def _known_keys_hint(key: str) -> str:
    from omegaconf import DictConfig, OmegaConf

    node: Any = OmegaConf.structured(Config)
    parts = key.split(".")[:-1]
    for part in parts:
        if isinstance(node, DictConfig) and part in node:
            node = node[part]
        else:
            break
    prefix = ".".join(parts[: len(parts)])
    keys = ", ".join(str(k) for k in node) if isinstance(node, DictConfig) else ""
    where = f"keys of {prefix}" if prefix else "top-level keys"
    return f"{where}: {keys}"


def _check(ok: bool, key: str, value: Any, allowed: str) -> None:
    if not ok:
        raise ConfigError(f"{key}={value} is out of range: {allowed}")


def _check_pair(ok: bool, key: str, value: Any, allowed: str, other: tuple, given) -> None:
    """A rule between two keys: name ``key``, unless only the other one, ``(key, value,
    allowed)``, was set by the user (``given``: the keys of the overrides)."""
    if not ok and other[0] in given and key not in given:
        raise ConfigError(f"{other[0]}={other[1]} is out of range: {other[2]}")
    _check(ok, key, value, allowed)


def validate(cfg: DictConfig | Config, given: Iterable[str] = ()) -> None:
    """Ranges and cross-field rules that the schema's types cannot express. ``given``: the keys
    the user set; a rule between two keys names the one the user set."""
    given = set(given)
    c = cfg if isinstance(cfg, Config) else to_config(cfg, check=False)
    if not isinstance(cfg, Config) and (missing := _missing(asdict(c), to_dict(cfg))):
        raise ConfigError(
            f"{missing} was deleted, but every key of the config is needed; set it instead "
            f"({missing}=...)"
        )
    task = _task(c.simulator.name)
    s, st, g, a = c.simulator, c.structure, c.ga, c.ga.adapt
    _check(0 <= c.seed <= SEED_MAX, "seed", c.seed, f"must be in [0, {SEED_MAX}] (int64)")
    if c.case in CASES and CASES[c.case] != (c.behaviours.kind.value, st.mode.value):
        kind, mode = CASES[c.case]
        raise ConfigError(
            f"case={c.case} means behaviours.kind={kind} and structure.mode={mode}, but the config "
            f"has {c.behaviours.kind.value} and {st.mode.value}; pick the case with case=..."
        )
    _check(s.steps >= 1, "simulator.steps", s.steps, "must be >= 1")
    if task.check is not None:
        try:
            task.check(s)
        except ValueError as exc:
            raise ConfigError(str(exc)) from None
    _check(st.candidates >= 1, "structure.candidates", st.candidates, "must be >= 1")
    _check(0 <= st.epsilon <= 1, "structure.epsilon", st.epsilon, "must be in [0, 1]")
    _check(0 < st.alpha0 <= 1, "structure.alpha0", st.alpha0, "must be in (0, 1]")
    _check(0 < st.alpha_decay <= 1, "structure.alpha_decay", st.alpha_decay, "must be in (0, 1]")
    _check(st.prior_weight >= 0, "structure.prior_weight", st.prior_weight, "must be >= 0")
    behaviours = task.behaviours
    if st.order is not None and sorted(st.order) != sorted(behaviours):
        raise ConfigError(
            f"structure.order={list(st.order)} must list each behaviour once: "
            f"{', '.join(behaviours)}"
        )
    _check(g.generations >= 1, "ga.generations", g.generations, "must be >= 1")
    _check(g.population >= 2, "ga.population", g.population, "must be >= 2")
    _check(g.trials >= 1, "ga.trials", g.trials, "must be >= 1")
    _check(g.episodes >= 1, "ga.episodes", g.episodes, "must be >= 1")
    _check_pair(
        1 <= g.fitness_episodes <= g.episodes,
        "ga.fitness_episodes",
        g.fitness_episodes,
        f"must be in [1, ga.episodes={g.episodes}]",
        ("ga.episodes", g.episodes, f"must be >= ga.fitness_episodes={g.fitness_episodes}"),
        given,
    )
    _check_pair(
        0 <= g.elites < g.population,
        "ga.elites",
        g.elites,
        f"must be in [0, ga.population={g.population})",
        ("ga.population", g.population, f"must be > ga.elites={g.elites}"),
        given,
    )
    for key in ("p_crossover", "p_hard", "p_soft"):
        value = getattr(g, key)
        _check(0 <= value <= 1, f"ga.{key}", value, "a probability must be in [0, 1]")
    _check(g.soft_scale >= 0, "ga.soft_scale", g.soft_scale, "must be >= 0")
    _check(g.init_sigma > 0, "ga.init_sigma", g.init_sigma, "must be > 0")
    _check(0 <= g.credit_weight <= 1, "ga.credit_weight", g.credit_weight, "must be in [0, 1]")
    _check(g.mutation_off_after >= 0, "ga.mutation_off_after", g.mutation_off_after, "must be >= 0")
    _check(0 < a.eta <= 1, "ga.adapt.eta", a.eta, "must be in (0, 1]")
    _check(a.kappa >= 1, "ga.adapt.kappa", a.kappa, "must be >= 1")
    _check(a.theta >= 0, "ga.adapt.theta", a.theta, "must be >= 0")
    _check(a.gamma >= 0, "ga.adapt.gamma", a.gamma, "must be >= 0")
    _check(a.l1 >= 1, "ga.adapt.l1", a.l1, "must be >= 1")
    _check_pair(
        a.l2 > a.l1,
        "ga.adapt.l2",
        a.l2,
        f"must be > ga.adapt.l1={a.l1}",
        ("ga.adapt.l1", a.l1, f"must be < ga.adapt.l2={a.l2}"),
        given,
    )


def _missing(full: dict, given: dict, prefix: str = "") -> str | None:
    """The first key of ``full`` (a nested dict) absent from ``given``, dotted."""
    for key, value in full.items():
        if not isinstance(given, dict) or key not in given:
            return f"{prefix}{key}"
        if isinstance(value, dict) and (deeper := _missing(value, given[key], f"{prefix}{key}.")):
            return deeper
    return None


def to_config(cfg: DictConfig | dict, check: bool = True) -> Config:
    """A typed :class:`Config` from a composed DictConfig or a plain dict (as workers receive).

    Missing keys take the schema's defaults; an unknown key or a value of the wrong type is a
    ConfigError. (A plain conversion: OmegaConf's structured merge costs ~50 ms a run.)"""
    omegaconf = sys.modules.get("omegaconf")  # a DictConfig exists only once it is imported
    if omegaconf is not None and isinstance(cfg, omegaconf.DictConfig):
        data = omegaconf.OmegaConf.to_container(cfg, resolve=True)
    else:
        data = cfg  # a plain dict (or not a mapping at all: _build says so)
    if isinstance(data, dict) and "simulator" not in data:  # the paper's task, with its defaults
        data = {**data, "simulator": {"name": "lifting"}}
    out = _build(Config, data, "")
    if out.structure.order is None:
        out.structure.order = list(_task(out.simulator.name).hand_order)
    if check:
        validate(out)
    return out


def _build(cls: type, data: Any, path: str) -> Any:
    """The dataclass ``cls`` from a mapping, checking keys and converting values to field types."""
    if not isinstance(data, dict):
        raise ConfigError(f"{path.rstrip('.') or 'the config'} must be a mapping, got {data!r}")
    hints = get_type_hints(cls)
    names = {f.name for f in fields(cls)}
    unknown = sorted(set(data) - names)
    if unknown:
        raise ConfigError(f"unknown key '{path}{unknown[0]}'; keys: {', '.join(sorted(names))}")
    return cls(**{k: _convert(hints[k], v, f"{path}{k}") for k, v in data.items()})


def _convert(kind: Any, value: Any, key: str) -> Any:
    if kind is SimulatorConf:  # the task's own parameters, by its name
        name = value.get("name", "lifting") if isinstance(value, dict) else None
        kind = _task(str(name)).params if name is not None else kind
    if is_dataclass(kind):
        return _build(kind, value, f"{key}.")
    if type(None) in get_args(kind):  # an optional key: None, or a value of the other type
        if value is None:
            return None
        (kind,) = (k for k in get_args(kind) if k is not type(None))
    if isinstance(kind, type) and issubclass(kind, StrEnum):
        try:
            return kind(value)
        except ValueError:
            raise ConfigError(
                f"{key}={value} is not allowed; choose one of: {', '.join(kind)}"
            ) from None
    if get_origin(kind) is list:
        if not isinstance(value, list | tuple):
            raise ConfigError(f"{key}={value} must be a list")
        (item,) = get_args(kind)
        return [_convert(item, v, f"{key}[{i}]") for i, v in enumerate(value)]
    if kind is float and isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    if isinstance(value, kind) and not (kind is int and isinstance(value, bool)):
        return value
    raise ConfigError(f"{key}={value!r} must be of type {kind.__name__}")


def to_dict(cfg: DictConfig | Config | dict) -> dict[str, Any]:
    """The plain, resolved dict of a config (enums as strings): what is hashed, saved and sent
    (a plain dict, as :func:`compose_with_defaults` gives with ``plain``, is one already and comes
    back as it is, not copied)."""
    if isinstance(cfg, dict):
        return cfg
    from omegaconf import OmegaConf

    node = OmegaConf.structured(cfg) if isinstance(cfg, Config) else cfg
    out = OmegaConf.to_container(node, resolve=True, enum_to_str=True)
    assert isinstance(out, dict)
    return out


def config_hash(cfg: DictConfig | Config | dict) -> str:
    """A stable hash of the resolved config: the identity of a run's results."""
    data = cfg if isinstance(cfg, dict) else to_dict(cfg)
    text = json.dumps(data, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]
