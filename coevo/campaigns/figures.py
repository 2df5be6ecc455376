"""A campaign's figures (docs/campaigns.md, "Figures"), drawn by coevo from the campaign's own
tables, one set a setting: the curves against robot-steps (mean and best-so-far, a panel a method),
the fixed-target ECDFs and the performance profiles (as a share of the campaign's ceiling)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from coevo.analysis import campaign_figures as draw
from coevo.campaigns.spec import SETTINGS, CampaignConf

FIGURES = "figures"  # below the campaign's folder


def draw_all(c: CampaignConf, here: Path, scores: pd.DataFrame, lines: pd.DataFrame) -> list[Path]:
    """Every figure of the campaign into ``here/figures``; the paths written."""
    into = here / FIGURES
    into.mkdir(parents=True, exist_ok=True)
    made = []
    ceiling: dict = dict(c.ceiling)
    for setting in SETTINGS:
        frame = lines[lines.setting == setting]
        if frame.empty:
            continue
        made.append(draw.curves(frame, into / f"{setting}_curves_mean.png", "fitness_mean"))
        if frame.best_so_far.notna().any():
            made.append(draw.curves(frame, into / f"{setting}_curves_best.png", "best_so_far"))
        if ceiling:
            made.append(draw.fixed_target(frame, ceiling, into / f"{setting}_fixed_target.png"))
            final = scores[scores.setting == setting]
            final = final[["task", "method", "seed", "final_mean"]].rename(
                columns={"final_mean": "score"}
            )
            made.append(draw.profiles(final, ceiling, into / f"{setting}_profiles.png"))
    return made
