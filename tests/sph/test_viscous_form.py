"""The stress form of the viscous term leaves rigid motion alone at any viscosity contrast, and tends to
∇·(μ(∇u + ∇uᵀ)) for a divergence-free field; the body-relative form leaves a body and fluid turning together
alone, is the Laplacian form where the body does not turn, and adds no momentum
(isphcli/sph/operators.py::viscous_pair, over isphcli/sph/pairs.py::viscous_force)."""

import numpy as np
import pytest

from isphcli.sph import operators as op

JUMP = 1000.0


def _field(make_lattice, make_operators, n=30, h_ratio=1.0, jitter=0.2):
    dx = 1.0 / n
    h = h_ratio * dx
    x, y = make_lattice(n, dx, jitter=jitter, seed=7)
    ops = make_operators(x, y, h, 1.0)
    edge = 3 * h + 1.5 * dx
    interior = (x > edge) & (x < 1 - edge) & (y > edge) & (y < 1 - edge)  # full support, jitter included
    return ops, x, y, h, interior


def _viscous(ops, mu, u, v, stress, form=None, omega=0.0, body_of=None):
    if form is None:
        form = op.VISCOUS_STRESS if stress else op.VISCOUS_LAPLACIAN
    return ops.viscous_force(mu, u, v, form, band_omega=omega, body_of=body_of)


@pytest.mark.parametrize("jitter", [0.0, 0.2])
@pytest.mark.parametrize("jump_at", [0.5, 0.43])
def test_rigid_motion_feels_no_excess_viscosity_across_a_sharp_jump(make_lattice, make_operators, jump_at, jitter):
    """With μ jumping from 1 to 1000, the stress form applied to a rigid motion equals the Laplacian form of the
    constant base viscosity (μ ≡ 1) to round-off: the excess viscosity adds nothing. The Laplacian form with
    the jump resists the rotation with a force of order the jump."""
    ops, x, y, h, interior = _field(make_lattice, make_operators, jitter=jitter)
    mu = np.where(x < jump_at, 1.0, JUMP)
    omega, (cx, cy), (U, V) = 0.7, (0.4, 0.55), (0.3, -1.1)
    u = U - omega * (y - cy)
    v = V + omega * (x - cx)
    sx, sy = _viscous(ops, mu, u, v, stress=True)
    bx, by = _viscous(ops, np.ones_like(mu), u, v, stress=False)
    lx, ly = _viscous(ops, mu, u, v, stress=False)
    scale = JUMP * omega / h  # the size of a viscous force that resisted the rotation
    m = interior
    assert np.abs(np.hypot(lx, ly)[m]).max() > 0.05 * scale
    assert np.abs(np.hypot(sx - bx, sy - by)[m]).max() < 1e-12 * scale
    if jitter == 0.0:  # on the lattice the base part vanishes too
        assert np.abs(np.hypot(sx, sy)[m]).max() < 1e-12 * scale


def test_rigid_translation_gives_zero_force_in_both_forms(make_lattice, make_operators):
    ops, x, y, h, _ = _field(make_lattice, make_operators)
    mu = np.where(x < 0.5, 1.0, JUMP)
    u, v = np.full(x.size, 0.3), np.full(x.size, -2.0)
    for stress in (True, False):
        fx, fy = _viscous(ops, mu, u, v, stress)
        assert np.abs(fx).max() < 1e-9 and np.abs(fy).max() < 1e-9


def test_stress_form_tends_to_the_divergence_of_the_viscous_stress(make_lattice, make_operators):
    """u = (y², 0), μ = 1 + x: ∇·(μ(∇u + ∇uᵀ)) = (2μ, 2y), while ∇·(μ∇u) = (2μ, 0). The y-component is
    the part the Laplacian form misses. The excess viscosity's central pair form carries the lattice's
    fourth-moment anisotropy (at h = Δx its xxyy moment is 0.104 of the isotropic 0.125 sum share, at
    h = 1.5 Δx 0.121; measured errors at h = Δx: 8.6 % in x, 17 % in y), hence the wider kernel here."""
    ops, x, y, h, interior = _field(make_lattice, make_operators, n=40, h_ratio=1.5, jitter=0.0)
    mu = 1.0 + x
    u, v = y ** 2, np.zeros_like(x)
    sx, sy = _viscous(ops, mu, u, v, stress=True)
    lx, ly = _viscous(ops, mu, u, v, stress=False)
    m = interior
    assert np.abs(ly[m]).max() < 0.05 * np.abs(2 * y[m]).max()  # the Laplacian form has no y-part
    rel_x = np.abs(sx[m] - 2 * mu[m]).max() / np.abs(2 * mu[m]).max()
    rel_y = np.linalg.norm(sy[m] - 2 * y[m]) / np.linalg.norm(2 * y[m])
    assert rel_x < 0.03  # measured 0.0234 (n = 40 and 80 alike: a moment error, not a resolution one)
    assert rel_y < 0.05  # measured 0.0395


@pytest.mark.parametrize("jitter", [0.0, 0.2])
@pytest.mark.parametrize("ratio", [1.0, 10.0, 100.0, 1000.0])
def test_body_relative_form_leaves_a_body_and_fluid_turning_together_alone(make_lattice, make_operators, ratio,
                                                                          jitter):
    """A rigid motion turning at the band's own rate Ω, across a jump of μ from 1 to λ_μ (the viscous side a body's
    particles): the body-relative form gives the force of the base viscosity alone (μ ≡ 1) to round-off, while
    at Ω = 0 in the band and no body it is the Laplacian form, which resists the rotation with a force of order
    λ_μ."""
    ops, x, y, h, interior = _field(make_lattice, make_operators, jitter=jitter)
    mu = np.where(x < 0.43, 1.0, ratio)
    body_of = np.where(x < 0.43, -1, 0).astype(np.int64)
    omega, (cx, cy), (U, V) = 0.7, (0.4, 0.55), (0.3, -1.1)
    u = U - omega * (y - cy)
    v = V + omega * (x - cx)
    rx, ry = _viscous(ops, mu, u, v, None, op.VISCOUS_BODY_RELATIVE, omega, body_of)
    bx, by = _viscous(ops, np.ones_like(mu), u, v, stress=False)
    scale = ratio * omega / h
    m = interior
    assert np.abs(np.hypot(rx - bx, ry - by)[m]).max() < 1e-12 * scale
    if jitter == 0.0:
        assert np.abs(np.hypot(rx, ry)[m]).max() < 1e-12 * scale
    still_x, still_y = _viscous(ops, mu, u, v, None, op.VISCOUS_BODY_RELATIVE, 0.0)
    lx, ly = _viscous(ops, mu, u, v, stress=False)
    assert np.array_equal(still_x, lx) and np.array_equal(still_y, ly)
    if ratio > 1.0:
        assert np.abs(np.hypot(lx - bx, ly - by)[m]).max() > 0.05 * (ratio - 1.0) * omega / h


@pytest.mark.parametrize("jitter", [0.0, 0.2])
def test_body_relative_form_lets_a_body_change_its_rate_of_turn(make_lattice, make_operators, jitter):
    """Inside a body the body-relative form is the stress form: a rigid rotation at a rate other than the band's
    lagged Ω (here 0) gets no excess force on the particles whose support lies within the body, so the penalty
    viscosity does not hold a body to its last rate. Across the outline the band resists the change, with a
    force of order its own excess μ_ij − μ_b < μ_f (the harmonic mean of μ_f and λ_μ μ_f is below 2μ_f), not λ_μ."""
    ops, x, y, h, interior = _field(make_lattice, make_operators, jitter=jitter)
    ratio = 1000.0
    inside = x >= 0.43
    mu = np.where(inside, ratio, 1.0)
    body_of = np.where(inside, 0, -1).astype(np.int64)
    omega, (cx, cy) = 0.7, (0.7, 0.5)
    u = -omega * (y - cy)
    v = omega * (x - cx)
    rx, ry = _viscous(ops, mu, u, v, None, op.VISCOUS_BODY_RELATIVE, 0.0, body_of)
    bx, by = _viscous(ops, np.ones_like(mu), u, v, stress=False)
    scale = ratio * omega / h
    deep = interior & (x > 0.43 + 3 * h + 0.3 / 30)  # every neighbour a body particle, jitter included
    band = interior & (np.abs(x - 0.43) < h)
    assert np.abs(np.hypot(rx - bx, ry - by)[deep]).max() < 1e-12 * scale
    band_force = np.abs(np.hypot(rx - bx, ry - by)[band]).max()
    assert 0.1 * omega / h < band_force < 2.0 * omega / h  # measured 0.92 ω/h


def test_body_relative_form_adds_no_momentum(make_lattice, make_operators):
    """On a periodic jittered lattice with random μ, u and band rates, Σ_i (V_i tr a_i / 2d) f_i = 0: every pair's
    term, the rotation term with the pair's mean rate included, is antisymmetric."""
    n = 24
    dx = 1.0 / n
    h = 1.2 * dx
    x, y = make_lattice(n, dx, jitter=0.25, periodic=True, seed=3)
    ops = make_operators(x, y, h, 1.0, periodic=True)
    N = x.size
    rng = np.random.default_rng(5)
    vol, tr = ops.volume, ops.a_trace
    mu = rng.uniform(1.0, 100.0, N)
    u, v = rng.normal(size=N), rng.normal(size=N)
    band = rng.normal(size=N)
    fx, fy = _viscous(ops, mu, u, v, None, op.VISCOUS_BODY_RELATIVE, band)
    weight = vol * tr / (2 * op.DIM)
    for f in (fx, fy):
        assert abs(np.sum(weight * f)) < 1e-12 * np.sum(np.abs(weight * f))
    zero_u = np.zeros(N)
    rx, ry = _viscous(ops, mu, zero_u, zero_u, None, op.VISCOUS_BODY_RELATIVE, band)
    assert np.abs(rx).max() > 1.0  # the rotation term alone is not zero, and it too sums to nothing
    for f in (rx, ry):
        assert abs(np.sum(weight * f)) < 1e-12 * np.sum(np.abs(weight * f))
