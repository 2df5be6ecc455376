"""Property-based tests (Hypothesis) of the override grammar and of the command line: whatever is
typed, coevo answers with exit code 0 or 2 (one line on stderr), never a traceback, and writes
nothing with ``--cfg`` / ``--dry-run``.

The examples cover the whole grammar: key deletions (``~key``), additions (``+key``, ``++key``),
OmegaConf interpolations and resolvers (``${...}``), lists, dicts, quoted strings, repeated keys,
sweeps of every form (``a,b``, ``range(...)``, ``choice(...)``, ``interval(...)``, ``glob(...)``,
``shuffle``/``sort``/``tag``, ``seeds=...``), random text, and option combinations of every
command. ``HYPOTHESIS_PROFILE=thorough`` runs 40 times as many examples."""

from __future__ import annotations

import contextlib
import io
import math
import os
import sys
import tempfile
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from coevo import cli
from coevo.config import compose, flatten, groups, to_dict
from coevo.errors import SweepError
from coevo.sweeps import MAX_RUNS, expand

settings.register_profile(
    "default",
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
settings.register_profile(
    "thorough", deadline=None, suppress_health_check=[HealthCheck.too_slow], print_blob=True
)
PROFILE = os.environ.get("HYPOTHESIS_PROFILE", "default")
settings.load_profile(PROFILE)
SCALE = 40 if PROFILE == "thorough" else 1

KEYS = sorted(flatten(to_dict(compose([]))))
GROUPS = groups()
BAD_KEYS = ["ga.foo", "nope", "ga.adapt.zeta", "hydra.run.dir", "seeds", "ga..x", "1", "a b"]
RESOLVERS = [
    "${seed}",
    "${ga.population}",
    "${ga.nope}",
    "${oc.env:HOME}",
    "${oc.env:COEVO_UNSET_VARIABLE}",
    "${oc.env:COEVO_UNSET_VARIABLE,3}",
    "${oc.decode:'[1,2]'}",
    "${oc.decode:'{a: 1}'}",
    "${oc.select:ga.trials,5}",
    "${oc.dict.keys:ga}",
    "${oc.dict.values:ga.adapt}",
    "${now:%Y}",
    "${unknown:x}",
    "${}",
    "${",
    "}",
    "x${seed}",
    "${ga.trials}${seed}",
    "${oc.create:'{a: 1}'}",
]

numbers = st.one_of(
    st.integers(-(10**4), 10**4),
    st.integers(-(2**70), 2**70),
    st.floats(allow_nan=True, allow_infinity=True, width=32),
).map(lambda x: repr(x) if isinstance(x, float) else str(x))
words = st.one_of(
    st.sampled_from([o for opts in GROUPS.values() for o in opts] + ["true", "null", "Stop"]),
    st.text("abcxyz_-.:/*?'\"\\ ", max_size=6),
    st.text(max_size=4),  # any unicode: the lexer must cope
)
quoted = words.map(lambda w: "'" + w.replace("'", "") + "'")
resolvers = st.sampled_from(RESOLVERS)
atoms = st.one_of(numbers, words, quoted, resolvers, resolvers)
elements = st.recursive(
    atoms,
    lambda inner: st.one_of(
        st.lists(inner, max_size=3).map(lambda xs: "[" + ",".join(xs) + "]"),
        st.lists(st.tuples(st.sampled_from("abz"), inner), max_size=2).map(
            lambda kv: "{" + ",".join(f"{k}:{v}" for k, v in kv) + "}"
        ),
    ),
    max_leaves=4,
)
small = st.integers(-2, 4).map(str)
huge = st.sampled_from(["1000000", "1000000000", "10**9", "1e12", "inf", "nan", "-inf"])
GLOBS = [
    "*",
    "hand_*",
    "evolve_*",
    "nothing*",
    "*learn",
    "[hand_fixed,evolve_learn]",
    "*,exclude=hand_*",
]
STEPS = ["1", "2", "-1", "0", "0.5", "0.0", "-0.5"]


def sweep_values(bound: st.SearchStrategy[str]) -> tuple[st.SearchStrategy[str], ...]:
    """Every sweep form over range bounds ``bound``: (sweeps, ranges, seeds= values)."""
    ranges = st.one_of(
        st.tuples(bound, bound).map(lambda t: f"range({t[0]},{t[1]})"),
        st.tuples(bound, bound, st.sampled_from(STEPS)).map(
            lambda t: f"range({t[0]},{t[1]},{t[2]})"
        ),
        bound.map(lambda b: f"range({b})"),
    )
    listed = st.lists(atoms, min_size=2, max_size=3).map(",".join)
    sweeps = st.one_of(
        listed,
        ranges,
        st.sampled_from(GLOBS).map(lambda g: f"glob({g})"),
        st.lists(atoms, max_size=3).map(lambda xs: f"choice({','.join(xs)})"),
        st.tuples(bound, bound).map(lambda t: f"interval({t[0]},{t[1]})"),
        st.one_of(listed, ranges).map(lambda s: f"shuffle({s})"),
        listed.map(lambda s: f"sort({s})"),
        listed.map(lambda s: f"tag(t,{s})"),
    )
    seeds = st.one_of(
        st.tuples(bound, bound).map(lambda t: f"{t[0]}-{t[1]}"),
        st.sampled_from(["0-999999999", "5-2", "abc", "", "1,2,3", "3", "range(0,2)", "0 - 2"]),
        ranges,
    )
    return sweeps, ranges, seeds


# What the CLI is given: small sweeps, or ones so large that they must be refused before they
# are listed (a plannable sweep of 80 000 runs would only test patience). expand gets any size.
sweeps, ranges, seeds_values = sweep_values(st.one_of(small, small, small, huge))
any_sweeps, _, any_seeds = sweep_values(st.one_of(small, huge, numbers))
DEFAULTS = flatten(to_dict(compose([])))
ENUMS = {"behaviours.kind", "structure.mode", "structure.search", "ga.sampling", "simulator.name"}


def typed(key: str) -> st.SearchStrategy[str]:
    """A plausible value for ``key``: of its type, often in range, sometimes not."""
    default = DEFAULTS.get(key)
    if isinstance(default, bool):
        return st.sampled_from(["true", "false"])
    if isinstance(default, int):
        return st.integers(-2, 60).map(str)
    if isinstance(default, float):
        return st.floats(-0.5, 2.5).map(lambda f: f"{f:.3g}")
    if key == "structure.order":
        return st.permutations(DEFAULTS[key]).map(lambda xs: "[" + ",".join(xs[:5]) + "]")
    if isinstance(default, list):
        return st.lists(st.floats(0, 4).map(lambda f: f"{f:.2g}"), max_size=3).map(
            lambda xs: "[" + ",".join(xs) + "]"
        )
    if key in GROUPS:
        return st.sampled_from(GROUPS[key])
    options = {
        "behaviours.kind": ["evolved", "hand"],
        "structure.mode": ["learned", "fixed"],
        "structure.search": ["stochastic", "exact"],
        "ga.sampling": ["random", "balanced"],
    }
    return st.sampled_from(options.get(key, ["lifting", "other"]))  # fmt: skip


@st.composite
def overrides(draw, sweep: bool = False, hostile: bool = True) -> str:
    """One override of any form. ``hostile``: any kind (deletions, additions, ``seeds=``, random
    text, sweeps, values of any type); else well typed values and interpolations, so that whole
    lists reach composition, resolution and validation. ``sweep``: sweeps often."""
    kinds = ["set"] * 8 + (["delete", "seeds", "text", "group"] if hostile else ["group"])
    kind = draw(st.sampled_from(kinds))
    key = draw(st.sampled_from(KEYS) if kind != "group" else st.sampled_from(list(GROUPS)))
    if kind == "delete":
        return f"~{key}" + draw(st.sampled_from(["", "=" + draw(atoms)]))
    if kind == "seeds":
        return f"seeds={draw(seeds_values)}"
    if kind == "text":
        bad = st.sampled_from(BAD_KEYS).map(lambda k: k + "=1")
        return draw(st.one_of(st.text(max_size=12), bad))
    prefix = draw(st.sampled_from(["", "", "", "", "", "", "+", "++"])) if hostile else ""
    if not hostile:
        return f"{key}={draw(st.one_of(typed(key), typed(key), typed(key), resolvers))}"
    one = st.one_of(typed(key), typed(key), resolvers, elements)
    many = st.lists(one, min_size=2, max_size=3).map(",".join)
    value = draw(st.one_of(one, many, sweeps) if sweep else st.one_of(one, one, one, sweeps))
    return f"{prefix}{key}={value}"


# A config group given anything of the grammar: an option (of any group), a number, a bool or
# null, a list or dict (nested), an interpolation, a quoted word, a sweep; with a prefix (+, ++, ~)
# or a package (@x) now and then.
group_values = st.one_of(
    st.sampled_from([o for opts in GROUPS.values() for o in opts]),
    numbers,
    st.sampled_from(["true", "False", "null", "NaN", "-inf", "1e3", "int(3)", "[]", "{}"]),
    elements,
    resolvers,
    quoted,
    sweeps,
)


@st.composite
def group_overrides(draw) -> str:
    """One override of a config group (case, simulator, behaviours, structure, ga)."""
    prefix = draw(st.sampled_from(["", "", "", "", "+", "++", "~"]))
    package = draw(st.sampled_from(["", "", "", "", "@x", "@_global_"]))
    return f"{prefix}{draw(st.sampled_from(list(GROUPS)))}{package}={draw(group_values)}"


def call(argv: list[str]) -> tuple[int, str, str]:
    """Run ``coevo ARGV`` in this process, as the console script does."""
    out, err = io.StringIO(), io.StringIO()
    old = sys.argv
    sys.argv = ["coevo", *argv]
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = cli.main()
    finally:
        sys.argv = old
    return code, out.getvalue(), err.getvalue()


def check(argv: list[str], allowed=(0, 2)) -> tuple[int, str, str]:
    code, out, err = call(argv)
    assert "Traceback" not in out + err, (argv, out, err)
    assert code in allowed, (argv, code, out, err)
    if code == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: "), (argv, err)
    return code, out, err


@settings(max_examples=60 * SCALE)
@given(
    st.one_of(
        st.lists(overrides(hostile=False), min_size=1, max_size=3),
        st.lists(overrides(), max_size=3),
    )
)
def test_run_cfg_answers_every_override_list(items):
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "o"
        code, stdout, _ = check(["run", "--cfg", *items, "--out", str(out)])
        if code == 0:
            printed = yaml.safe_load(stdout)
            assert {"seed", "case", "ga", "structure", "simulator"} <= set(printed)
        assert not out.exists()


@settings(max_examples=25 * SCALE)
@given(st.lists(overrides(sweep=True), max_size=3), st.sampled_from([[], ["case=hand_fixed"]]))
def test_sweep_dry_run_answers_every_override_list(items, case):
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "o"
        check(["sweep", *case, *items, "--out", str(out), "--dry-run", "-q"])
        assert not out.exists()


@settings(max_examples=60 * SCALE)
@given(st.lists(group_overrides(), min_size=1, max_size=2), st.lists(overrides(), max_size=1))
def test_run_cfg_answers_every_group_override(groups_, others):
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "o"
        check(["run", "--cfg", *groups_, *others, "--out", str(out)])
        assert not out.exists()


@settings(max_examples=30 * SCALE)
@given(st.lists(group_overrides(), min_size=1, max_size=2))
def test_sweep_dry_run_answers_every_group_override(groups_):
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "o"
        check(["sweep", "--dry-run", "-q", "seed=0", *groups_, "--out", str(out)])
        assert not out.exists()


@settings(max_examples=30 * SCALE)
@given(st.lists(group_overrides(), min_size=1, max_size=2))
def test_optimum_answers_every_group_override(groups_):
    with tempfile.TemporaryDirectory() as tmp:
        blocker = Path(tmp) / "file"
        blocker.write_text("x")  # a config that composes stops at the folder: nothing searched
        check(["optimum", *groups_, "--out", str(blocker / "o"), "-q"], allowed=(2,))


@pytest.mark.parametrize("command", ["run", "sweep", "optimum"])
@pytest.mark.parametrize(
    "override, what",
    [
        ("ga=[1,2]", "a list"),
        ("ga=3", "a number"),
        ("simulator=1.5", "a number"),
        ("structure=true", "true/false"),
        ("behaviours=null", "null"),
        ("case=[hand_fixed]", "a list"),
        ("case={a: 1}", "a dict"),
        ("ga=${seed}", "an interpolation"),
        ("+simulator=[1]", "a list"),
        ("ga@x=int(3)", "a number"),
    ],
)
def test_a_config_group_takes_one_option_name(command, override, what, tmp_path):
    argv = [command, "seed=0", override, "--out", str(tmp_path / "o")]
    code, _, err = check([*argv, *(["--dry-run"] if command == "sweep" else [])])
    group = override.lstrip("+").split("=")[0].split("@")[0]
    assert code == 2 and f"{group} takes the name of one of its options, not {what}" in err, err
    assert ", ".join(GROUPS[group]) in err  # what is allowed


def test_a_group_override_that_names_an_option_or_sets_keys_still_composes():
    assert compose(["ga=paper", "simulator='navigation'"])["simulator"]["name"] == "navigation"
    assert compose(["ga={generations: 3}"])["ga"]["generations"] == 3  # the node's keys
    assert compose(["~ga", "case=hand_fixed"])["ga"]["generations"] == 40


def _size(value: str) -> int | None:
    """How many values a generated sweep value has, or None when it is not countable here."""
    try:
        return len(expand([f"ga.trials={value}", "case=hand_fixed"]))
    except SweepError:
        return None


@settings(max_examples=200 * SCALE)
@given(st.lists(st.tuples(st.sampled_from(KEYS), any_sweeps), max_size=3), any_seeds)
def test_expand_counts_before_listing(axes, seeds):
    """Either a one-line SweepError, or the cartesian product, never more than MAX_RUNS."""
    items = [f"{k}={v}" for k, v in axes] + [f"seeds={seeds}"]
    try:
        runs = expand(items)
    except SweepError as exc:
        assert "\n" not in str(exc) and str(exc)
        return
    assert 1 <= len(runs) <= MAX_RUNS
    last = {k: v for k, v in axes}  # a key given twice: the last counts
    sizes = [_size(v) for v in last.values()]
    if None not in sizes:
        assert len(runs) == 4 * math.prod(sizes) * _seed_count(seeds)


def _seed_count(seeds: str) -> int:
    return len(expand([f"seeds={seeds}", "case=hand_fixed"]))


OPTIONS = {
    "run": [
        ["--cfg"], ["--cfg", "job"], ["--cfg", "all"], ["--cfg", "hydra"], ["--force"], ["-q"],
        ["--threads", "2"], ["-t", "-1"], ["-t", "x"], ["--out"], ["--bogus"], ["-h"],
    ],
    "sweep": [
        ["--dry-run"], ["-n"], ["--force"], ["-q"], ["-j", "2"], ["--jobs", "-1"], ["-j", "x"],
        ["--backend", "loky"], ["--backend", "dask"], ["--backend", "ray"], ["-b"],
        ["--scheduler", "tcp://127.0.0.1:1"], ["-t", "1"], ["--bogus"], ["-h"],
    ],
    "plot": [
        ["--dpi", "10"], ["--dpi", "100"], ["--dpi", "x"], ["--where", "a=1"], ["--where", "a"],
        ["-w", "code_digest=x"], ["--digest", "abc"], ["--run", "/nonexistent"], ["--out"], ["-h"],
    ],
    "verify": [["-h"], ["--bogus"]],
    "bench": [["--repeats", "0"], ["--seeds", "0"], ["-r", "x"], ["--bogus"], ["-h"]],
}  # fmt: skip
ROOTS = ["/nonexistent/results", "EMPTY", "FILE", "/proc/nope"]  # --out also gets "" (.)


@settings(max_examples=80 * SCALE)
@given(
    st.sampled_from([*OPTIONS, "nocommand", "--version", "-h", "--show-completion"]),
    st.data(),
)
def test_option_combinations_never_trace_back(command, data):
    with tempfile.TemporaryDirectory() as tmp:
        empty, blocker = Path(tmp) / "empty", Path(tmp) / "file"
        empty.mkdir()
        blocker.write_text("x")
        paths = {"EMPTY": str(empty), "FILE": str(blocker)}
        argv = [command]
        for option in data.draw(st.lists(st.sampled_from(OPTIONS.get(command, [[]])), max_size=4)):
            argv += option
        # what keeps it light goes right after the command, where no option can swallow it
        if command in ("plot", "verify"):
            root = data.draw(st.sampled_from(ROOTS))
            argv.insert(1, paths.get(root, root))
        if command == "run":
            argv.insert(1, "--cfg")  # nothing heavy: the composed config only
        if command == "sweep":
            argv[1:1] = ["--dry-run", "case=hand_fixed", "seed=0", "ga.generations=1"]
        if command == "bench":
            argv.insert(1, "--bogus")  # never a real benchmark
        if command in ("run", "sweep") and data.draw(st.booleans()):
            argv[1:1] = ["--out", paths.get(r := data.draw(st.sampled_from([*ROOTS, ""])), r)]
        before = sorted(p.name for p in Path(tmp).rglob("*")), sorted(os.listdir())
        # typer's completion options exit 1 in one line where no shell can be detected (as in
        # this process): the environment, not the input
        completion = {"--show-completion", "--install-completion"} & set(argv)
        check(argv, allowed=(0, 1, 2) if completion else (0, 2))
        after = sorted(p.name for p in Path(tmp).rglob("*")), sorted(os.listdir())
        assert after == before, argv  # nothing written, here or in the working folder


@pytest.mark.parametrize(
    "argv",
    [
        ["run", "--cfg", "seed=${oc.env:COEVO_UNSET_VARIABLE}"],  # a resolver failing late
        ["run", "--cfg", "~seed"],  # a deleted key the run would need
        ["sweep", "--dry-run", "case=hand_fixed", "seed=range(5,5)"],  # an empty sweep
        ["sweep", "--dry-run", "seeds=0-999999999"],  # planned in memory until killed, before
        ["sweep", "--dry-run", "case=hand_fixed", "ga.p_hard=range(0,1,0.0)"],  # the same
        ["sweep", "--dry-run", "case=glob(hand_*)", "seed=0"],  # "ConfigLoader is not set"
    ],
)
def test_examples_that_used_to_trace_back_or_run_away(argv, tmp_path):
    code, _, err = check([*argv, "--out", str(tmp_path / "o")])
    assert code == (0 if "glob(hand_*)" in argv[-2] else 2), err
