"""Walls in 3-D (isphcli/sph/space3d/walls.py, the extrapolation of operators.wall_extrapolation in the viscous
term and assembly.stokes_system / viscous_system) and the steady analytic checks of the 3-D operators and
matrices: Poiseuille flow in a square duct against its series, the pressure equation's single solve in a closed
box at rest, linear fields next to walls, edges and corners (docs/space3d.md, Walls and steady checks).

All on the simple cubic lattice with h = Δx, three wall layers (⌈3h/Δx⌉, the 2-D default), the second-moment
normalisation of Eq. (15) (the 2-D default) and β_max = 8 (the 2-D default)."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spl

from isphcli.analytic import observed_order
from isphcli.sph.space3d.assembly import assemble_laplacian_matrix, stokes_system, viscous_system
from isphcli.sph.space3d.operators import eta_squared
from isphcli.sph.space3d.pairs import ParticleOperators3
from isphcli.sph.space3d.walls import walled_lattice

BETA_MAX = 8.0
DUCT_LENGTH = 8  # sites along the periodic axis: more than 2 × 3h, so that no pair sees two images


def _operators(lat, ratio=1.0):
    return ParticleOperators3.at(lat.x, lat.y, lat.z, lat.box, ratio * lat.dx, by_moment=True)


def _mu_matrix_data(ops, mu):
    C = ops.pairs
    data = np.zeros(C.nnz)
    assemble_laplacian_matrix(ops.x, ops.y, ops.z, ops.box, *C.rows, C.dwr, eta_squared(ops.h), ops.volume,
                              np.ascontiguousarray(np.broadcast_to(mu, (ops.n,)), np.float64), data)
    return data


# -- the wall particles -------------------------------------------------------------------------------------------


def test_wall_layers_axes_and_planes():
    """Three layers on every walled axis; a particle behind two or three walls belongs to the one it lies deepest
    behind, a tie to the later axis (2-D: to y); the planes are the fluid lattice's faces."""
    n, layers, dx = 4, 3, 0.25
    lat = walled_lattice((n, n, n), dx, layers)
    assert lat.n == (n + 2 * layers) ** 3 and lat.fluid.sum() == n ** 3
    assert lat.box.lo_x == -(layers + 1) * dx and lat.box.len_z == n * dx + 2 * (layers + 1) * dx

    def at(i, j, k):
        p = (np.array([i, j, k]) + 0.5) * dx
        return int(np.flatnonzero((lat.x == p[0]) & (lat.y == p[1]) & (lat.z == p[2]))[0])

    assert lat.wall_axis[at(0, 0, 0)] == -1
    assert (lat.wall_axis[at(-1, 1, 1)], lat.wall_plane[at(-1, 1, 1)]) == (0, 0.0)
    assert (lat.wall_axis[at(1, n, 1)], lat.wall_plane[at(1, n, 1)]) == (1, 1.0)
    assert lat.wall_axis[at(-2, -1, 1)] == 0  # edge: deeper behind x
    assert lat.wall_axis[at(-1, -1, 1)] == 1  # edge, tie: the later axis
    assert lat.wall_axis[at(-1, -1, -1)] == 2  # corner, tie
    assert (lat.wall_axis[at(-3, n + 1, n)], lat.wall_plane[at(-3, n + 1, n)]) == (0, 0.0)
    duct = walled_lattice((DUCT_LENGTH, n, n), dx, layers, periodic=(True, False, False))
    assert duct.n == DUCT_LENGTH * (n + 2 * layers) ** 2 and not (duct.wall_axis == 0).any()
    assert duct.box.lo_x == 0.0 and duct.box.len_x == DUCT_LENGTH * dx


# -- the extrapolation in the viscous term and its matrices -------------------------------------------------------


def test_wall_extrapolation_reproduces_plane_couette_flow():
    """u = U y/H between a wall at rest (y = 0) and one moving at U (y = H), periodic in x and z, 12 across: each
    wall particle carries the linear profile extrapolated through its plane, and the viscous force at the fluid
    particles is what the walls' volumes leave: the outer wall layers' supports are truncated, so their V_j = 1/ψ_j
    is not the lattice's and the Laplacian form's pair sum of a linear field does not cancel. Measured: largest
    |f| h/(μU/H²) 4.0e-4 (2-D, the same lattice and walls: 5.4e-4); with plain wall particles (β_max = 1) 0.48
    (2-D: 0.48). Bands: below 4.9e-4 (the measured value plus a fifth), and plain walls more than 100 times
    worse."""
    n, dx = 12, 1.0 / 12
    lat = walled_lattice((DUCT_LENGTH, n, DUCT_LENGTH), dx, 3, periodic=(True, False, True))
    ops = _operators(lat)
    u = np.where(lat.fluid, lat.y, np.where(lat.wall_plane > 0.5, 1.0, 0.0))  # U = H = 1
    zero = np.zeros(lat.n)
    fl = lat.fluid
    worst = {}
    for beta_max in (BETA_MAX, 1.0):
        force = ops.viscous_force(1.0, u, zero, zero, lat.wall_axis, lat.wall_plane, beta_max)
        assert np.abs(force[1][fl]).max() < 1e-12 and np.abs(force[2][fl]).max() < 1e-12
        worst[beta_max] = float(np.abs(force[0][fl]).max()) * dx
    print("plane Couette, largest |viscous force| h/(mu U/H^2): extrapolated", worst[BETA_MAX], "plain", worst[1.0])
    assert worst[BETA_MAX] < 4.9e-4
    assert worst[1.0] > 100 * worst[BETA_MAX]


def test_the_walled_viscous_systems_are_the_operator():
    """The steady Stokes system and the θ-method system (Eq. 21), with the walls eliminated: their free rows
    applied to u (walls at their own velocity) are −(V tr a/2d) times the matrix-free viscous force of the same
    u with the same extrapolation, plus the source terms; the free block stays symmetric."""
    n, dx = 8, 1.0 / 8
    lat = walled_lattice((n, n, n), dx, 3)
    ops = _operators(lat)
    C = ops.pairs
    N = lat.n
    rng = np.random.default_rng(3)
    mu = rng.uniform(0.5, 2.0, N)
    vel = [rng.normal(size=N) for _ in range(3)]
    force = [rng.normal(size=N) for _ in range(3)]
    visc = ops.viscous_force(mu, *vel, lat.wall_axis, lat.wall_plane, BETA_MAX)
    scale = ops.volume * ops.a_trace / 6.0
    free = lat.fluid
    dirichlet = lat.is_wall.copy()
    data = _mu_matrix_data(ops, mu)
    rhs = np.zeros((3, N))
    stokes_system(data, C.indptr, C.neighbour, dirichlet, ops.volume, ops.a_trace, *force, *vel, ops.x, ops.y, ops.z,
                  lat.wall_axis, lat.wall_plane, BETA_MAX, *rhs)
    A = sp.csr_matrix((data, C.neighbour[:C.nnz], C.indptr), shape=(N, N))
    for c in range(3):
        want = -scale * visc[c] - scale * force[c]
        got = A @ vel[c] - rhs[c]
        assert np.abs(got[free] - want[free]).max() < 1e-12 * np.abs(want[free]).max()
        assert np.array_equal(rhs[c][~free], vel[c][~free])
    Aff = A[free][:, free]
    assert abs(Aff - Aff.T).max() < 1e-13 * abs(Aff).max()
    # θ-method, Crank–Nicolson: (c + θG) u* − rhs = c (u* − uⁿ − Δt g) + θ G u* + (1 − θ) G uⁿ, G with the walls
    dt, theta, reynolds = 0.01, 0.5, 2.0
    rho = rng.uniform(1.0, 3.0, N)
    new = [rng.normal(size=N) for _ in range(3)]
    new = [np.where(free, a, b) for a, b in zip(new, vel)]  # the walls keep their velocity
    data = _mu_matrix_data(ops, mu)
    viscous_system(data, C.indptr, C.neighbour, dirichlet, rho, ops.volume, ops.a_trace, reynolds, dt, theta, *vel,
                   *force, ops.x, ops.y, ops.z, lat.wall_axis, lat.wall_plane, BETA_MAX, *rhs)
    A = sp.csr_matrix((data, C.neighbour[:C.nnz], C.indptr), shape=(N, N))
    visc_new = ops.viscous_force(mu, *new, lat.wall_axis, lat.wall_plane, BETA_MAX)
    cdt = rho * reynolds * scale / dt
    for c in range(3):
        want = (cdt * (new[c] - vel[c] - dt * force[c]) - theta * scale * visc_new[c]
                - (1.0 - theta) * scale * visc[c])
        got = A @ new[c] - rhs[c]
        assert np.abs(got[free] - want[free]).max() < 1e-11 * np.abs(want[free]).max()
        assert np.array_equal(got[~free], np.zeros((~free).sum()))


# -- linear fields next to walls ----------------------------------------------------------------------------------


@pytest.mark.parametrize("ratio", [1.0, 1.5])
def test_corrected_gradient_is_exact_next_to_walls_edges_and_corners(ratio):
    """Eq. (13) with a_i⁻¹ of Eq. (17) at every fluid particle of a closed box, those whose supports hold wall
    particles of one, two and three walls included, and at the wall particles themselves (the outer layers'
    supports truncated): measured errors below 3e-14."""
    n, dx = 8, 1.0 / 8
    lat = walled_lattice((n, n, n), dx, int(np.ceil(3 * ratio - 1e-9)))
    ops = _operators(lat, ratio)
    assert not ops.singular.any()
    g = ops.gradient(2.5 * lat.x - 1.25 * lat.y + 0.7 * lat.z + 0.3)
    d = ops.divergence(lat.x - 2.0 * lat.y, 3.0 * lat.z, 0.5 * lat.x + 4.0 * lat.z)
    reach = 3 * ops.h
    near = lat.fluid & (lat.depth() < reach)
    corner = lat.fluid & np.all([np.minimum(a, 1.0 - a) < reach for a in (lat.x, lat.y, lat.z)], axis=0)
    assert near.sum() > 0 and corner.sum() == 8 * 27 * int(ratio == 1.0) + 8 * 64 * int(ratio == 1.5)
    errors = [np.abs(got - want) for got, want in zip(g, (2.5, -1.25, 0.7))] + [np.abs(d - 5.0)]
    print("linear fields, largest error: fluid", max(e[lat.fluid].max() for e in errors), "walls",
          max(e[lat.is_wall].max() for e in errors))
    for e in errors:
        assert e[lat.fluid].max() < 1e-10
        assert e.max() < 1e-10


# -- Poiseuille flow in a square duct -----------------------------------------------------------------------------


def duct_velocity(y, z, a, terms=200):
    """u μ/G of fully developed flow in the square duct |y|, |z| < a under the pressure gradient −G (White,
    *Viscous Fluid Flow*, Eq. 3-48): (16a²/π³) Σ_{n odd} (−1)^((n−1)/2) n⁻³ [1 − cosh(nπz/2a)/cosh(nπ/2)] cos(nπy/2a),
    the terms falling as n⁻³."""
    s = np.zeros(np.broadcast(y, z).shape)
    t = np.abs(z) / a
    for k in range(terms):
        m = 2 * k + 1
        # cosh(mπt/2)/cosh(mπ/2) without overflow
        ratio = np.exp(0.5 * m * np.pi * (t - 1.0)) * (1.0 + np.exp(-m * np.pi * t)) / (1.0 + np.exp(-m * np.pi))
        s += (-1) ** k / m ** 3 * (1.0 - ratio) * np.cos(m * np.pi * y / (2 * a))
    return 16.0 * a * a / np.pi ** 3 * s


def duct_flow_rate(a, terms=200):
    """Q μ/G = (4a⁴/3) [1 − (192/π⁵) Σ_{n odd} tanh(nπ/2)/n⁵] (White, Eq. 3-50)."""
    m = 2 * np.arange(terms) + 1
    return 4.0 * a ** 4 / 3.0 * (1.0 - 192.0 / np.pi ** 5 * np.sum(np.tanh(m * np.pi / 2) / m ** 5))


def test_the_duct_series():
    """The centre-line value 0.2947 G a²/μ and the flow rate 0.5623 G a⁴/μ of the square duct (White), and the
    series' velocity integrated by Gauss–Legendre quadrature (120² points) against the flow-rate series: measured
    6.4e-9 apart, the 200 terms' tail (7.3e-9 at 240² points)."""
    a = 0.5
    centre = float(duct_velocity(0.0, 0.0, a))
    assert centre / a ** 2 == pytest.approx(0.2947, abs=5e-5)
    q = duct_flow_rate(a)
    assert q / a ** 4 == pytest.approx(0.5623, abs=5e-5)
    t, w = np.polynomial.legendre.leggauss(120)
    Y, Z = np.meshgrid(a * t, a * t, indexing="ij")
    quad = float(np.sum(np.outer(w, w) * duct_velocity(Y, Z, a))) * a * a
    assert quad == pytest.approx(q, rel=2e-8)
    # the wall: u = 0 on |y| = a (each cosine vanishes) and on |z| = a (each bracket vanishes)
    s = np.linspace(-a, a, 11)
    assert np.abs(duct_velocity(s, a, a)).max() < 1e-15 and np.abs(duct_velocity(a, s, a)).max() < 1e-15


def duct_error(n):
    """Steady Stokes flow μ∇²u = −G (μ = G = 1) in the duct [0, 1]² across, periodic along x, by one sparse direct
    solve of ``stokes_system`` (no-slip walls by the extrapolation): the max and rms of u − u_exact over the fluid
    particles, in units of the exact centre-line value."""
    dx = 1.0 / n
    lat = walled_lattice((DUCT_LENGTH, n, n), dx, 3, periodic=(True, False, False))
    ops = _operators(lat)
    C = ops.pairs
    N = lat.n
    data = _mu_matrix_data(ops, 1.0)
    zero = np.zeros(N)
    rhs = np.zeros((3, N))
    stokes_system(data, C.indptr, C.neighbour, lat.is_wall.copy(), ops.volume, ops.a_trace,
                  np.where(lat.fluid, 1.0, 0.0), zero, zero, zero, zero, zero, ops.x, ops.y, ops.z, lat.wall_axis,
                  lat.wall_plane, BETA_MAX, *rhs)
    A = sp.csr_matrix((data, C.neighbour[:C.nnz], C.indptr), shape=(N, N))
    u = spl.spsolve(A.tocsc(), rhs[0])
    fl = lat.fluid
    exact = duct_velocity(lat.y[fl] - 0.5, lat.z[fl] - 0.5, 0.5)
    err = (u[fl] - exact) / float(duct_velocity(0.0, 0.0, 0.5))
    return float(np.abs(err).max()), float(np.sqrt(np.mean(err ** 2)))


def test_square_duct_poiseuille_converges_at_second_order():
    """8, 12, 16 and 20 particles across. Measured (of the centre-line velocity): max 3.028 %, 1.391 %, 0.796 %,
    0.519 %; rms 2.934 %, 1.351 %, 0.774 %, 0.502 %; local orders of the max 1.92, 1.94, 1.91 (of the rms 1.91,
    1.93, 1.95); at 24 across max 0.367 % (order 1.90). The solution is too fast at every particle by nearly the
    same amount (at 20 across 0.45 % to 0.52 % of the centre-line velocity; relative to the local velocity up to
    28 % at the corners' first particles, where it is smallest). Bands: every local order above 1.6, and at 20
    across max below 0.62 % and rms below 0.60 % (the measured values plus a fifth)."""
    resolutions = (8, 12, 16, 20)
    results = [duct_error(n) for n in resolutions]
    worst = [r[0] for r in results]
    rms = [r[1] for r in results]
    o_max, o_rms = observed_order(worst, resolutions), observed_order(rms, resolutions)
    print("square duct: max", worst, "orders", o_max, "rms", rms, "orders", o_rms)
    assert min(o_max) > 1.6 and min(o_rms) > 1.6
    assert worst[-1] < 0.0062 and rms[-1] < 0.0060


# -- the pressure equation in a closed box at rest ----------------------------------------------------------------


def pressure_single_solve(ops, fluid, depth_coordinate, laplacian_matrix, divergence, dim):
    """The projection's one solve from rest (``step/projection.py``, the total form): u* = Δt g at the fluid
    particles (g = −1 along the last axis, ρ = 1), the walls at rest, b = −(V tr a/2d) ∇·u*/Δt (Δt cancels),
    G p = b with G the graph Laplacian of κ = 1/ρ over every particle, walls included, the right side
    projected onto the range and the gauge fixed (the pressure solver's ``singular``). Returns the fluid's
    p − ρ g (H − z), less its mean, in units of ρ g H (H = 1)."""
    N = ops.n
    b = -ops.volume * ops.a_trace / (2.0 * dim) * divergence
    b = b - b.mean()
    G = laplacian_matrix
    p = np.zeros(N)
    p[1:] = spl.spsolve(G[1:, 1:].tocsc(), b[1:])
    expected = 1.0 - depth_coordinate[fluid]
    return (p[fluid] - p[fluid].mean()) - (expected - expected.mean())


def hydrostatic_error(n):
    lat = walled_lattice((n, n, n), 1.0 / n, 3)
    ops = _operators(lat)
    zero = np.zeros(lat.n)
    div = ops.divergence(zero, zero, np.where(lat.fluid, -1.0, 0.0))
    err = pressure_single_solve(ops, lat.fluid, lat.z, ops.laplacian_matrix(1.0), div, 3)
    beyond = lat.depth()[lat.fluid] > lat.dx
    return float(np.abs(err).max()), float(np.sqrt(np.mean(err ** 2))), float(np.abs(err[beyond]).max())


def test_the_box_treats_walls_as_2d_does():
    """With x periodic and walls on y and z, the 3-D box's single solve is the 2-D one's (same lattice, same wall
    layers): measured at 10 across 18.060 % of ρgH (2-D: 18.064 %). The 2-D time step, not this solve, is what
    tests/validation/test_periodic_and_static.py measures (1.98 % at 10 across)."""
    from isphcli.cases.geometry import lattice_sites
    from isphcli.sph.neighbors import Box
    from isphcli.sph.pairs import ParticleOperators

    n, dx, layers = 10, 0.1, 3
    lat = walled_lattice((DUCT_LENGTH, n, n), dx, layers, periodic=(True, False, False))
    ops = _operators(lat)
    zero = np.zeros(lat.n)
    div = ops.divergence(zero, zero, np.where(lat.fluid, -1.0, 0.0))
    e3 = np.abs(pressure_single_solve(ops, lat.fluid, lat.z, ops.laplacian_matrix(1.0), div, 3)).max()
    x, y, ii, jj = lattice_sites(n, n, dx, layers, layers)
    fluid = (ii >= 0) & (ii < n) & (jj >= 0) & (jj < n)
    m = (layers + 1) * dx
    ops2 = ParticleOperators.at(x, y, Box(-m, -m, 1 + 2 * m, 1 + 2 * m, False, False), dx, by_moment=True)
    div2 = ops2.divergence(np.zeros(x.size), np.where(fluid, -1.0, 0.0))
    e2 = np.abs(pressure_single_solve(ops2, fluid, y, ops2.laplacian_matrix(np.ones(x.size)), div2, 2)).max()
    print("single solve at 10 across: 3-D (x periodic)", e3, "2-D", e2)
    assert e3 == pytest.approx(e2, abs=2e-3)


def test_hydrostatic_box_single_solve():
    """Closed box, walls on all six sides, 8, 12 and 16 across. Measured |p − ρg(H − z)| / ρgH: max 29.34 %,
    27.76 %, 25.81 % (local orders 0.14, 0.25), rms 16.70 %, 14.51 %, 12.72 % (0.35, 0.46), beyond the first
    layer 18.87 %, 20.71 %, 20.51 %. The solve's gradient is too small across the whole box: the fitted dp/dz is
    −0.42 ρg at 8 across and −0.56 ρg at 16 (L⁻¹ D g is not g where the Laplacian L of Eq. 15 is not the divergence
    of the corrected gradient), as in 2-D (max 18.1 %, 14.3 %, 10.2 % at 10, 20, 40 across). Bands: the max and
    the rms fall at each step, and at 16 across max below 31 % and rms below 15.3 % (the measured values plus a
    fifth)."""
    resolutions = (8, 12, 16)
    results = [hydrostatic_error(n) for n in resolutions]
    worst = [r[0] for r in results]
    rms = [r[1] for r in results]
    print("hydrostatic single solve: max", worst, "orders", observed_order(worst, resolutions), "rms", rms,
          "orders", observed_order(rms, resolutions), "beyond the first layer", [r[2] for r in results])
    assert min(observed_order(worst, resolutions)) > 0.0 and min(observed_order(rms, resolutions)) > 0.0
    assert worst[-1] < 0.31 and rms[-1] < 0.153
