"""The paper's four cases: their order (Fig. 3's numbering), names, labels and colours. Every
figure, table and report takes them from here, so a case keeps one colour and one name
everywhere."""

from __future__ import annotations

from coevo.config import CASES, PAPER_CASES

CASE_ORDER = tuple(PAPER_CASES)  # 1) .. 4) as in the paper (other cases come after)
CASE_KEYS = CASES  # case -> (behaviours.kind, structure.mode): what the case itself sets
CASE_LABELS = {  # as in the caption of the paper's Fig. 3
    "evolve_learn": "1) beh. evolution & str. learning",
    "evolve_fixed": "2) beh. evolution & hand-designed str.",
    "hand_learn": "3) hand-designed beh. & str. learning",
    "hand_fixed": "4) hand-designed beh. & str.",
    "evolve_evolve": "beh. evolution & str. evolution",  # docs/method.md §9
    "hand_evolve": "hand-designed beh. & str. evolution",
    "learn_fixed": "beh. learning & hand-designed str.",  # docs/method.md §10
    "learn_learn": "beh. learning & str. learning",
}
CASE_COLOURS = {  # fixed per case (matplotlib's first four), whatever else is in the results
    "evolve_learn": "#1f77b4",
    "evolve_fixed": "#ff7f0e",
    "hand_learn": "#2ca02c",
    "hand_fixed": "#d62728",
    "evolve_evolve": "#9467bd",
    "hand_evolve": "#8c564b",
    "learn_fixed": "#e377c2",
    "learn_learn": "#17becf",
}
_OTHER_COLOURS = ("#7f7f7f", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#9467bd")


def case_rank(case: str) -> int:
    """Position in the paper's order; unknown cases come after the four."""
    return CASE_ORDER.index(case) if case in CASE_ORDER else len(CASE_ORDER)


def case_label(case: str) -> str:
    """The paper's name of a case, e.g. ``"1) beh. evolution & str. learning"``."""
    return CASE_LABELS.get(case, case)


def case_short(case: str) -> str:
    """A short name, e.g. ``"1) evolve_learn"``."""
    return f"{case_rank(case) + 1}) {case}" if case in CASE_ORDER else case


def case_colour(case: str) -> str:
    """The case's colour; a case outside the paper's four gets a stable colour of its own."""
    if case in CASE_COLOURS:
        return CASE_COLOURS[case]
    return _OTHER_COLOURS[sum(map(ord, case)) % len(_OTHER_COLOURS)]
