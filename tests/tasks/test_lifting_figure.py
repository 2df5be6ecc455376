"""The lifting task's trajectory figure (Fig. 4), reached through ``TASK.presentation.figure``: it
draws the trajectory table's numbers, the controlling behaviours and the champion's structures."""

from __future__ import annotations

import importlib

import numpy as np
import pytest
from synthetic_runs import HAND, SWAP, trajectory

from coevo import tasks
from coevo.tasks.lifting.figure import trajectory_figure


def _by_gid(artists, gid: str):
    found = [a for a in artists if a.get_gid() == gid]
    assert len(found) == 1, f"{gid}: {[a.get_gid() for a in artists]}"
    return found[0]


def test_task_names_its_figure() -> None:
    module, _, name = tasks.get("lifting").presentation.figure.partition(":")
    assert getattr(importlib.import_module(module), name) is trajectory_figure


def test_fig4_draws_the_trajectory() -> None:
    traj = trajectory("evolve_learn", 2)
    config = {"simulator": {"z_goal": 2.5, "tau0": 7.0}}
    structures = [HAND.split(">"), SWAP.split(">"), HAND.split(">")]
    fig = trajectory_figure(traj, config, structures, "title")
    ax_z, ax_t, ax_c = fig.axes[:3]
    for r in range(3):
        z = traj[traj["robot"] == r].sort_values("step")["z"].to_numpy()
        np.testing.assert_allclose(_by_gid(ax_z.get_lines(), f"z:{r}").get_ydata(), z)
    # the config's own goal height and tilt threshold, not the defaults
    np.testing.assert_allclose(_by_gid(ax_z.get_lines(), "z_goal").get_ydata(), [2.5, 2.5])
    np.testing.assert_allclose(_by_gid(ax_t.get_lines(), "tau0").get_ydata(), [7.0, 7.0])
    tilt = _by_gid(ax_t.get_lines(), "tilt")
    np.testing.assert_allclose(tilt.get_ydata(), 10.0 - 2 * np.arange(5))
    image = _by_gid(ax_c.images, "controlling")
    order = list(tasks.get("lifting").hand_order)
    code = {n: i for i, n in enumerate([*order, "none"])}
    expected = [
        [code[n] for n in row]
        for row in (
            ["none", "HurryUp", "PushMore", "Stop", "Stop"],
            ["none", "SlowDown", "SlowDown", "DontGoFast", "Stop"],
            ["none", "PushMore", "PushMore", "PushMore", "none"],
        )
    ]
    np.testing.assert_array_equal(np.asarray(image.get_array()), expected)
    colours = image.get_cmap().colors
    assert colours[code["Stop"]] == tasks.get("lifting").colour("Stop")  # the task's colours
    right = _by_gid(fig.axes, "structures")
    labels = [t.get_text() for t in right.get_yticklabels()]
    assert labels == ["St>SD>HU>DGF>PM", "SD>St>HU>DGF>PM", "St>SD>HU>DGF>PM"]
    assert fig._suptitle.get_text() == "title"


def test_missing_columns_are_a_value_error() -> None:
    traj = trajectory("evolve_learn", 0).drop(columns=["tilt"])
    with pytest.raises(ValueError, match="lacks tilt"):
        trajectory_figure(traj, {}, None, "t")
