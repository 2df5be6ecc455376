"""The experiment's configuration: the schema (the one home of every default), Hydra composition
over ``conf/``, the checks made before any work, the effective config, and conversions."""

from coevo.exports import lazy

__getattr__, __dir__ = lazy(
    "coevo.config",
    {
        "defaults": "case_defaults",
        "ConfigError": "coevo.errors",
        **dict.fromkeys(("compose", "compose_many"), "composition"),
        **dict.fromkeys(
            ("config_hash", "flatten", "format_value", "group_hash", "to_config", "to_dict"),
            "convert",
        ),
        **dict.fromkeys(("conf_dir", "groups"), "options"),
        **dict.fromkeys(("CASES", "PAPER_CASES", "SEED_MAX", "Case", "Config"), "schema"),
        **dict.fromkeys(("AdaptConf", "BehavioursConf", "GAConf", "StructureConf"), "schema"),
        **dict.fromkeys(("Credit", "Kind", "Method", "Mode", "Prior"), "schema"),  # the enums
        **dict.fromkeys(("Sampling", "Search"), "schema"),
    },
)
