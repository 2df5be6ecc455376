"""Correctly rounded atan and tan in degrees (coevo.crmath), against 60-digit decimal values."""

from __future__ import annotations

import math
from decimal import Decimal, localcontext

import numpy as np
import pytest

from coevo.crmath import atan_degrees, tan_degrees


def _pi() -> Decimal:
    def atan_inv(n: int) -> Decimal:
        x = Decimal(1) / n
        term, total, k = x, x, 1
        while abs(term) > Decimal("1e-70"):
            term = -term / (n * n)
            k += 2
            total += term / k
        return total

    return 4 * (4 * atan_inv(5) - atan_inv(239))


def exact_atan_degrees(x: float) -> float:
    with localcontext() as ctx:
        ctx.prec = 70
        d = Decimal(x)
        invert = d > 1
        if invert:
            d = 1 / d
        halvings = 0
        while d > Decimal("0.05"):
            d = d / (1 + (1 + d * d).sqrt())
            halvings += 1
        term, total, k = d, d, 1
        while abs(term) > Decimal("1e-72"):
            term = -term * d * d
            k += 2
            total += term / k
        total *= 2**halvings
        if invert:
            total = _pi() / 2 - total
        return float(total * 180 / _pi())


def exact_tan_degrees(deg: float) -> float:
    with localcontext() as ctx:
        ctx.prec = 70
        t = Decimal(deg) * _pi() / 180
        s, c, term_s, term_c, k = t, Decimal(1), t, Decimal(1), 1
        while abs(term_s) > Decimal("1e-72") or abs(term_c) > Decimal("1e-72"):
            term_s = -term_s * t * t / ((k + 1) * (k + 2))
            term_c = -term_c * t * t / (k * (k + 1))
            s, c, k = s + term_s, c + term_c, k + 2
        return float(s / c)


def test_atan_degrees_is_correctly_rounded():
    rng = np.random.default_rng(7)
    xs = [*rng.uniform(0, 3, 400), *(10.0 ** rng.uniform(-10, 6, 200)), 1.0, 0.5, 2.0]
    for x in xs:
        assert atan_degrees(x) == exact_atan_degrees(float(x)), x
        assert atan_degrees(-x) == -atan_degrees(x)
    assert atan_degrees(1.0) == 45.0 and atan_degrees(0.0) == 0.0
    assert atan_degrees(math.inf) == 90.0 and math.isnan(atan_degrees(math.nan))


def test_atan_degrees_differs_from_libm_where_libm_rounds_twice():
    """math.degrees(math.atan(x)) rounds twice (and glibc's atan is not correctly rounded): on
    many inputs it is one unit in the last place off; the tilt must not depend on it."""
    rng = np.random.default_rng(3)
    xs = rng.uniform(0, 1.5, 2000)
    off = [x for x in xs if atan_degrees(x) != math.degrees(math.atan(x))]
    assert off  # it matters
    for x in off[:20]:
        assert atan_degrees(x) == exact_atan_degrees(float(x))


@pytest.mark.parametrize("deg", [0.5, 5.0, 8.0, 1.0, 30.0, 45.0, 60.0, 89.5, 1e-6, 0.0])
def test_tan_degrees_is_correctly_rounded(deg):
    assert tan_degrees(deg) == exact_tan_degrees(deg)


def test_tan_degrees_takes_angles_below_90():
    with pytest.raises(ValueError, match="0, 90"):
        tan_degrees(90.0)
