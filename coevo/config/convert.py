"""Configs as plain dicts and as typed [`Config`][coevo.config.schema.Config] objects, their hashes,
and the flat ``key.path = value`` form of them.

A composed config travels as a plain, resolved dict (enums as strings): that is what is hashed,
written to ``config.yaml`` and sent to workers. [`to_config`][] makes the typed object a run
uses, checking every key and type; [`to_dict`][] goes back."""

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
    if isinstance(cfg, dict):
        return cfg
    return _plain(asdict(cfg))


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, StrEnum):
        return str(value)
    return value


def config_hash(cfg: Config | dict) -> str:
    """16 hex digits: a stable hash of the resolved config, the identity of a run's results."""
    text = json.dumps(to_dict(cfg), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def group_hash(cfg: Config | dict) -> str:
    """[`config_hash`][] of the config without its seed: the runs of one experiment, whatever
    their seeds, share it."""
    data = dict(to_dict(cfg))
    data.pop("seed", None)
    return config_hash(data)


def flatten(node: Any, prefix: str = "") -> dict[str, Any]:
    """A nested config as ``{"a.b.c": value}``."""
    if not isinstance(node, dict):
        return {prefix: node}
    out: dict[str, Any] = {}
    for key, value in node.items():
        out.update(
            flatten(value, f"{prefix}{key}." if isinstance(value, dict) else f"{prefix}{key}")
        )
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
    seeds = sorted(set(seeds))
    parts, start = [], 0
    for i in range(1, len(seeds) + 1):
        if i == len(seeds) or seeds[i] != seeds[i - 1] + 1:
            a, b = seeds[start], seeds[i - 1]
            parts.append(str(a) if a == b else f"{a}-{b}")
            start = i
    return ",".join(parts)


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
