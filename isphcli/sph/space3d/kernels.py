"""Smoothing kernels in 3-D (docs/space3d.md, Kernels): the 2-D kernels' polynomials with the 3-D
normalisations, support 3h (quintic, every derivative operator) and 2h (cubic, the colour of Eq. 6).

α is the constant that makes ∫ W dV = 4π h³ α ∫₀^{support/h} P(q) q² dq = 1. For the quintic spline
∫₀³ [(3−q)⁵ − 6(2−q)⁵ + 15(1−q)⁵] q² dq = (2!·5!/8!)(3⁸ − 6·2⁸ + 15) = 30, so α = 1/(120 π h³) (Morris,
Fox & Zhu 1997); the value 3/(359 π h³) sometimes quoted integrates to 120/119.67 = 1.0028. For the cubic
spline ∫₀² P(q) q² dq = 1/4, so α = 1/(π h³).
"""

import math

from numba import njit

from ..kernels import CUBIC_SUPPORT, QUINTIC_SUPPORT

__all__ = ["CUBIC_SUPPORT", "QUINTIC_SUPPORT", "cubic_w", "lattice_number_density", "quintic_dwdr", "quintic_w"]


@njit(cache=True, inline="always")
def quintic_w(r, h):
    """Quintic spline W(r, h) in 3-D, α = 1/(120 π h³); branch-free, as the 2-D one, for the pair loops."""
    q = r / h
    alpha = 1.0 / (120.0 * math.pi * h * h * h)
    t3 = max(3.0 - q, 0.0)
    t2 = max(2.0 - q, 0.0)
    t1 = max(1.0 - q, 0.0)
    t3sq = t3 * t3
    t2sq = t2 * t2
    t1sq = t1 * t1
    return alpha * (t3sq * t3sq * t3 - 6.0 * t2sq * t2sq * t2 + 15.0 * t1sq * t1sq * t1)


@njit(cache=True, inline="always")
def quintic_dwdr(r, h):
    """Radial derivative dW/dr of the 3-D quintic spline (≤ 0), branch-free."""
    q = r / h
    alpha = 1.0 / (120.0 * math.pi * h * h * h)
    t3 = max(3.0 - q, 0.0)
    t2 = max(2.0 - q, 0.0)
    t1 = max(1.0 - q, 0.0)
    t3sq = t3 * t3
    t2sq = t2 * t2
    t1sq = t1 * t1
    return alpha * (-5.0 * t3sq * t3sq + 30.0 * t2sq * t2sq - 75.0 * t1sq * t1sq) / h


@njit(cache=True, inline="always")
def cubic_w(r, h):
    """Cubic spline W(r, h) in 3-D, α = 1/(π h³)."""
    q = r / h
    alpha = 1.0 / (math.pi * h * h * h)
    if q >= 2.0:
        return 0.0
    if q < 1.0:
        return alpha * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
    t = 2.0 - q
    return alpha * 0.25 * t * t * t


@njit(cache=True)
def lattice_number_density(dx, h):
    """ψ_L = Σ_j W(|r_j|, h) over the points r_j of the infinite simple cubic lattice of spacing dx, the origin
    included: the number density of the undisturbed fluid in 3-D."""
    m = int(math.ceil(QUINTIC_SUPPORT * h / dx))
    s = 0.0
    for i in range(-m, m + 1):
        for j in range(-m, m + 1):
            for k in range(-m, m + 1):
                s += quintic_w(math.sqrt((i * dx) ** 2 + (j * dx) ** 2 + (k * dx) ** 2), h)
    return s
