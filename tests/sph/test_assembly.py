"""The matrices of the implicit solves (isphcli/sph/assembly.py) are the operators of isphcli/sph/pairs.py: the
assembled matrix times f equals the operator applied to f, in each viscous form, with bodies and walls."""

import numpy as np
import pytest
import scipy.sparse as sp

from isphcli.sph import assembly as asm
from isphcli.sph import integration as integ
from isphcli.sph import operators as op


def _configuration(make_lattice, make_operators, periodic, n=20, seed=4):
    dx = 1.0 / n
    h = 1.2 * dx
    x, y = make_lattice(n, dx, jitter=0.25, periodic=periodic, seed=seed)
    ops = make_operators(x, y, h, 1.0, periodic=periodic, skin=0.4)
    rng = np.random.default_rng(0)
    N = ops.n
    inside = (np.hypot(x - 0.45, y - 0.5) < 0.2)  # a disc of body particles, the rest fluid
    body_of = np.where(inside, 0, -1).astype(np.int64)
    mu = np.where(inside, 100.0, 1.0) * rng.uniform(0.9, 1.1, N)
    return ops, rng, mu, body_of


@pytest.mark.parametrize("periodic", [False, True])
def test_the_laplacian_matrix_is_the_operator(make_lattice, make_operators, periodic):
    """G f = −(V tr a / 2d) ∇·(κ∇f) (Eq. 15), G symmetric with zero row sums."""
    ops, rng, _, _ = _configuration(make_lattice, make_operators, periodic)
    N = ops.n
    kappa = rng.uniform(0.5, 2.0, N)
    f = rng.normal(size=N)
    G = ops.laplacian_matrix(kappa)
    # the diagonal first in each row (before scipy sorts the indices in place)
    assert np.all(G.data[ops.pairs.indptr[:-1]] == G.diagonal())
    assert abs(G - G.T).max() < 1e-12 * abs(G).max()
    lap = ops.laplacian(kappa, f)
    assert np.allclose(G @ f, -ops.volume * ops.a_trace / (2 * op.DIM) * lap, rtol=1e-12, atol=1e-12)
    assert np.allclose(G @ np.ones(N), 0.0, atol=1e-10)


def _coupling(ops, mu, mu_base, form, body_of, u, v):
    """The excess viscosity's blocks (θ = 1, no Dirichlet rows) as a 2N × 2N matrix over (u, v), and the rotation
    term's right side for the band rates ``omega``."""
    N = ops.n
    C = ops.pairs
    K = asm.CouplingMatrix(N)
    dirichlet = np.zeros(N, np.bool_)
    eta2 = op.eta_squared(ops.h)
    K.nnz = asm.coupling_row_pointers(*C.rows, mu, mu_base, form, body_of, dirichlet, K.indptr)
    K.ensure(K.nnz)
    rhs_u, rhs_v = np.zeros(N), np.zeros(N)
    asm.assemble_coupling(ops.x, ops.y, ops.box, *C.rows, C.dwr, eta2, ops.volume, mu, mu_base, form, body_of,
                          dirichlet, 1.0, u, v, K.indptr, K.indices, K.xx, K.xy, K.yy, rhs_u, rhs_v)
    assert np.all(rhs_u == 0.0) and np.all(rhs_v == 0.0)  # θ = 1 and no Dirichlet neighbour: nothing moves right
    block = [sp.csr_matrix((a[:K.nnz], K.indices[:K.nnz], K.indptr), shape=(N, N)) for a in (K.xx, K.xy, K.yy)]
    return sp.bmat([[block[0], block[1]], [block[1], block[2]]]).tocsr()


@pytest.mark.parametrize("form", [op.VISCOUS_STRESS, op.VISCOUS_BODY_RELATIVE])
@pytest.mark.parametrize("periodic", [False, True])
def test_the_implicit_viscous_operator_is_the_viscous_force(make_lattice, make_operators, periodic, form):
    """The implicit system's operator of Eq. (21) applied to u, the matrix of the form's pair coefficients (both
    components) and the excess viscosity's central blocks, less the body-relative rotation term's right side,
    is −(V tr a / 2d) times the viscous force of Eq. (14) in that form, with a body in the fluid."""
    ops, rng, mu, body_of = _configuration(make_lattice, make_operators, periodic)
    N = ops.n
    mu_base = float(mu.min())
    u, v = rng.normal(size=N), rng.normal(size=N)
    omega = rng.normal(size=N)
    G = ops.laplacian_matrix(mu, form, mu_base, body_of)
    if form == op.VISCOUS_STRESS:
        G = ops.laplacian_matrix(np.full(N, mu_base), op.VISCOUS_LAPLACIAN)  # the base viscosity on every pair
    K = _coupling(ops, mu, mu_base, form, body_of, u, v)
    uv = np.concatenate([u, v])
    left = np.concatenate([G @ u, G @ v]) + K @ uv
    rot_u, rot_v = np.zeros(N), np.zeros(N)
    if form == op.VISCOUS_BODY_RELATIVE:
        asm.add_band_rotation(ops.x, ops.y, ops.box, *ops.pairs.rows, ops.pairs.dwr, op.eta_squared(ops.h),
                              ops.volume, mu, mu_base, omega, body_of, np.zeros(N, np.bool_), rot_u, rot_v)
        assert np.abs(rot_u).max() > 0.0
    fx, fy = ops.viscous_force(mu, u, v, form, mu_base, omega, body_of)
    weight = ops.volume * ops.a_trace / (2 * op.DIM)
    expected = -np.concatenate([weight * fx, weight * fy])
    got = left - np.concatenate([rot_u, rot_v])
    assert np.abs(got - expected).max() < 1e-12 * np.abs(expected).max()
    assert K.nnz > 0 and abs(K - K.T).max() < 1e-12 * abs(K).max()


def test_the_viscous_system_takes_the_walls_as_the_viscous_force_does(make_lattice, make_operators):
    """With the wall rows Dirichlet, θ = 1 and the known velocity u itself, the system of Eq. (21)
    (``integration.viscous_system``) gives A u − b = G_β u, the Laplacian matrix with each wall neighbour's
    extrapolation factor β: −(V tr a / 2d) times the viscous force with the walls, on the fluid's rows."""
    ops, rng, mu, body_of = _configuration(make_lattice, make_operators, False)
    N = ops.n
    dx = 1.0 / 20
    wall_axis = np.where(ops.y < 3 * dx, 1, -1).astype(np.int64)
    wall_plane = np.full(N, 3 * dx)
    dirichlet = wall_axis >= 0
    u, v = rng.normal(size=N), rng.normal(size=N)
    G = ops.laplacian_matrix(mu)
    data = G.data.copy()
    rho, dt, reynolds = rng.uniform(1.0, 2.0, N), 0.01, 3.0
    rhs_u, rhs_v, zero = np.zeros(N), np.zeros(N), np.zeros(N)
    integ.viscous_system(data, G.indptr, G.indices, dirichlet, rho, ops.volume, ops.a_trace, reynolds, dt, 1.0, u, v,
                         zero, zero, u, v, ops.x, ops.y, wall_axis, wall_plane, 8.0, rhs_u, rhs_v)
    A = sp.csr_matrix((data, G.indices, G.indptr), shape=(N, N))
    fx, fy = ops.viscous_force(mu, u, v, op.VISCOUS_LAPLACIAN, float(mu.min()), 0.0, None, wall_axis, wall_plane)
    weight = ops.volume * ops.a_trace / (2 * op.DIM)
    fluid = ~dirichlet
    for a, rhs, f in ((u, rhs_u, fx), (v, rhs_v, fy)):
        got = (A @ a - rhs)[fluid]
        expected = -(weight * f)[fluid]
        assert np.abs(got - expected).max() < 1e-11 * np.abs(expected).max()
    assert np.any(dirichlet) and np.abs(fx[fluid & (ops.y < 6 * dx)]).max() > 0.0
