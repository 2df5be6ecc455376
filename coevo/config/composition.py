"""Composing configs: Hydra's Compose API over ``conf/`` and the schema (registered in Hydra's
ConfigStore), then the checks of [`coevo.config.validate`][]; a failure is a one-line
[`ConfigError`][coevo.errors.ConfigError]. Compositions are cached (docs/performance.md)."""

from __future__ import annotations

import difflib
import hashlib
import json
import os
import re
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from coevo import cache, identity
from coevo.config.convert import flatten, to_config, to_dict
from coevo.config.options import conf_dir
from coevo.config.overrides import check_groups, check_keys, key_of, value_of
from coevo.config.schema import CASES, Config
from coevo.config.validate import validate
from coevo.errors import ConfigError, TaskError

_registered: set[str] = set()


def register() -> None:
    """Put the schema, the cases and every task's parameters into Hydra's ConfigStore (once)."""
    from hydra.core.config_store import ConfigStore

    from coevo import tasks

    store = ConfigStore.instance()
    if "" not in _registered:
        store.store(name="coevo_schema", node=Config)
        for name, case in CASES.items():
            picks = [
                {"override /behaviours": case.behaviours},
                {"override /structure": case.structure},
            ]
            store.store(group="case", name=name, package="_global_",
                        node={"defaults": picks, "case": name})  # fmt: skip
        _registered.add("")
    for name in tasks.names():
        if name in _registered:
            continue
        try:
            store.store(group="simulator", name=name, node=tasks.get(name).params)
        except TaskError:
            continue  # reported when the task is asked for
        _registered.add(name)


def compose(overrides: Sequence[str] = ()) -> dict:
    """One composed, validated config from Hydra overrides (``key=value``, ``group=option``)."""
    return compose_many([overrides])[0]


def compose_many(override_lists: Iterable[Sequence[str]]) -> list[dict]:
    """Several configs, each from its overrides, with (at most) one Hydra initialisation."""
    lists = [list(o) for o in override_lists]
    for overrides in lists:
        check_keys(overrides)
        check_groups(overrides)
    found = [cache_get(["#compose", *o]) for o in lists]
    missing = [o for o, f in zip(lists, found, strict=True) if not isinstance(f, dict)]
    if missing:
        made = iter(_compose_with_hydra(missing))
        found = [f if isinstance(f, dict) else next(made) for f in found]
    return found


def _compose_with_hydra(lists: list[list[str]]) -> list[dict]:
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra
    from hydra.errors import HydraException
    from omegaconf import OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    register()
    GlobalHydra.instance().clear()
    out = []
    try:
        with initialize_config_dir(str(conf_dir()), version_base="1.3", job_name="coevo"):
            for overrides in lists:
                try:
                    cfg = hydra_compose(config_name="config", overrides=overrides)
                    pure = "${" not in OmegaConf.to_yaml(cfg)  # no interpolation to resolve
                    data = OmegaConf.to_container(cfg, resolve=True, enum_to_str=True)
                    data = _checked(data, overrides)
                except (HydraException, OmegaConfBaseException, AssertionError) as exc:
                    # the cause in one line (OmegaConf asserts when a key indexes into null)
                    raise ConfigError(explain(exc, overrides)) from None
                if pure:
                    cache_put(["#compose", *overrides], data)
                out.append(data)
    finally:
        GlobalHydra.instance().clear()
    return out


def _checked(data: Any, overrides: Sequence[str]) -> dict:
    """The composed dict with ``structure.order`` filled in (the task's hand structure when
    unset), after every check of the schema and of [`validate`][coevo.config.validate.validate]."""
    if not isinstance(data, dict):
        raise ConfigError("the composed config is not a mapping")
    config = to_config(data, check=False)  # types and keys; the order filled in
    assert config.structure.order is not None
    data["structure"]["order"] = list(config.structure.order)
    validate(config, given={key_of(o) for o in overrides}, data=data)
    return to_dict(data)


# --------------------------------------------------------------------------- the cache


def _cache_path(words: Sequence[str]) -> Path | None:
    if os.environ.get("COEVO_COMPOSE_CACHE") == "0" or any("$" in w for w in words):
        return None
    text = identity.installation_digest() + json.dumps(list(words))
    return cache.root() / "compose" / f"{hashlib.sha256(text.encode()).hexdigest()[:32]}.json"


def cache_get(words: Sequence[str]) -> Any:
    """What [`cache_put`][] kept under ``words`` for this installation, else None."""
    path = _cache_path(words)
    return None if path is None else cache.read(path)


def cache_put(words: Sequence[str], value: Any) -> None:
    """Keep a JSON value that is a pure function of ``words`` and the installation."""
    path = _cache_path(words)
    if path is not None:
        cache.write(path, value)


# --------------------------------------------------------------------------- errors


def explain(exc: BaseException, overrides: Sequence[str]) -> str:
    """One line out of a Hydra or OmegaConf composition error, naming the nearest key or option
    where the user made a typo."""
    from hydra.errors import MissingConfigException

    if isinstance(exc, MissingConfigException) and exc.options is not None:
        group = (exc.missing_cfg_file or "").split("/")[0] or "group"
        given = next((value_of(o) for o in overrides if key_of(o) == group), "?")
        return f"unknown option '{given}' for {group}; {_nearest(given, exc.options)}"
    cause: BaseException = exc
    while cause.__cause__ is not None:
        cause = cause.__cause__
    text = str(cause).strip()
    first = text.splitlines()[0] if text else type(cause).__name__
    full_key = getattr(cause, "full_key", None)
    if text.startswith("Unexpected type for root"):  # an index into a value that is no list
        indexed = [o for o in overrides if re.search(r"\.\d+=", o)]
        if indexed:
            parent = key_of(indexed[0]).rsplit(".", 1)[0]
            return (
                f"'{indexed[0]}': {parent} is not a list here (null: the task's default); set "
                f"it whole, e.g. {parent}=[a,b,c]"
            )
    if "not in struct" in text or ("Key '" in first and "not in" in first):
        key = str(full_key or first)
        return f"unknown key '{key}'; {_key_hint(key, overrides)}"
    if full_key:
        return f"{full_key}: {first}"
    return " ".join(line.strip() for line in text.splitlines() if line.strip())


def _nearest(word: str, options: Sequence[str]) -> str:
    close = difflib.get_close_matches(word, list(options), n=1, cutoff=0.6)
    hint = f"did you mean {close[0]}? " if close else ""
    return f"{hint}choose one of: {', '.join(options)}"


def _key_hint(key: str, overrides: Sequence[str]) -> str:
    """The nearest keys of the config being composed (with the chosen task's own keys), or the
    keys where the unknown one was meant to go."""
    from coevo import tasks

    name = next((value_of(o) for o in reversed(overrides) if key_of(o) == "simulator"), "lifting")
    try:
        config = to_dict(Config(simulator=tasks.get(name).params()))
    except TaskError:
        config = to_dict(Config())
    keys = list(flatten(config))
    close = difflib.get_close_matches(key, keys, n=1, cutoff=0.75)
    if close:
        return f"did you mean {close[0]}?"
    prefix = key.rsplit(".", 1)[0] if "." in key else ""
    here = [k[len(prefix) + 1 :].split(".")[0] for k in keys if k.startswith(prefix + ".")]
    if not prefix or not here:
        return f"top-level keys: {', '.join(dict.fromkeys(k.split('.')[0] for k in keys))}"
    task = f" ({name})" if prefix == "simulator" else ""
    return f"keys of {prefix}{task}: {', '.join(dict.fromkeys(here))}"
