"""A campaign (docs/campaigns.md): the methods, tasks, budget, statistics, tuning seeds and held-out
evaluation seeds of one comparison, composed by Hydra from ``conf/campaign/NAME.yaml`` and checked
here before anything runs: a claim is made only on seeds that no choice was made on."""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from typing import Any

from coevo.config.options import conf_dir
from coevo.config.overrides import check_keys, key_of
from coevo.errors import ConfigError

STATISTICS = ("final_mean", "best_so_far", "auc")  # what a claim can be about (docs/campaigns.md)
SETTINGS = ("default", "tuned")  # a method as declared, and with its tuned overrides


@dataclass
class TuningConf:
    """Equal tuning: every method with a search space gets the same budget."""

    seeds: str = "100-104"  # the seeds tuning runs on (never the evaluation seeds)
    trials: int = 8  # configurations tried per method and task (the method's defaults first)
    sampler_seed: int = 0  # Optuna's TPE sampler is seeded from it, the method and the trial
    statistic: str = "final_mean"  # what tuning maximises (the mean over the tuning seeds)


@dataclass
class MethodConf:
    """One method: the overrides that run it and the keys tuning may change, with their ranges."""

    overrides: list[str] = field(default_factory=list)
    # key -> {low, high[, log][, int]} or {choices: [...]}
    space: dict[str, Any] = field(default_factory=dict)
    label: str = ""  # a sentence on what the method is, for the docs and the report


@dataclass
class CampaignConf:
    """The schema of ``conf/campaign/*.yaml``."""

    name: str = ""
    description: str = ""
    tasks: list[str] = field(default_factory=lambda: ["lifting"])
    budget: list[str] = field(default_factory=list)  # overrides every run of the campaign gets
    statistics: list[str] = field(default_factory=lambda: ["final_mean"])
    margin: float = 0.01  # equivalence margin: "level" only when the 90 % CI is inside +-margin
    alpha: float = 0.05  # the level of every test, after Holm within a family
    evaluation_seeds: str = "200-229"  # the held-out seeds every claim is made on
    tuning: TuningConf = field(default_factory=TuningConf)
    methods: dict[str, MethodConf] = field(default_factory=dict)
    against: list[str] = field(default_factory=list)  # references every other method is tested on
    ceiling: dict[str, float] = field(default_factory=dict)  # per task: the yardstick (optimum.md)


@dataclass(frozen=True)
class Space:
    """One key's search range (a float or int interval, optionally log-scaled, or choices)."""

    key: str
    low: float | None = None
    high: float | None = None
    log: bool = False
    integer: bool = False
    choices: tuple | None = None


def names() -> list[str]:
    """The campaigns shipped in ``conf/campaign/``."""
    return sorted(p.stem for p in (conf_dir() / "campaign").glob("*.yaml"))


def seed_range(text: str, what: str) -> list[int]:
    """``A-B`` (inclusive) or ``A,B,C`` as a list of seeds; ConfigError otherwise."""
    text = str(text).strip()
    if m := re.fullmatch(r"(\d+)\s*-\s*(\d+)", text):
        lo, hi = int(m[1]), int(m[2])
        if lo <= hi:
            return list(range(lo, hi + 1))
    elif re.fullmatch(r"\d+(\s*,\s*\d+)*", text):
        seeds = [int(s) for s in text.split(",")]
        if len(set(seeds)) == len(seeds):
            return seeds
    raise ConfigError(f"{what}={text}: give seeds as A-B (inclusive, A <= B) or A,B,C (distinct)")


def load(words: Sequence[str]) -> CampaignConf:
    """The campaign named by ``campaign=NAME`` among ``words``, with the other words as Hydra
    overrides of its keys (``evaluation_seeds=300-309``, ``tuning.trials=4``), checked."""
    from hydra import compose, initialize_config_dir
    from hydra.core.config_store import ConfigStore
    from hydra.core.global_hydra import GlobalHydra
    from hydra.errors import HydraException
    from omegaconf import OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    words = list(words)
    check_keys(words)
    named = [w for w in words if key_of(w) == "campaign"]
    if len(named) != 1 or "=" not in named[0]:
        raise ConfigError(f"name one campaign: campaign=NAME, NAME one of: {', '.join(names())}")
    name = named[0].split("=", 1)[1]
    if name not in names():
        raise ConfigError(f"unknown campaign '{name}'; choose one of: {', '.join(names())}")
    rest = [w for w in words if w not in named]
    ConfigStore.instance().store(name="campaign_schema", node=CampaignConf)
    GlobalHydra.instance().clear()
    try:  # the schema first, so that every key (and its type) is known to the overrides
        with initialize_config_dir(str(conf_dir()), version_base="1.3", job_name="coevo"):
            composed = compose(
                config_name="campaign_schema", overrides=[f"+campaign={name}", *rest]
            )
        raw = OmegaConf.to_container(composed, resolve=True)
    except (HydraException, OmegaConfBaseException, ValueError, TypeError) as exc:
        cause: BaseException = exc
        while cause.__cause__ is not None:
            cause = cause.__cause__
        first = (str(cause).strip().splitlines() or [type(cause).__name__])[0]
        if m := re.match(r"Key '([^']+)' (is )?not in", first):
            keys = ", ".join(f.name for f in fields(CampaignConf))
            first = f"'{m[1]}' is unknown; a campaign's keys: {keys}"
        raise ConfigError(f"campaign {name}: {first}") from None
    finally:
        GlobalHydra.instance().clear()
    assert isinstance(raw, dict)
    data: dict[str, Any] = {str(k): v for k, v in raw.items()}
    data["name"] = data.get("name") or name
    methods = {k: MethodConf(**v) for k, v in data.pop("methods").items()}
    campaign = CampaignConf(tuning=TuningConf(**data.pop("tuning")), methods=methods, **data)
    check(campaign)
    return campaign


def check(c: CampaignConf) -> None:
    """ConfigError, one line, for a campaign that cannot make a held-out claim."""
    tuning = seed_range(c.tuning.seeds, "tuning.seeds")
    evaluation = seed_range(c.evaluation_seeds, "evaluation_seeds")
    overlap = sorted(set(tuning) & set(evaluation))
    if overlap:
        raise ConfigError(
            f"campaign {c.name}: the tuning seeds and the evaluation seeds overlap ({overlap[0]}"
            f"{'...' if len(overlap) > 1 else ''}, {len(overlap)} seed(s)); a claim is made only "
            "on seeds no choice was made on: make them disjoint"
        )
    if len(evaluation) < 2:
        raise ConfigError(f"campaign {c.name}: evaluation_seeds needs at least 2 seeds")
    if not c.methods:
        raise ConfigError(f"campaign {c.name}: it declares no methods")
    for s in [*c.statistics, c.tuning.statistic]:
        if s not in STATISTICS:
            raise ConfigError(f"campaign {c.name}: unknown statistic '{s}'; "
                              f"choose from {', '.join(STATISTICS)}")  # fmt: skip
    for ref in c.against:
        if ref not in c.methods:
            raise ConfigError(f"campaign {c.name}: against names '{ref}', which is no method; "
                              f"methods: {', '.join(c.methods)}")  # fmt: skip
    if not (c.margin > 0 and math.isfinite(c.margin)) or not 0 < c.alpha < 1:
        raise ConfigError(f"campaign {c.name}: margin must be > 0 and alpha in (0, 1)")
    if c.tuning.trials < 1:
        raise ConfigError(f"campaign {c.name}: tuning.trials must be >= 1")
    for word in [*c.budget, *(o for m in c.methods.values() for o in m.overrides)]:
        if key_of(word) in ("seed", "seeds", "simulator"):
            raise ConfigError(f"campaign {c.name}: '{word}': seeds and tasks are the campaign's "
                              "own (evaluation_seeds, tuning.seeds, tasks)")  # fmt: skip
    for name, method in c.methods.items():
        for key in method.space:
            space(key, method.space[key], f"campaign {c.name}, method {name}")


def space(key: str, spec: Any, where: str) -> Space:
    """One search range from its YAML form; ConfigError for one that cannot be searched."""
    if isinstance(spec, dict) and "choices" in spec and len(spec) == 1:
        choices = tuple(spec["choices"])
        if len(choices) < 2:
            raise ConfigError(f"{where}: {key} needs at least two choices")
        return Space(key, choices=choices)
    allowed = {"low", "high", "log", "int"}
    if not isinstance(spec, dict) or not {"low", "high"} <= set(spec) <= allowed:
        raise ConfigError(f"{where}: {key} needs {{low, high[, log][, int]}} or {{choices: [...]}}")
    low, high = spec["low"], spec["high"]
    if not (isinstance(low, int | float) and isinstance(high, int | float) and low < high):
        raise ConfigError(f"{where}: {key} needs numbers low < high, got {low}, {high}")
    if spec.get("log") and low <= 0:
        raise ConfigError(f"{where}: {key} is log-scaled, so low must be > 0")
    return Space(key, float(low), float(high), bool(spec.get("log")), bool(spec.get("int")))


def run_overrides(c: CampaignConf, method: str, task: str, extra: Sequence[str] = ()) -> list[str]:
    """The overrides of one method on one task: the task, the budget, the method's own, then
    ``extra`` (its tuned values); the last of a key wins, as in Hydra."""
    return [f"simulator={task}", *c.budget, *c.methods[method].overrides, *extra]
