"""Purely parallel subsumption: the highest active layer controls; none active -> -1."""

from __future__ import annotations

import numpy as np

from coevo.agent.subsumption import subsumption_controller

HAND = np.array([2, 4, 3, 1, 0])  # Stop, SlowDown, HurryUp, DontGoFast, PushMore (highest first)


def test_highest_active_layer_controls():
    # PushMore (bit 0) and HurryUp (bit 3) active: HurryUp sits higher (layer 2)
    assert subsumption_controller((1 << 0) | (1 << 3), HAND) == 2
    assert subsumption_controller(1 << 0, HAND) == 4
    assert subsumption_controller(0b11111, HAND) == 0  # Stop on top wins
    assert subsumption_controller(0, HAND) == -1  # nothing active: no controller


def test_the_controller_is_the_highest_active_layer_for_any_order():
    for order in (np.array([4, 0, 2, 1, 3]), np.array([1, 0]), np.array([2, 0, 3, 1])):
        for mask in range(1 << len(order)):
            active = [layer for layer, b in enumerate(order) if (mask >> b) & 1]
            assert subsumption_controller(mask, order) == (active[0] if active else -1)


def test_controller_codes_tabulate_every_structure():
    """codes[p, mask] = layer * 16 + behaviour of the highest active layer of structure p, or -1."""
    from coevo.agent.structure import permutations
    from coevo.agent.subsumption import controller_codes

    for n in (2, 4, 5):
        codes = controller_codes(n)
        perms = permutations(n)
        assert codes.shape == (len(perms), 1 << n) and codes.dtype == np.int8
        for p, order in enumerate(perms):
            for mask in range(1 << n):
                active = [layer for layer, b in enumerate(order) if (mask >> b) & 1]
                want = active[0] * 16 + order[active[0]] if active else -1
                assert codes[p, mask] == want
