"""The effective config: keys that cannot change a run's numbers in its case ([`ignored`][]) are
folded to the defaults of its case and task ([`fold`][]) before its identity is made
(docs/configuration.md, the effective config; ``tests/config/test_effective.py`` proves it)."""

from __future__ import annotations

from copy import deepcopy
from typing import Any

from coevo.config.convert import format_value

# Keys of the co-evolution: they only act through breeding and trial draws of evolved behaviours.
EVOLUTION_KEYS = (
    "ga.method", "ga.population", "ga.elites", "ga.p_crossover", "ga.p_hard", "ga.p_soft",
    "ga.soft_scale", "ga.init_sigma", "ga.sampling", "ga.mutation_off_after", "ga.adapt.eta",
    "ga.adapt.theta", "ga.adapt.kappa", "ga.adapt.gamma", "ga.adapt.l1", "ga.adapt.l2",
    "ga.credit", "ga.credit_weight",
)  # fmt: skip
# Keys random search uses (docs/method.md §8): it draws fresh sets like the initial pools.
RANDOM_KEYS = ("ga.method", "ga.init_sigma")
# Keys that only act through the per-behaviour credit, which the one pool of sets does not use.
CREDIT_KEYS = ("ga.credit", "ga.credit_weight")
# Keys that only act through mutation (eqs 17, 18 and the rate adaptation 26, 27).
MUTATION_KEYS = (
    "ga.p_hard", "ga.p_soft", "ga.soft_scale", "ga.adapt.eta", "ga.adapt.theta", "ga.adapt.kappa",
    "ga.adapt.gamma", "ga.adapt.l1", "ga.adapt.l2",
)  # fmt: skip
# Keys the evolved structure pool uses when the behaviours are hand-designed (docs/method.md §9):
# its draws, selection, OX crossover, and swap mutation at the adapted hard-mutation rate.
STRUCTURE_POOL_KEYS = (
    "ga.population", "ga.elites", "ga.p_crossover", "ga.p_hard", "ga.sampling",
    "ga.mutation_off_after", "ga.adapt.eta", "ga.adapt.theta", "ga.adapt.kappa",
    "ga.adapt.gamma", "ga.adapt.l1", "ga.adapt.l2",
)  # fmt: skip
# Keys of behaviour learning (docs/method.md §10): they only act when the behaviours are learned.
BEHAVIOUR_LEARNING_KEYS = (
    "behaviours.alpha", "behaviours.epsilon", "behaviours.epsilon_decay", "behaviours.rule",
    "behaviours.discount", "behaviours.tables",
)  # fmt: skip
# Keys of structure learning: they only act when the structure is learned.
LEARNING_KEYS = (
    "structure.search", "structure.candidates", "structure.epsilon", "structure.alpha0",
    "structure.alpha_decay", "structure.prior", "structure.prior_weight",
)  # fmt: skip


def _get(config: dict, key: str) -> Any:
    node: Any = config
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def _set(config: dict, key: str, value: Any) -> None:
    *path, last = key.split(".")
    node = config
    for part in path:
        node = node[part]
    node[last] = deepcopy(value)


def ignored(config: dict) -> dict[str, str]:
    """The keys that cannot change this run's numbers, each with the reason (one clause)."""
    out: dict[str, str] = {}
    case = config.get("case")
    ga, st = config["ga"], config["structure"]
    evolved_structure = st["mode"] == "evolved"
    if config["behaviours"]["kind"] == "hand":
        for key in EVOLUTION_KEYS:
            if evolved_structure and key in STRUCTURE_POOL_KEYS:
                continue  # the structure pool is bred with them (docs/method.md §9)
            out[key] = f"case {case} runs the hand-designed behaviours: nothing evolves"
        if evolved_structure and ga["mutation_off_after"] == 0:
            for key in MUTATION_KEYS:
                if key in STRUCTURE_POOL_KEYS:
                    out[key] = "ga.mutation_off_after=0: no generation is bred with mutation"
    elif config["behaviours"]["kind"] == "learned":
        for key in EVOLUTION_KEYS:
            out[key] = f"case {case} learns its behaviours: nothing evolves"
        for key in ("structure.prior", "structure.prior_weight"):
            out[key] = f"case {case}'s robots keep their own tables for the whole run"
        if config["behaviours"]["epsilon"] == 0.0:
            out["behaviours.epsilon_decay"] = "behaviours.epsilon=0: nothing is explored"
        if config["behaviours"].get("rule", "bandit") == "bandit":
            out["behaviours.discount"] = "behaviours.rule=bandit has no discount (gamma = 0)"
    elif ga.get("method", "esp") == "random":
        for key in EVOLUTION_KEYS:
            if key not in RANDOM_KEYS:
                out[key] = "ga.method=random breeds nothing: every trial draws a fresh set"
    else:
        if ga.get("method", "esp") == "joint":
            for key in CREDIT_KEYS:
                out[key] = "ga.method=joint: a set's fitness is eq (14) for the whole set"
        if ga["mutation_off_after"] == 0:
            for key in MUTATION_KEYS:
                out[key] = "ga.mutation_off_after=0: no generation is bred with mutation"
    if st["mode"] == "fixed":
        for key in LEARNING_KEYS:
            out[key] = f"case {case} has a fixed structure: nothing is learned"
    elif evolved_structure:
        for key in (*LEARNING_KEYS, "structure.order"):
            out[key] = f"case {case} evolves its structure: nothing is learned"
    else:
        out["structure.order"] = (
            f"case {case} learns its structure (structure.order is the fixed one)"
        )
        if st["epsilon"] >= 1.0:
            for key in ("structure.search", "structure.candidates"):
                out[key] = "structure.epsilon=1 draws every episode's structure at random"
        elif st["search"] == "exact":
            out["structure.candidates"] = "structure.search=exact tries every structure"
    if config["behaviours"]["kind"] != "learned":
        for key in BEHAVIOUR_LEARNING_KEYS:
            out[key] = f"case {case} does not learn its behaviours"
    # The options beyond the paper (docs/beyond.md): each weight acts only with its rule.
    if st.get("prior", "none") != "inherited":
        out.setdefault("structure.prior_weight", "structure.prior is not inherited")
    if ga.get("credit", "shared") != "lifetime":
        out.setdefault("ga.credit_weight", "ga.credit is not lifetime")
    if ga.get("assess", 0) == 0:  # the rule of a best-so-far that is not kept (docs/method.md §9)
        out["ga.incumbent"] = "ga.assess=0: no best-so-far is kept"
    return out


def fold(config: dict, reference: dict) -> tuple[dict, list[str]]:
    """``config`` with every ignored key set to its value in ``reference`` (the defaults of the
    run's case and task), and a note for each key that was changed; ``config`` itself when no key
    changes (do not change it, copy it)."""
    folded, notes = config, []
    for key, reason in ignored(config).items():
        value, default = _get(config, key), _get(reference, key)
        if value != default and default is not None:
            folded = deepcopy(config) if folded is config else folded  # copied once, if at all
            _set(folded, key, default)
            notes.append(f"{key}={format_value(value)} is ignored: {reason}")
    return folded, notes
