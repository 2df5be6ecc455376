"""Random search (``ga.method=random``, docs/method.md §8): fresh sets with the initial pools'
distribution, one per trial."""

from __future__ import annotations

import numpy as np
import pytest

from coevo.evolution.random_search import random_sets


def test_random_sets_have_the_init_distribution_one_per_trial():
    members, tables = random_sets(np.random.default_rng(0), 3000, (1, 6, 2), 2.5)
    assert members.shape == (3000, 3) and (members == np.arange(3000)[:, None]).all()
    assert [t.shape for t in tables] == [(3000, s, 2) for s in (1, 6, 2)]
    for t in tables:  # N(0, 2.5^2) entries, as init_pools and hard mutation (eq 17)
        assert t.mean() == pytest.approx(0.0, abs=0.05) and t.std() == pytest.approx(2.5, rel=0.03)
    x = tables[1].reshape(3000, -1)
    assert np.abs(np.corrcoef(x.T) - np.eye(12)).max() < 0.08  # independent entries


def test_random_sets_are_the_streams_draws():
    """The draws are those of the stream given, in kind order: the same stream gives the same
    sets, another stream (the next generation's) other ones."""
    a = random_sets(np.random.default_rng(7), 5, (2, 3), 1.0)[1]
    b = random_sets(np.random.default_rng(7), 5, (2, 3), 1.0)[1]
    c = random_sets(np.random.default_rng(8), 5, (2, 3), 1.0)[1]
    rng = np.random.default_rng(7)
    by_hand = [rng.normal(0.0, 1.0, (5, 2, 2)), rng.normal(0.0, 1.0, (5, 3, 2))]
    for x, y, z, h in zip(a, b, c, by_hand, strict=True):
        assert np.array_equal(x, y) and np.array_equal(x, h) and not np.array_equal(x, z)
