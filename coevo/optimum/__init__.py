"""The yardstick: the best trial fitness (eq 13) any behaviour set reaches under a config, found by
[`search`][coevo.optimum.stages.search] in four stages (screen, refine, select, confirm) on common
random numbers, over all ``2 ** bits`` sets or a uniform sample of them (docs/optimum.md)."""

from coevo.exports import lazy

__getattr__, __dir__ = lazy(
    "coevo.optimum",
    {
        **dict.fromkeys(("Procedure", "JSON_NAME"), "procedure"),
        "search": "stages",
        **dict.fromkeys(("write", "decode_set", "find_optimum", "previous"), "store"),
        **dict.fromkeys(("scan_optima", "match_optimum"), "store"),
    },
)
