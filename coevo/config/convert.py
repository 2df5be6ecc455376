"""Configs as plain dicts (enums as strings: what is hashed, written to ``config.yaml`` and sent to
workers) and as typed [`Config`][coevo.config.schema.Config] objects; their hashes; flat keys."""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, fields, is_dataclass
from enum import StrEnum
from typing import Any, get_args, get_origin, get_type_hints

from coevo.config.options import task_of
from coevo.config.schema import Config
from coevo.errors import ConfigError
from coevo.tasks.contract import SimulatorConf


def to_config(data: dict, check: bool = True) -> Config:
    """The typed Config of a plain config dict; ConfigError for an unknown key or a wrong type.
    Missing keys take the schema's defaults; ``structure.order`` unset is the task's hand
    structure. ``check``: also the ranges and rules of [`coevo.config.validate.validate`][]."""
    from coevo.config.validate import validate

    if isinstance(data, dict) and "simulator" not in data:  # the paper's task, its defaults
        data = {**data, "simulator": {"name": "lifting"}}
    out = _build(Config, data, "")
    if out.structure.order is None:
        out.structure.order = list(task_of(out.simulator.name).hand_order)
    if check:
        validate(out)
    return out


def to_dict(cfg: Config | dict) -> dict[str, Any]:
    """The plain dict of a config (enums as strings); a dict comes back as it is."""
    return cfg if isinstance(cfg, dict) else _plain(asdict(cfg))


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, StrEnum):
        return str(value)
    return value


# Keys added to the schema after runs were made, each with the value every earlier run had: at
# that value a key is left out of a config's hash, and a config without it has that value, so
# that a config made before keeps its identity, its hash and its folder (docs/results.md).
LATER_KEYS: dict[str, Any] = {
    "ga.incumbent": "assessed_outside_budget",
    "behaviours.rule": "bandit",
    "behaviours.discount": 0.9,
    "behaviours.tables": "robot",
}
_ABSENT = object()


def config_hash(cfg: Config | dict) -> str:
    """16 hex digits: a stable hash of the resolved config, the identity of a run's results
    (without the [`LATER_KEYS`][] at their earlier value)."""
    text = json.dumps(_hashed(to_dict(cfg)), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _hashed(node: Any, prefix: str = "") -> Any:
    """A plain config without the later keys at their earlier value."""
    if not isinstance(node, dict):
        return node
    return {
        k: _hashed(v, f"{prefix}{k}.")
        for k, v in node.items()
        if LATER_KEYS.get(f"{prefix}{k}", _ABSENT) != v
    }


def group_hash(cfg: Config | dict) -> str:
    """[`config_hash`][] of the config without its seed: the runs of one experiment, whatever
    their seeds, share it."""
    return config_hash({k: v for k, v in to_dict(cfg).items() if k != "seed"})


def flatten(node: Any, prefix: str = "") -> dict[str, Any]:
    """A nested config as ``{"a.b.c": value}``."""
    if not isinstance(node, dict):
        return {prefix: node}
    out: dict[str, Any] = {}
    for key, value in node.items():
        out.update(flatten(value, f"{prefix}{key}" + ("." if isinstance(value, dict) else "")))
    return out


def format_value(value: Any) -> str:
    """A config value as an override writes it: ``true``, ``[a,b]``, ``0.1``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list | tuple):
        return "[" + ",".join(format_value(v) for v in value) + "]"
    return str(value)


def seed_list(seeds) -> str:
    """Seeds as runs of consecutive ones: ``[0, 1, 2, 5]`` -> ``"0-2,5"``."""
    runs: list[list[int]] = []
    for seed in sorted(set(seeds)):
        if runs and seed == runs[-1][-1] + 1:
            runs[-1].append(seed)
        else:
            runs.append([seed])
    return ",".join(str(r[0]) if len(r) == 1 else f"{r[0]}-{r[-1]}" for r in runs)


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
        kind = task_of(str(name)).params if name is not None else kind
    if isinstance(kind, type) and is_dataclass(kind):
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
