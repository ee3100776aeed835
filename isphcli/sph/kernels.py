"""Smoothing kernels in 2D (METHOD.md §2).

The quintic spline (support 3h) serves every derivative operator; the cubic spline (support 2h)
smooths the phase colour (Eq. 6).
"""

import math

from numba import njit

QUINTIC_SUPPORT = 3.0
CUBIC_SUPPORT = 2.0


@njit(cache=True, inline="always")
def quintic_w(r, h):
    """Quintic spline W(r, h), α = 7/(478 π h²)."""
    q = r / h
    alpha = 7.0 / (478.0 * math.pi * h * h)
    if q >= 3.0:
        return 0.0
    t3 = 3.0 - q
    w = t3 * t3 * t3 * t3 * t3
    if q < 2.0:
        t2 = 2.0 - q
        w -= 6.0 * t2 * t2 * t2 * t2 * t2
        if q < 1.0:
            t1 = 1.0 - q
            w += 15.0 * t1 * t1 * t1 * t1 * t1
    return alpha * w


@njit(cache=True, inline="always")
def quintic_dwdr(r, h):
    """Radial derivative dW/dr of the quintic spline (≤ 0)."""
    q = r / h
    alpha = 7.0 / (478.0 * math.pi * h * h)
    if q >= 3.0:
        return 0.0
    t3 = 3.0 - q
    d = -5.0 * t3 * t3 * t3 * t3
    if q < 2.0:
        t2 = 2.0 - q
        d += 30.0 * t2 * t2 * t2 * t2
        if q < 1.0:
            t1 = 1.0 - q
            d -= 75.0 * t1 * t1 * t1 * t1
    return alpha * d / h


@njit(cache=True, inline="always")
def cubic_w(r, h):
    """Cubic spline W(r, h), α = 10/(7 π h²)."""
    q = r / h
    alpha = 10.0 / (7.0 * math.pi * h * h)
    if q >= 2.0:
        return 0.0
    if q < 1.0:
        return alpha * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
    t = 2.0 - q
    return alpha * 0.25 * t * t * t
