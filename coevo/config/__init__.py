"""The experiment's configuration: the schema (the one home of every default), Hydra composition
over ``conf/``, the checks made before any work, the effective config, and conversions.

- :mod:`~coevo.config.schema`: the dataclasses, their defaults and the cases;
- :mod:`~coevo.config.composition`: Hydra's Compose API, the composition cache, one-line errors;
- :mod:`~coevo.config.validate`: ranges and rules between keys;
- :mod:`~coevo.config.effective`: keys a case ignores, folded to its defaults;
- :mod:`~coevo.config.case_defaults`: the default config of a case of a task;
- :mod:`~coevo.config.convert`: dicts and typed configs, hashes, flat keys;
- :mod:`~coevo.config.overrides`: the keys of overrides, and the checks before composing;
- :mod:`~coevo.config.groups`: the config groups and ``conf/``.
"""

from coevo.config.case_defaults import defaults
from coevo.config.composition import compose, compose_many
from coevo.config.convert import (
    config_hash,
    flatten,
    format_value,
    group_hash,
    to_config,
    to_dict,
)
from coevo.config.groups import conf_dir, groups
from coevo.config.schema import (
    CASES,
    SEED_MAX,
    AdaptConf,
    BehavioursConf,
    Case,
    Config,
    Credit,
    GAConf,
    Kind,
    Mode,
    Prior,
    Sampling,
    Search,
    StructureConf,
)
from coevo.errors import ConfigError

__all__ = [
    "CASES", "SEED_MAX", "AdaptConf", "BehavioursConf", "Case", "Config", "ConfigError", "Credit",
    "GAConf", "Kind", "Mode", "Prior", "Sampling", "Search", "StructureConf", "compose",
    "compose_many", "conf_dir", "config_hash", "defaults", "flatten", "format_value", "group_hash",
    "groups", "to_config", "to_dict",
]  # fmt: skip
