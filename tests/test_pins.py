"""The tasks' numbers never change by accident: paper-size runs of the four cases of lifting (seeds
0 and 1) and of its search, exploration, sampling and task-constant variants give exactly the tables
pinned in ``pins/lifting.json`` (made by ``pins/make_lifting_pins.py`` before the task contract),
and the four cases of navigation and its reversed hand structure those of ``pins/navigation.json``
(made when the task landed)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent / "pins"))
import make_lifting_pins as pins

PINNED = {
    name: pin
    for file in pins.FILES
    for name, pin in json.loads((Path(pins.__file__).parent / file).read_text()).items()
}


@pytest.mark.parametrize("name", sorted(PINNED))
def test_numbers_are_pinned(name):
    want, got = PINNED[name], pins.compute(name)
    for column, values in want["generations"].items():
        assert column in got["generations"], f"{name}: generations.{column} is gone"
        a, b = np.array(values), np.array(got["generations"][column])
        if a.dtype.kind == "f":
            assert np.array_equal(a, b, equal_nan=True), f"{name}: generations.{column} changed"
        else:
            assert a.tolist() == b.tolist(), f"{name}: generations.{column} changed"
    for table in ("trials", "trajectory"):
        for column, digest in want[table].items():
            assert got[table].get(column) == digest, f"{name}: {table}.{column} changed"
    assert got["champion"] == want["champion"], f"{name}: the champion changed"
