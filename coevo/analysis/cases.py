"""The paper's cases: their order (Fig. 3's numbering), names, labels and colours, the one place
every figure, table and report takes them from."""

from __future__ import annotations

from coevo.config import PAPER_CASES

CASE_ORDER = tuple(PAPER_CASES)  # 1) .. 4) as in the paper (other cases come after)
_SHOWN = {  # case -> (its name in the caption of the paper's Fig. 3, its colour everywhere)
    "evolve_learn": ("1) beh. evolution & str. learning", "#1f77b4"),  # matplotlib's first four
    "evolve_fixed": ("2) beh. evolution & hand-designed str.", "#ff7f0e"),
    "hand_learn": ("3) hand-designed beh. & str. learning", "#2ca02c"),
    "hand_fixed": ("4) hand-designed beh. & str.", "#d62728"),
    "evolve_evolve": ("beh. evolution & str. evolution", "#9467bd"),  # docs/method.md §9
    "hand_evolve": ("hand-designed beh. & str. evolution", "#8c564b"),
    "learn_fixed": ("beh. learning & hand-designed str.", "#e377c2"),  # docs/method.md §10
    "learn_learn": ("beh. learning & str. learning", "#17becf"),
}
CASE_COLOURS = {case: colour for case, (_, colour) in _SHOWN.items()}
_OTHER_COLOURS = ("#7f7f7f", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#9467bd")


def case_rank(case: str) -> int:
    """Position in the paper's order; unknown cases come after the four."""
    return CASE_ORDER.index(case) if case in CASE_ORDER else len(CASE_ORDER)


def case_label(case: str) -> str:
    """The paper's name of a case, e.g. ``"1) beh. evolution & str. learning"``."""
    return _SHOWN[case][0] if case in _SHOWN else case


def case_short(case: str) -> str:
    """A short name, e.g. ``"1) evolve_learn"``."""
    return f"{case_rank(case) + 1}) {case}" if case in CASE_ORDER else case


def case_colour(case: str) -> str:
    """The case's colour; a case outside these gets a stable colour of its own."""
    return CASE_COLOURS.get(case) or _OTHER_COLOURS[sum(map(ord, case)) % len(_OTHER_COLOURS)]
