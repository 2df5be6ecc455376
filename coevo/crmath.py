"""Correctly rounded ``atan`` and ``tan`` in degrees, the same bits on every machine
(docs/reproducibility.md): fixed-point integer arithmetic with 160 fraction bits, then one rounding
to the nearest double (exact unless the value lies within about 2**-150 of a midpoint)."""

from __future__ import annotations

import math

_F = 160  # fraction bits of the fixed-point numbers
_ONE = 1 << _F
_G = _F + 32  # guard bits for the constants


def _atan_inverse(n: int, bits: int) -> int:
    """atan(1 / n) in fixed point with ``bits`` fraction bits (Machin's series)."""
    x = (1 << bits) // n
    total, k, sign = x, 1, -1
    while x:
        x //= n * n
        k += 2
        total += sign * (x // k)
        sign = -sign
    return total


_PI_G = 4 * (4 * _atan_inverse(5, _G) - _atan_inverse(239, _G))  # Machin: pi = 16 atan(1/5) - ...
_PI = _PI_G >> (_G - _F)
_DEGREES = (180 << (_F + _G)) // _PI_G  # 180 / pi
_RADIANS = (_PI_G << _F) // (180 << _G)  # pi / 180


def _fixed(x: float) -> int:
    """A finite float >= 0 in fixed point (rounded down: exact for every |x| >= 2**-160)."""
    m, d = x.as_integer_ratio()
    return (m << _F) // d


def _atan(X: int) -> int:
    """atan of X / 2**F >= 0, in fixed point: halve the angle until X <= 1/8, then Taylor."""
    invert = X > _ONE
    if invert:  # atan(x) = pi/2 - atan(1/x)
        X = (_ONE * _ONE) // X
    halvings = 0
    while X > _ONE >> 3:  # atan(x) = 2 atan(x / (1 + sqrt(1 + x^2)))
        X = (X * _ONE) // (_ONE + math.isqrt(_ONE * _ONE + X * X))
        halvings += 1
    X2 = (X * X) >> _F
    term, total, n, sign = X, X, 1, -1
    while term:
        term = (term * X2) >> _F
        n += 2
        total += sign * (term // n)
        sign = -sign
    total <<= halvings
    return (_PI >> 1) - total if invert else total


def atan_degrees(x: float) -> float:
    """atan(x) in degrees, correctly rounded."""
    x = float(x)
    if x == 0.0 or not math.isfinite(x):  # 0, -0, nan; +-inf is +-90 exactly
        return math.copysign(90.0, x) if math.isinf(x) else x
    value = _atan(_fixed(abs(x))) * _DEGREES / (1 << (2 * _F))
    return value if x > 0 else -value


def tan_degrees(degrees: float) -> float:
    """tan(degrees * pi / 180), correctly rounded, for 0 <= degrees < 90."""
    degrees = float(degrees)
    if not 0.0 <= degrees < 90.0:
        raise ValueError(f"tan_degrees takes [0, 90) degrees, got {degrees}")
    theta = (_fixed(degrees) * _RADIANS) >> _F
    theta2 = (theta * theta) >> _F
    sine, cosine = theta, _ONE
    term_s, term_c, k = theta, _ONE, 1
    while term_s or term_c:  # sin and cos by Taylor: theta < pi/2
        term_s = -((term_s * theta2) >> _F) // ((k + 1) * (k + 2))
        term_c = -((term_c * theta2) >> _F) // (k * (k + 1))
        sine += term_s
        cosine += term_c
        k += 2
    return sine / cosine
