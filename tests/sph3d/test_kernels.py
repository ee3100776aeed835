"""The 3-D kernels (isphcli/sph/space3d/kernels.py) integrate to one over space, their derivative is dW/dr,
and the simple cubic lattice's number density is near 1/Δx³."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from isphcli.sph.space3d.kernels import cubic_w, lattice_number_density, quintic_dwdr, quintic_w


def _volume_integral(w, h, support):
    # 4π ∫ W r² dr, split at the knots where the piecewise polynomial changes
    knots = [k * h for k in range(1, int(support))]
    value, _ = quad(lambda r: 4.0 * math.pi * r * r * w(r, h), 0.0, support * h, points=knots, epsabs=0.0,
                    epsrel=1e-12, limit=200)
    return value


@pytest.mark.parametrize("h", [0.013, 0.7, 2.0])
def test_the_kernels_integrate_to_one(h):
    # measured: |∫W dV − 1| ≤ 4.5e-16 for both (α = 1/(120π h³) and 1/(π h³))
    assert abs(_volume_integral(quintic_w, h, 3.0) - 1.0) < 1e-6
    assert abs(_volume_integral(cubic_w, h, 2.0) - 1.0) < 1e-6


def test_quintic_derivative_is_a_finite_difference_of_w_and_the_support_ends_at_3h():
    h = 0.7
    for r in np.linspace(0.05, 2.95, 59) * h:
        eps = 1e-6 * h
        fd = (quintic_w(r + eps, h) - quintic_w(r - eps, h)) / (2 * eps)
        assert quintic_dwdr(r, h) == pytest.approx(fd, rel=1e-6, abs=1e-9 / h ** 4)
    assert quintic_w(1.5, 0.5) == 0.0 and quintic_dwdr(1.5, 0.5) == 0.0  # q = 3 exactly
    assert quintic_w(3.01 * h, h) == 0.0 and cubic_w(2.0 * h, h) == 0.0


@pytest.mark.parametrize("ratio", [1.0, 1.33, 1.5])
def test_lattice_number_density_is_near_one_per_cell(ratio):
    # measured ψ_L Δx³ − 1: −2.0e-5, −1.2e-4, 7.7e-5 at h/Δx = 1, 1.33, 1.5 (the lattice quadrature of ∫W dV)
    dx = 0.1
    psi = lattice_number_density(dx, ratio * dx)
    assert abs(psi * dx ** 3 - 1.0) < 5e-4
    # the same sum written out: every lattice point within the support
    m = 5
    g = np.arange(-m, m + 1) * dx
    r = np.sqrt(sum(a ** 2 for a in np.meshgrid(g, g, g, indexing="ij"))).ravel()
    assert psi == pytest.approx(sum(quintic_w(v, ratio * dx) for v in r), rel=1e-12)
