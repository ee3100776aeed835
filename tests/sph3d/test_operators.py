"""Patch tests of the 3-D corrected operators (Eqs. 13–17, isphcli/sph/space3d/pairs.py) on simple cubic lattices,
regular and randomly perturbed: exact for linear fields everywhere, the Laplacian of quadratics and its order of
convergence for a smooth field, and no viscous force on a rigid motion.

"Interior" below: particles whose neighbours all have full supports (with h = Δx, more than 3h + Δx from every
wall), where the volumes V_j are uniform on a lattice."""

import numpy as np
import pytest

N = 12  # particles per axis of the walled patches


def _setup(make_lattice, make_operators, n=N, ratio=1.0, jitter=0.1, periodic=False, by_moment=False):
    dx = 1.0 / n
    h = ratio * dx
    x, y, z = make_lattice(n, dx, jitter=jitter, periodic=periodic)
    ops = make_operators(x, y, z, h, 1.0, periodic=periodic, by_moment=by_moment)
    m = 3 * h + dx
    interior = np.all([(a > m) & (a < 1 - m) for a in (x, y, z)], axis=0) if not periodic else np.ones(x.size, bool)
    return ops, interior


@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("ratio", [1.0, 1.5])
def test_gradient_and_divergence_are_exact_for_linear_fields_everywhere(make_lattice, make_operators, periodic,
                                                                        ratio):
    """a_i⁻¹ undoes whatever the neighbourhood does to a linear field, the walls' truncated supports included
    (measured: errors below 1e-14 at every particle, none singular)."""
    ops, _ = _setup(make_lattice, make_operators, ratio=ratio, periodic=periodic)
    x, y, z = ops.x, ops.y, ops.z
    assert not ops.singular.any()
    if periodic:
        # a linear field is not periodic: only particles whose supports stay clear of the seam see one
        ok = np.all([(a > 3 * ops.h + 0.05) & (a < 1 - 3 * ops.h - 0.05) for a in (x, y, z)], axis=0)
    else:
        ok = np.ones(ops.n, bool)
    g = ops.gradient(2.5 * x - 1.25 * y + 0.7 * z + 0.3)
    for got, want in zip(g, (2.5, -1.25, 0.7)):
        assert np.abs(got[ok] - want).max() < 1e-10
    div = ops.divergence(0.3 * x + 2.0 * y - z, -1.5 * x + 0.9 * y + 0.4 * z, x + y - 0.2 * z)
    assert np.abs(div[ok] - 1.0).max() < 1e-10


@pytest.mark.parametrize("by_moment", [False, True])
def test_laplacian_of_quadratics_on_a_lattice(make_lattice, make_operators, by_moment):
    """x² + 2y² − 3z² (∇² = 0) to round-off at interior particles (the cubic lattice's symmetry); x² + y² + z²
    (∇² = 6) to round-off with the second-moment normalisation, and low by the η² = 0.01 h² regularisation with
    tr a_i (measured 0.557 % at h = Δx)."""
    ops, interior = _setup(make_lattice, make_operators, n=15, jitter=0.0, by_moment=by_moment)
    x, y, z = ops.x, ops.y, ops.z
    assert np.abs(ops.laplacian(1.0, x ** 2 + 2 * y ** 2 - 3 * z ** 2)[interior]).max() < 1e-11
    err = np.abs(ops.laplacian(1.0, x ** 2 + y ** 2 + z ** 2)[interior] - 6.0) / 6.0
    if by_moment:
        assert err.max() < 1e-12
    else:
        assert 0.005 < err.min() and err.max() < 0.006


def test_laplacian_on_a_perturbed_lattice_is_first_order_in_disorder(make_lattice, make_operators):
    """As in 2-D, Eq. (15) is not consistent on disordered particles: the pointwise error of ∇²(x² + y² + z²)
    grows as the disorder δ (∝ |∇f| δ/h²; measured rms 2.5 %, 5.0 %, 9.9 % at δ = 0.01, 0.02, 0.04 Δx, order
    1.00), while its mean over the interior stays near 6 (measured 5.995, 5.991, 5.982)."""
    errors, means = [], []
    for jitter in (0.01, 0.02, 0.04):
        ops, interior = _setup(make_lattice, make_operators, n=15, jitter=jitter, by_moment=True)
        out = ops.laplacian(1.0, ops.x ** 2 + ops.y ** 2 + ops.z ** 2)[interior]
        errors.append(np.sqrt(np.mean((out - 6.0) ** 2)) / 6.0)
        means.append(out.mean())
    order = np.polyfit(np.log([0.01, 0.02, 0.04]), np.log(errors), 1)[0]
    assert 0.9 < order < 1.1, order
    assert np.allclose(means, 6.0, rtol=0.005), means


@pytest.mark.parametrize("by_moment,measured", [(True, 1.95), (False, 1.69)])
def test_laplacian_of_a_smooth_field_converges_on_the_periodic_lattice(make_lattice, make_operators, by_moment,
                                                                       measured):
    """f = sin(kx + 0.3) + cos(ky) + sin(kz + 1.1), k = 2π, on the periodic lattice at h = Δx, n = 8, 10, 12, 15:
    the error max|∇²f + k²f| / (k² max|f|) falls as h^p. Measured with the second-moment normalisation
    6.90e-2, 4.49e-2, 3.14e-2, 2.02e-2 (p = 1.95, local 1.93, 1.95, 1.97 → 2); with tr a_i 7.42e-2, 5.02e-2,
    3.68e-2, 2.57e-2 (p = 1.69, local 1.75, 1.70, 1.61: its η² error, 0.56 % of k²f, is a floor). The bound
    asserted is measured − 0.25. On a perturbed lattice (δ = 0.1 Δx) the same error grows as 1/h instead
    (p = −1.0, see the test above)."""
    ns = (8, 10, 12, 15)
    k = 2.0 * np.pi
    errors = []
    for n in ns:
        ops, _ = _setup(make_lattice, make_operators, n=n, jitter=0.0, periodic=True, by_moment=by_moment)
        f = np.sin(k * ops.x + 0.3) + np.cos(k * ops.y) + np.sin(k * ops.z + 1.1)
        errors.append(np.abs(ops.laplacian(1.0, f) + k * k * f).max() / (k * k * np.abs(f).max()))
    order = -np.polyfit(np.log(ns), np.log(errors), 1)[0]
    assert order > measured - 0.25, (order, errors)
    assert errors[-1] < 0.03


def test_rigid_motion_feels_no_viscous_force_at_interior_particles(make_lattice, make_operators):
    """u = U + ω × (r − r₀) is linear, so ∇²u = 0: the Laplacian form of the viscous term is zero at interior
    particles of a lattice to round-off relative to μ|ω|/h (measured 2.2e-15), component by component. Next to
    the walls and on a perturbed lattice it is not (measured 2.4 and 0.2 μ|ω|/h): the Laplacian form is not
    exact for linear fields there, which is what the 2-D stress and body-relative forms address."""
    ops, interior = _setup(make_lattice, make_operators, n=15, jitter=0.0)
    U = np.array([0.3, -0.2, 0.5])
    omega = np.array([1.1, -0.7, 2.0])
    r = np.stack([ops.x, ops.y, ops.z], axis=1) - np.array([0.4, 0.55, 0.5])
    u = U + np.cross(omega, r)
    mu = 2.5
    scale = mu * np.linalg.norm(omega) / ops.h
    force = ops.viscous_force(mu, u[:, 0], u[:, 1], u[:, 2])
    for component in force:
        assert np.abs(component[interior]).max() < 1e-12 * scale
    # a uniform translation, every particle: every pair difference is zero
    assert all(np.all(c == 0.0) for c in ops.viscous_force(mu, U[0], U[1], U[2]))
    # componentwise: each component is the scalar Laplacian of that component
    for a in range(3):
        assert np.array_equal(force[a], ops.laplacian(mu, u[:, a]))
