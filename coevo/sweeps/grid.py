"""A sweep's runs: the product of its axes, by Hydra's override parser (docs/commands.md)."""

from __future__ import annotations

import decimal
import itertools
import math
import re
from collections.abc import Sequence

from coevo.config.composition import cache_get, cache_put
from coevo.config.options import groups
from coevo.config.overrides import check_keys, key_of, parse, value_of
from coevo.config.schema import PAPER_CASES
from coevo.errors import ConfigError, SweepError

MAX_RUNS = 100_000  # the largest sweep that is planned (every run composed and listed)


def desugar_seeds(overrides: Sequence[str]) -> list[str]:
    """Rewrite ``seeds=A-B`` (inclusive), ``seeds=A,B,C`` or ``seeds=N`` as a ``seed=`` axis."""
    given = [o for o in overrides if key_of(o) == "seeds"]
    if len(given) > 1:
        raise SweepError("seeds= given more than once")
    if not given:
        return list(overrides)
    if any(key_of(o) == "seed" for o in overrides):
        raise SweepError("give either seed= or seeds=, not both")
    text = value_of(given[0]).strip()
    if m := re.fullmatch(r"(\d+)\s*-\s*(\d+)", text):
        lo, hi = int(m[1]), int(m[2])
        if lo > hi:
            raise SweepError(f"seeds={text}: the range A-B needs A <= B")
        axis = f"seed=range({lo},{hi + 1})"
    elif re.fullmatch(r"\d+(\s*,\s*\d+)*", text):
        axis = f"seed={text.replace(' ', '')}"
    elif re.fullmatch(r"range\(.*\)", text):
        axis = f"seed={text}"
    else:
        raise SweepError(
            f"seeds={text} is not understood; use seeds=A-B (inclusive), seeds=A,B,C or "
            "seeds=range(A,B)"
        )
    return [axis if key_of(o) == "seeds" else o for o in overrides]


def expand(overrides: Sequence[str]) -> list[list[str]]:
    """The runs of a sweep: one list of single-value overrides per run, the product in the order
    the axes were given (a key given twice: the last); SweepError for an empty sweep or one of more
    than MAX_RUNS runs (counted first). Cached: Hydra's parser takes 0.1 s to load."""
    check_keys(overrides)
    word = ["#expand", str(MAX_RUNS), *overrides]
    if not isinstance(runs := cache_get(word), list):
        runs = _expand(overrides)
        cache_put(word, runs)
    return runs


def _expand(overrides: Sequence[str]) -> list[list[str]]:
    from hydra.errors import HydraException

    overrides = desugar_seeds(overrides)
    if not any(key_of(o) == "case" for o in overrides):
        overrides = ["case=" + ",".join(PAPER_CASES), *overrides]
    try:
        parsed = [_unglob(o) for o in parse(overrides)]
    except ConfigError as exc:
        raise SweepError(str(exc)) from None
    last = {o.get_key_element(): o for o in parsed}  # a key given twice: the last one counts
    try:
        sizes = {key: _size(o) for key, o in last.items()}
        if empty := [last[k].input_line for k, n in sizes.items() if n == 0]:
            raise SweepError(f"'{empty[0]}' has no values: the sweep would run nothing")
        if (total := math.prod(sizes.values())) > MAX_RUNS:
            raise SweepError(
                f"the sweep has {total:,} runs, more than the {MAX_RUNS:,} coevo plans at once; "
                "split it into smaller sweeps"
            )
        axes = [
            [f"{key}={v}" for v in o.sweep_string_iterator()]
            if o.is_sweep_override()
            else [f"{key}={o.get_value_element_as_str()}"]
            for key, o in last.items()
        ]
    except SweepError:
        raise
    except (HydraException, ValueError, TypeError) as exc:  # e.g. range(0,3,0)
        raise SweepError(" ".join(str(exc).split()) or type(exc).__name__) from None
    return [list(run) for run in itertools.product(*axes)]


def _size(override) -> int:
    """The number of values of one override, counted without listing a range."""
    from hydra.core.override_parser.types import RangeSweep

    if not override.is_sweep_override():
        return 1
    if not override.is_discrete_sweep():
        raise SweepError(
            f"'{override.input_line}': interval() is a continuous range; coevo sweep takes "
            "a,b,c, choice(...), range(...) and glob(...)"
        )
    value = override.value()
    if isinstance(value, RangeSweep):
        try:
            start, stop, step = (decimal.Decimal(v) for v in (value.start, value.stop, value.step))
            count = None if step == 0 else max(0, math.ceil((stop - start) / step))
        except (ArithmeticError, ValueError, TypeError):
            raise SweepError(f"'{override.input_line}': range() needs finite numbers") from None
        if count is None:
            raise SweepError(f"'{override.input_line}': range() arg 3 must not be zero (the step)")
        return count
    return sum(1 for _ in override.sweep_string_iterator())


def _unglob(override):
    """A ``glob(...)`` sweep of a config group, as the sweep of the group's matching options."""
    from hydra.core.override_parser.types import Glob

    value = override.value() if override.is_sweep_override() else None
    if not isinstance(value, Glob):
        return override
    options = groups()
    key = override.key_or_group
    if key not in options:
        raise SweepError(
            f"'{override.input_line}': glob() picks options of a config group; groups: "
            f"{', '.join(options)}"
        )
    chosen = value.filter(options[key])
    if not chosen:
        raise SweepError(
            f"'{override.input_line}' matches no option of {key}: {', '.join(options[key])}"
        )
    return parse([f"{override.get_key_element()}={','.join(chosen)}"])[0]
