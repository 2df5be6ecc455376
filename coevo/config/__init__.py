"""The experiment's configuration: the schema (the one home of every default), Hydra composition
over ``conf/``, the checks made before any work, the effective config, and conversions.

- [`schema`][coevo.config.schema]: the dataclasses, their defaults and the cases;
- [`composition`][coevo.config.composition]: Hydra's Compose API, the composition cache, one-line
  errors;
- [`validate`][coevo.config.validate]: ranges and rules between keys;
- [`effective`][coevo.config.effective]: keys a case ignores, folded to its defaults;
- [`case_defaults`][coevo.config.case_defaults]: the default config of a case of a task;
- [`convert`][coevo.config.convert]: dicts and typed configs, hashes, flat keys;
- [`overrides`][coevo.config.overrides]: the keys of overrides, and the checks before composing;
- [`options`][coevo.config.options]: the config groups and ``conf/``.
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
