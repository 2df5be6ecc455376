"""The experiment's configuration: the schema (the one home of every default), Hydra composition
over ``conf/``, the checks made before any work, the effective config, and conversions.

- :mod:`~coevo.config.schema`: the dataclasses, their defaults and the cases;
- :mod:`~coevo.config.composition`: Hydra's Compose API, the composition cache, one-line errors;
- :mod:`~coevo.config.validate`: ranges and rules between keys;
- :mod:`~coevo.config.effective`: keys a case ignores, folded to its defaults;
- :mod:`~coevo.config.case_defaults`: the default config of a case of a task;
- :mod:`~coevo.config.convert`: dicts and typed configs, hashes, flat keys;
- :mod:`~coevo.config.overrides`: the keys of overrides, and the checks before composing;
- :mod:`~coevo.config.options`: the config groups and ``conf/``.
"""

from coevo.exports import lazy

__getattr__, __dir__ = lazy(
    "coevo.config",
    {
        "defaults": "case_defaults",
        "compose": "composition",
        "compose_many": "composition",
        "config_hash": "convert",
        "flatten": "convert",
        "format_value": "convert",
        "group_hash": "convert",
        "to_config": "convert",
        "to_dict": "convert",
        "conf_dir": "options",
        "groups": "options",
        "CASES": "schema",
        "PAPER_CASES": "schema",
        "SEED_MAX": "schema",
        "AdaptConf": "schema",
        "BehavioursConf": "schema",
        "Case": "schema",
        "Config": "schema",
        "Credit": "schema",
        "GAConf": "schema",
        "Kind": "schema",
        "Method": "schema",
        "Mode": "schema",
        "Prior": "schema",
        "Sampling": "schema",
        "Search": "schema",
        "StructureConf": "schema",
        "ConfigError": "coevo.errors",
    },
)
