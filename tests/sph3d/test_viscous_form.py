"""The stress and body-relative forms of the viscous term in 3-D (isphcli/sph/space3d/operators.py::viscous_pair
over isphcli/sph/space3d/pairs.py::viscous_force, the band's Ω of
isphcli/sph/space3d/rigid.py::band_angular_velocity), as tests/sph/test_viscous_form.py checks them in 2-D: a sphere
and fluid turning together about an oblique axis feel only the base viscosity, the body-relative form is the
Laplacian form where the band does not turn, a body may change its rate of turn, and no momentum is added."""

import numpy as np
import pytest

from isphcli.sph.space3d import operators as op
from isphcli.sph.space3d.rigid import band_angular_velocity

N = 18
AXIS = np.array([0.3, -0.5, 0.81]) / np.linalg.norm([0.3, -0.5, 0.81])
OMEGA = 0.7 * AXIS
CENTRE = np.array([0.49, 0.52, 0.47])
RADIUS = 0.19  # 3.4 Δx: the band lies among the particles with full support


def _sphere_field(make_lattice, make_operators, jitter, n=N, radius=RADIUS):
    dx = 1.0 / n
    h = dx
    x, y, z = make_lattice(n, dx, jitter=jitter, seed=7)
    ops = make_operators(x, y, z, h, 1.0)
    edge = 3 * h + 1.5 * dx
    interior = np.all([(a > edge) & (a < 1 - edge) for a in (x, y, z)], axis=0)
    inside = np.sqrt((x - CENTRE[0]) ** 2 + (y - CENTRE[1]) ** 2 + (z - CENTRE[2]) ** 2) < radius
    return ops, x, y, z, h, interior, inside


def _rigid(x, y, z, omega, centre, translation=(0.3, -1.1, 0.4)):
    r = np.stack([x - centre[0], y - centre[1], z - centre[2]], axis=1)
    u = np.asarray(translation) + np.cross(omega, r)
    return u[:, 0].copy(), u[:, 1].copy(), u[:, 2].copy()


def _band(x, y, z, body_of, omega, box):
    out = np.zeros((x.size, 3))
    band_angular_velocity(x, y, z, box, body_of, CENTRE[None, :].copy(), np.array([RADIUS]),
                          np.asarray(omega, np.float64).reshape(1, 3).copy(), out)
    return out


def _norm(fx, fy, fz):
    return np.sqrt(fx * fx + fy * fy + fz * fz)


@pytest.mark.parametrize("jitter", [0.0, 0.2])
@pytest.mark.parametrize("ratio", [1.0, 10.0, 100.0, 1000.0])
def test_body_relative_form_leaves_a_sphere_and_fluid_turning_together_alone(make_lattice, make_operators, ratio,
                                                                            jitter):
    """A rigid motion turning at the sphere's own rate Ω about an oblique axis, μ = λ_μ in the sphere and 1 outside:
    the body-relative form gives the force of the base viscosity alone (μ ≡ 1) to round-off at every particle,
    truncated supports included, and on the lattice no force at all where the support is full. At Ω = 0 in the
    band and no body it is the Laplacian form bitwise, which resists the rotation with a force of order λ_μ."""
    ops, x, y, z, h, interior, inside = _sphere_field(make_lattice, make_operators, jitter)
    mu = np.where(inside, ratio, 1.0)
    body_of = np.where(inside, 0, -1).astype(np.int64)
    u, v, w = _rigid(x, y, z, OMEGA, CENTRE)
    band = _band(x, y, z, body_of, OMEGA, ops.box)
    assert np.array_equal(band, np.broadcast_to(OMEGA, band.shape))  # one body: every particle takes its Ω
    rel = ops.viscous_force(mu, u, v, w, form=op.VISCOUS_BODY_RELATIVE, band_omega=band, body_of=body_of)
    base = ops.viscous_force(1.0, u, v, w)
    scale = ratio * np.linalg.norm(OMEGA) / h
    diff = _norm(*(a - b for a, b in zip(rel, base)))
    print(f"λ_μ = {ratio:g}, jitter {jitter}: max |f − f_base| = {diff.max() / scale:.2e} λ_μ|Ω|/h, "
          f"interior max |f| = {_norm(*rel)[interior].max() / scale:.2e}")
    assert diff.max() < 1e-12 * scale
    if jitter == 0.0:
        assert _norm(*rel)[interior].max() < 1e-12 * scale
    still = ops.viscous_force(mu, u, v, w, form=op.VISCOUS_BODY_RELATIVE, band_omega=np.zeros((x.size, 3)))
    lap = ops.viscous_force(mu, u, v, w)
    assert all(np.array_equal(a, b) for a, b in zip(still, lap))
    if ratio > 1.0:
        resisted = _norm(*(a - b for a, b in zip(lap, base)))[interior].max()
        assert resisted > 0.05 * (ratio - 1.0) * np.linalg.norm(OMEGA) / h


def test_body_relative_form_without_rotation_is_the_laplacian_form_next_to_walls():
    """In a walled box with a jump of μ, random velocities and the walls' extrapolation, Ω = 0 everywhere and no
    body: the body-relative and the stress-free Laplacian form agree bitwise."""
    from isphcli.sph.space3d.pairs import ParticleOperators3
    from isphcli.sph.space3d.walls import walled_lattice

    n = 8
    lat = walled_lattice((n, n, n), 1.0 / n, 3)
    ops = ParticleOperators3.at(lat.x, lat.y, lat.z, lat.box, 1.0 / n, by_moment=True)
    rng = np.random.default_rng(4)
    mu = np.where(lat.x < 0.43, 1.0, 100.0)
    vel = rng.normal(size=(3, lat.n))
    lap = ops.viscous_force(mu, *vel, lat.wall_axis, lat.wall_plane, 8.0)
    rel = ops.viscous_force(mu, *vel, lat.wall_axis, lat.wall_plane, 8.0, form=op.VISCOUS_BODY_RELATIVE,
                            band_omega=np.zeros(3))
    assert all(np.array_equal(a, b) for a, b in zip(rel, lap))


@pytest.mark.parametrize("jitter", [0.0, 0.2])
def test_stress_form_gives_a_rigid_motion_no_excess_force(make_lattice, make_operators, jitter):
    """Across the sphere's sharp jump of μ from 1 to 1000, the stress form of a rigid motion about an oblique axis
    equals the Laplacian form of the base viscosity at every particle to round-off (its excess term is central:
    e_ij·u_ij = 0 pair by pair)."""
    ops, x, y, z, h, interior, inside = _sphere_field(make_lattice, make_operators, jitter)
    mu = np.where(inside, 1000.0, 1.0)
    u, v, w = _rigid(x, y, z, OMEGA, CENTRE)
    stress = ops.viscous_force(mu, u, v, w, form=op.VISCOUS_STRESS)
    base = ops.viscous_force(1.0, u, v, w)
    scale = 1000.0 * np.linalg.norm(OMEGA) / h
    assert _norm(*(a - b for a, b in zip(stress, base))).max() < 1e-12 * scale


@pytest.mark.parametrize("jitter", [0.0, 0.2])
def test_body_relative_form_lets_a_sphere_change_its_rate_of_turn(make_lattice, make_operators, jitter):
    """The band's lagged Ω is 0 while the sphere turns at Ω: deep inside the sphere (every neighbour a body
    particle) the pairs are in the stress form and feel no excess; in the band the force is of order the band's
    own excess μ_ij − μ_b < μ_f, not λ_μ = 1000 (measured 1.11 and 1.25 |Ω|/h on the lattice and jittered; 2-D:
    0.92 ω/h). A larger sphere (5.2 Δx) so that some particles lie deep inside."""
    big = 0.26
    ops, x, y, z, h, interior, inside = _sphere_field(make_lattice, make_operators, jitter, n=20,
                                                             radius=big)
    mu = np.where(inside, 1000.0, 1.0)
    body_of = np.where(inside, 0, -1).astype(np.int64)
    u, v, w = _rigid(x, y, z, OMEGA, CENTRE, translation=(0.0, 0.0, 0.0))
    rel = ops.viscous_force(mu, u, v, w, form=op.VISCOUS_BODY_RELATIVE, band_omega=np.zeros(3), body_of=body_of)
    base = ops.viscous_force(1.0, u, v, w)
    diff = _norm(*(a - b for a, b in zip(rel, base)))
    d = np.sqrt((x - CENTRE[0]) ** 2 + (y - CENTRE[1]) ** 2 + (z - CENTRE[2]) ** 2)
    dx = 1.0 / 20
    deep = d < big - 3 * h - 0.4 * dx  # the support within the sphere, jitter included
    band = interior & (np.abs(d - big) < h)
    omega = np.linalg.norm(OMEGA)
    assert deep.sum() > 0 and band.sum() > 0
    print(f"deep: {diff[deep].max() / (1000 * omega / h):.2e} λ_μ|Ω|/h, "
          f"band: {diff[band].max() / (omega / h):.3f} |Ω|/h")
    assert diff[deep].max() < 1e-12 * 1000.0 * omega / h
    assert 0.1 * omega / h < diff[band].max() < 2.0 * omega / h


def test_body_relative_form_adds_no_momentum(make_lattice, make_operators):
    """On a periodic jittered lattice with random μ, u, band rates and bodies (so that stress-form inner pairs occur
    too), Σ_i (V_i tr a_i / 2d) f_i = 0: every pair's term is antisymmetric in i, j, the rotation term with the
    pair's mean Ω included."""
    n = 10
    dx = 1.0 / n
    x, y, z = make_lattice(n, dx, jitter=0.25, periodic=True, seed=3)
    ops = make_operators(x, y, z, 1.2 * dx, 1.0, periodic=True)
    rng = np.random.default_rng(5)
    N = x.size
    weight = ops.volume * ops.a_trace / (2 * op.DIM)
    mu = rng.uniform(1.0, 100.0, N)
    band = rng.normal(size=(N, 3))
    body_of = rng.integers(-1, 3, N)
    vel = rng.normal(size=(3, N))
    zero = np.zeros(N)
    for u in (vel, (zero, zero, zero)):
        f = ops.viscous_force(mu, *u, form=op.VISCOUS_BODY_RELATIVE, band_omega=band, body_of=body_of)
        assert np.abs(f[0]).max() > 1.0  # the rotation term alone is not zero either
        for c in f:
            assert abs(np.sum(weight * c)) < 1e-12 * np.sum(np.abs(weight * c))


def test_band_angular_velocity_takes_the_nearest_sphere_surface():
    """A particle takes the Ω of the sphere whose surface is nearest (|r − X| − R), not the nearest centre; a body
    particle its own body's even where another surface is nearer; no bodies: zero; periodic: by the minimum
    image."""
    from isphcli.sph.space3d.neighbors import Box3

    box = Box3(0.0, 0.0, 0.0, 1.0, 1.0, 1.0, True, True, True).as_tuple()
    ref = np.array([[0.2, 0.5, 0.5], [0.7, 0.5, 0.5]])
    radius = np.array([0.05, 0.2])
    omega = np.array([[1.0, 2.0, 3.0], [-4.0, 5.0, -6.0]])
    # 0.4: 0.2 from centre 0 (surface 0.15), 0.3 from centre 1 (surface 0.1); 0.98: 0.22 from centre 0 through the
    # periodic face (surface 0.17), 0.28 from centre 1 (0.08); 0.08: 0.12 from 0 (0.07), 0.38 through the face (0.18)
    x = np.array([0.4, 0.98, 0.08, 0.4])
    y, z = np.full(4, 0.5), np.full(4, 0.5)
    body_of = np.array([-1, -1, -1, 0], np.int64)
    out = np.full((4, 3), np.nan)
    band_angular_velocity(x, y, z, box, body_of, ref, radius, omega, out)
    assert np.array_equal(out, omega[[1, 1, 0, 0]])
    band_angular_velocity(x, y, z, box, np.full(4, -1, np.int64), np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3)),
                          out)
    assert np.all(out == 0.0)


def test_stress_form_tends_to_the_divergence_of_the_viscous_stress(make_lattice, make_operators):
    """u = (y², 0, 0), μ = 1 + x: ∇·(μ(∇u + ∇uᵀ)) = (2μ, 2y, 0), while ∇·(μ∇u) = (2μ, 0, 0). The y-component is
    what the Laplacian form misses and the central excess with its 3-D factor d + 2 = 5 supplies. Measured at the
    interior particles of the 20³ lattice, h = 1.5 Δx: 1.26 % in x (max) and 2.07 % in y (rms), 1.28 % and 2.09 % at
    24³ (a moment error, not a resolution one; 2-D at h = 1.5 Δx: 2.3 % and 4.0 %); at h = Δx 5.3 % and 12 % (2-D
    8.6 % and 17 %), from the lattice's fourth-moment anisotropy."""
    n = 20
    dx = 1.0 / n
    h = 1.5 * dx
    x, y, z = make_lattice(n, dx)
    ops = make_operators(x, y, z, h, 1.0)
    edge = 3 * h + 1.5 * dx
    m = np.all([(a > edge) & (a < 1 - edge) for a in (x, y, z)], axis=0)
    mu = 1.0 + x
    u, zero = y ** 2, np.zeros_like(x)
    sx, sy, sz = ops.viscous_force(mu, u, zero, zero, form=op.VISCOUS_STRESS)
    _, ly, _ = ops.viscous_force(mu, u, zero, zero)
    assert np.abs(ly[m]).max() < 0.05 * np.abs(2 * y[m]).max()  # the Laplacian form has no y-part
    rel_x = np.abs(sx[m] - 2 * mu[m]).max() / np.abs(2 * mu[m]).max()
    rel_y = np.linalg.norm(sy[m] - 2 * y[m]) / np.linalg.norm(2 * y[m])
    assert rel_x < 0.016
    assert rel_y < 0.026
    assert np.abs(sz[m]).max() < 1e-6  # 1.6e-9: the neighbours' truncated ψ near the faces (periodic: 1.5e-15)
