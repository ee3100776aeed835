"""Smoothing kernels in 2D (docs/method.md, Kernel and h).

The quintic spline (support 3h) serves every derivative operator; the cubic spline (support 2h)
smooths the phase colour (Eq. 6).
"""

import math

from numba import njit

QUINTIC_SUPPORT = 3.0
CUBIC_SUPPORT = 2.0


@njit(cache=True, inline="always")
def quintic_w(r, h):
    """Quintic spline W(r, h), α = 7/(478 π h²); written without branches, which the pair loops
    would otherwise mispredict at every support boundary."""
    q = r / h
    alpha = 7.0 / (478.0 * math.pi * h * h)
    t3 = max(3.0 - q, 0.0)
    t2 = max(2.0 - q, 0.0)
    t1 = max(1.0 - q, 0.0)
    t3sq = t3 * t3
    t2sq = t2 * t2
    t1sq = t1 * t1
    return alpha * (t3sq * t3sq * t3 - 6.0 * t2sq * t2sq * t2 + 15.0 * t1sq * t1sq * t1)


@njit(cache=True, inline="always")
def quintic_dwdr(r, h):
    """Radial derivative dW/dr of the quintic spline (≤ 0), branch-free."""
    q = r / h
    alpha = 7.0 / (478.0 * math.pi * h * h)
    t3 = max(3.0 - q, 0.0)
    t2 = max(2.0 - q, 0.0)
    t1 = max(1.0 - q, 0.0)
    t3sq = t3 * t3
    t2sq = t2 * t2
    t1sq = t1 * t1
    return alpha * (-5.0 * t3sq * t3sq + 30.0 * t2sq * t2sq - 75.0 * t1sq * t1sq) / h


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


@njit(cache=True)
def lattice_number_density(dx, h):
    """ψ_L = Σ_j W(|r_j|, h) over the points r_j of the infinite square lattice of spacing dx, the origin included:
    the number density of the undisturbed fluid (docs/method.md, Fluid mass)."""
    m = int(math.ceil(QUINTIC_SUPPORT * h / dx))
    s = 0.0
    for i in range(-m, m + 1):
        for j in range(-m, m + 1):
            s += quintic_w(math.sqrt((i * dx) ** 2 + (j * dx) ** 2), h)
    return s
