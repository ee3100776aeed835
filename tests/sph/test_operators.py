"""Patch tests of the corrected operators (Eqs. 13–17, isphcli/sph/pairs.py) on regular and randomly perturbed
lattices: exact for linear fields, the Laplacian of quadratics, a Taylor–Green field, and the harmonic pair mean's
flux across a jump."""

import numpy as np
import pytest


def _setup(make_lattice, make_operators, n=30, ratio=1.0, jitter=0.2, periodic=False, by_moment=False):
    dx = 1.0 / n
    h = ratio * dx
    x, y = make_lattice(n, dx, jitter=jitter, periodic=periodic)
    ops = make_operators(x, y, h, 1.0, periodic=periodic, by_moment=by_moment)
    # particles whose support lies fully inside the patch
    inner = (x > 3 * h + 2 * dx) & (x < 1 - 3 * h - 2 * dx) & (y > 3 * h + 2 * dx) & (y < 1 - 3 * h - 2 * dx)
    if periodic:
        inner[:] = True
    return ops, inner


@pytest.mark.parametrize("ratio", [1.0, 1.33, 1.5])
def test_gradient_reproduces_linear_field_everywhere(make_lattice, make_operators, ratio):
    ops, _ = _setup(make_lattice, make_operators, ratio=ratio)
    gx, gy = ops.gradient(2.5 * ops.x - 1.25 * ops.y + 0.7)
    ok = ~ops.singular
    # with a truncated support too: the correction is exact for linear fields wherever a_i is invertible
    assert np.max(np.abs(gx[ok] - 2.5)) < 1e-10
    assert np.max(np.abs(gy[ok] + 1.25)) < 1e-10
    assert ok.mean() > 0.99


def test_divergence_of_linear_field(make_lattice, make_operators):
    ops, _ = _setup(make_lattice, make_operators)
    d = ops.divergence(0.3 * ops.x + 2.0 * ops.y, -1.5 * ops.x + 0.9 * ops.y)
    assert np.max(np.abs(d[~ops.singular] - 1.2)) < 1e-10


@pytest.mark.parametrize("ratio", [1.0, 1.33, 1.5])
def test_laplacian_of_quadratic_on_a_lattice(make_lattice, make_operators, ratio):
    ops, inner = _setup(make_lattice, make_operators, n=40, ratio=ratio, jitter=0.0)
    f = ops.x ** 2 + ops.y ** 2
    out = ops.laplacian(np.ones_like(f), f)
    err = np.abs(out[inner] - 4.0) / 4.0
    # the remaining 0.7–0.9 % is the η² = 0.01 h² regularisation of Eq. (15)
    assert err.max() < 0.01, err.max()


@pytest.mark.parametrize("ratio", [1.0, 1.33, 1.5])
def test_second_moment_normalisation_is_exact_for_quadratics(make_lattice, make_operators, ratio):
    """With m_i in place of tr a_i (numerics.laplacian_normalisation = second_moment) the Laplacian of
    x² + y² is 4 to round-off on a lattice, the η² regularisation included."""
    ops, _ = _setup(make_lattice, make_operators, n=40, ratio=ratio, jitter=0.0, by_moment=True)
    f = ops.x ** 2 + ops.y ** 2
    out = ops.laplacian(np.ones_like(f), f)
    # particles whose neighbours all have full supports too (uniform V_j)
    m = 6 * ops.h + 1.0 / 40
    deep = (ops.x > m) & (ops.x < 1 - m) & (ops.y > m) & (ops.y < 1 - m)
    assert np.max(np.abs(out[deep] - 4.0)) < 1e-9


def test_laplacian_on_a_perturbed_lattice_is_first_order_in_disorder(make_lattice, make_operators):
    """Eq. (15) is not consistent on disordered particles: its pointwise error grows with the disorder
    (∝ |∇f| δ/h²), while its mean over a patch stays near 4. This records the property that the particle
    shifting of Eq. (20) exists to control."""
    errors = []
    means = []
    for jitter in (0.01, 0.02, 0.04):
        ops, inner = _setup(make_lattice, make_operators, n=40, ratio=1.5, jitter=jitter)
        f = ops.x ** 2 + ops.y ** 2
        out = ops.laplacian(np.ones_like(f), f)
        errors.append(np.sqrt(np.mean((out[inner] - 4.0) ** 2)) / 4.0)
        means.append(out[inner].mean())
    order = np.polyfit(np.log([0.01, 0.02, 0.04]), np.log(errors), 1)[0]
    assert 0.8 < order < 1.2, order
    assert np.allclose(means, 4.0, rtol=0.01), means


def test_a_taylor_green_field(make_lattice, make_operators):
    """u = (sin kx cos ky, −cos kx sin ky) on a periodic lattice, 40 particles a wavelength: ∇·u = 0 to round-off
    (the lattice's symmetry), ∇²u = −2k²u and the vorticity 2k sin kx sin ky within the kernel's smoothing error
    (measured 1.8 % and 2.1 % of their amplitudes at h = 1.33 Δx)."""
    ops, _ = _setup(make_lattice, make_operators, n=40, ratio=1.33, jitter=0.0, periodic=True)
    k = 2.0 * np.pi
    x, y = ops.x, ops.y
    u, v = np.sin(k * x) * np.cos(k * y), -np.cos(k * x) * np.sin(k * y)
    assert np.abs(ops.divergence(u, v)).max() < 1e-12 * k
    lap = ops.laplacian(np.ones_like(u), u)
    assert np.abs(lap + 2 * k * k * u).max() < 0.025 * 2 * k * k
    w = ops.vorticity(u, v)
    assert np.abs(w - 2 * k * np.sin(k * x) * np.sin(k * y)).max() < 0.03 * 2 * k


@pytest.mark.parametrize("offset", [0.0, 0.3])
def test_harmonic_mean_operator_conserves_flux_across_a_jump(make_lattice, make_operators, offset):
    """Steady diffusion through κ = 1 | 1000 between two Dirichlet strips: the discrete solution of
    ∇·(κ∇f) = 0 (Eqs. 15–16, matrix form) carries the exact series-resistance flux on both sides."""
    import scipy.sparse.linalg as spl

    n = 40
    dx = 1.0 / n
    h = dx
    x, y = make_lattice(n, dx)
    ops = make_operators(x, y, h, 1.0, periodic=True)
    x0 = 0.5 + offset * dx
    k_lo, k_hi = 1.0, 1000.0
    kappa = np.where(x < x0, k_lo, k_hi)
    G = ops.laplacian_matrix(kappa)
    lo, hi = x < 0.1, x > 0.9
    xa, xb = x[lo].max(), x[hi].min()
    q = 1.0 / ((x0 - xa) / k_lo + (xb - x0) / k_hi)
    exact = np.where(x < x0, 1.0 - q * (x - xa), q * (xb - x) / k_hi)
    exact = np.where(lo, 1.0, np.where(hi, 0.0, exact))
    free = ~(lo | hi)
    f = exact.copy()
    f[free] = spl.spsolve(G[free][:, free].tocsc(), -G[free][:, ~free] @ exact[~free])
    assert np.abs(f - exact)[free].max() < (0.005 if offset == 0 else 0.025)
    gx, _ = ops.gradient(f)
    flux_lo = -np.mean(k_lo * gx[(x > 0.2) & (x < 0.4)])
    flux_hi = -np.mean(k_hi * gx[(x > 0.6) & (x < 0.8)])
    tol = 0.01 if offset == 0 else 0.03
    assert flux_lo == pytest.approx(q, rel=tol)
    assert flux_hi == pytest.approx(q, rel=tol)
