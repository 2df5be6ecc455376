"""``coevo tune``: equal tuning (docs/campaigns.md, "Tuning"). Every method with a search space, on
every task, gets the same number of configurations, each run on the same tuning seeds; Optuna's
TPE sampler proposes them (the method's declared defaults first), seeded per proposal so that a
resumed study proposes what an uninterrupted one would. The study lives in the results tree (an
Optuna journal file, or any ``--storage`` URL); its runs are ordinary run folders."""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from coevo.campaigns.spec import CampaignConf, Space, run_overrides, space
from coevo.config.convert import flatten, format_value
from coevo.errors import ConfigError
from coevo.results.durable import dump_yaml, load_yaml, write_text

TUNED = "tuned.yaml"  # per task and method: the tuned overrides and what they scored
JOURNAL = "tuning.journal"  # the default Optuna storage, in the campaign's folder


def folder(out: Path | str, c: CampaignConf) -> Path:
    """The campaign's folder in the results tree: ``<out>/<name>``."""
    return Path(out, c.name)


def storage_of(out: Path | str, c: CampaignConf, url: str | None):
    """The Optuna storage: ``url`` as given, else a journal file in the campaign's folder (safe
    against a kill: every change is one appended line)."""
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    if url:
        return url
    path = folder(out, c) / JOURNAL
    path.parent.mkdir(parents=True, exist_ok=True)
    return JournalStorage(JournalFileBackend(str(path)))


def distributions(spaces: list[Space]) -> dict[str, Any]:
    """Optuna's distributions of a method's search space."""
    from optuna.distributions import (
        CategoricalDistribution,
        FloatDistribution,
        IntDistribution,
    )

    made: dict[str, Any] = {}
    for s in spaces:
        if s.choices is not None:
            made[s.key] = CategoricalDistribution(list(s.choices))
        elif s.integer:
            made[s.key] = IntDistribution(int(s.low), int(s.high), log=s.log)  # type: ignore[arg-type]
        else:
            made[s.key] = FloatDistribution(s.low, s.high, log=s.log)  # type: ignore[arg-type]
    return made


def defaults_of(c: CampaignConf, method: str, task: str, spaces: list[Space]) -> dict[str, Any]:
    """The method's own values of its tuned keys (its config as declared), those in range."""
    from coevo.config.composition import compose

    config = flatten(compose(run_overrides(c, method, task)))
    found = {}
    for s in spaces:
        value = config.get(s.key)
        if s.choices is not None:
            if value in s.choices:
                found[s.key] = value
        elif isinstance(value, int | float) and s.low <= value <= s.high:  # type: ignore[operator]
            found[s.key] = int(value) if s.integer else float(value)
    return found


def proposal_seed(c: CampaignConf, task: str, method: str, number: int) -> int:
    """The sampler's seed for a method's ``number``-th proposal: a pure function of the campaign's
    ``tuning.sampler_seed``, the task, the method and the count of finished trials."""
    text = f"{c.tuning.sampler_seed}/{task}/{method}/{number}"
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:4], "little")


def as_overrides(params: dict[str, Any]) -> list[str]:
    """Trial parameters as Hydra overrides, in key order."""
    return [f"{k}={format_value(v)}" for k, v in sorted(params.items())]


def tune(
    c: CampaignConf,
    out: Path | str,
    evaluate: Callable[[str, str, list[str]], float],
    *,
    storage: str | None = None,
    on_trial: Callable[[str, str, int, float], None] | None = None,
) -> dict:
    """Tune every method with a search space on every task; ``evaluate(task, method, overrides)``
    is the method's mean statistic with those extra overrides over the tuning seeds. Returns and
    writes ``tuned.yaml``: ``{task: {method: {overrides, value, default_value, trials}}}``."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    where = storage_of(out, c, storage)
    tuned: dict = {}
    for task in c.tasks:
        for method, m in c.methods.items():
            spaces = [space(k, v, f"method {method}") for k, v in m.space.items()]
            if spaces:
                study = Study(c, where, task, method, spaces)
                tuned.setdefault(task, {})[method] = study.run(evaluate, on_trial)
    write_text(folder(out, c) / TUNED, dump_yaml(tuned))
    return tuned


@dataclass
class Study:
    """One method's tuning on one task: an Optuna study named ``<campaign>/<task>/<method>``."""

    c: CampaignConf
    storage: Any
    task: str
    method: str
    spaces: list[Space]

    def load(self, number: int):
        """The study, with a sampler seeded for its ``number``-th proposal."""
        import optuna
        from optuna.samplers import TPESampler

        seed = proposal_seed(self.c, self.task, self.method, number)
        sampler = TPESampler(seed=seed, n_startup_trials=min(4, self.c.tuning.trials))
        name = f"{self.c.name}/{self.task}/{self.method}"
        return optuna.create_study(storage=self.storage, study_name=name, direction="maximize",
                                   load_if_exists=True, sampler=sampler)  # fmt: skip

    def run(self, evaluate, on_trial) -> dict:
        """Finish a trial killed before its result, then propose until ``tuning.trials`` are
        complete; the best of them (the earliest on a tie) is the tuned configuration."""
        from optuna.trial import TrialState

        done = (TrialState.COMPLETE,)
        s = self.load(0)
        if not s.trials:
            s.enqueue_trial(defaults_of(self.c, self.method, self.task, self.spaces))
        for stale in s.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
            s.tell(stale.number, evaluate(self.task, self.method, as_overrides(stale.params)))
        while (n := len(s.get_trials(deepcopy=False, states=done))) < self.c.tuning.trials:
            s = self.load(n)
            trial = s.ask(distributions(self.spaces))
            try:
                value = evaluate(self.task, self.method, as_overrides(trial.params))
            except BaseException:
                s.tell(trial, state=TrialState.FAIL)
                raise
            if not math.isfinite(value):
                s.tell(trial, state=TrialState.FAIL)
                raise ConfigError(f"{self.task} {self.method}: trial {trial.number} scored {value}")
            s.tell(trial, value)
            if on_trial is not None:
                on_trial(self.task, self.method, trial.number, value)
        complete = s.get_trials(deepcopy=False, states=done)[: self.c.tuning.trials]
        best = max(complete, key=lambda t: (t.value, -t.number))
        first = min(complete, key=lambda t: t.number)
        return {
            "overrides": as_overrides(best.params),
            "value": float(best.value),
            "default_value": float(first.value),
            "trials": len(complete),
        }


def read_tuned(out: Path | str, c: CampaignConf) -> dict:
    """``tuned.yaml`` of the campaign's folder, or {} when it has not been tuned."""
    path = folder(out, c) / TUNED
    return (load_yaml(path) or {}) if path.is_file() else {}
