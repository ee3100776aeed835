"""The Laplacian matrix of the implicit solves in 3-D (Eqs. 15, 16) over the pairs of ``pairs.PairCache3``,
whose column indices and row pointers are the cache's: the matrix applied to f is the operator of
``pairs.laplacian`` applied to f, scaled row by row (tests/sph3d/test_assembly.py). The pair formulas are
``space3d/operators.py``'s. ``viscous_system`` and ``stokes_system`` turn the μ matrix into the implicit
viscous system and the steady Stokes system, with the walls as Dirichlet rows and their extrapolation
(``space3d/walls.py``) in the fluid rows, as the 2-D ``sph.integration.viscous_system``.
"""

from __future__ import annotations

from numba import njit, prange

from .neighbors import displacement
from .operators import DIM, harmonic_mean, laplacian_factor, wall_extrapolation


@njit(cache=True, parallel=True)
def assemble_laplacian_matrix(x, y, z, box, first, count, neighbour, dwr, eta2, volume, kappa, data):
    """The values of the symmetric form of the operator of Eq. (15), K_ij = −V_i V_j κ_ij F_ij (≥ 0, κ_ij the
    harmonic mean of Eq. 16), as a graph Laplacian (G f)_i = Σ_j K_ij (f_i − f_j) = −(V_i tr a_i / 2d) [∇·(κ∇f)]_i
    with d = 3, in the cache's packed rows: the matrix is (data, ``PairCache3.neighbour[:nnz]``,
    ``PairCache3.indptr``), the diagonal Σ_j K_ij first in each row. The row scale 2d/tr a_i is left out, so that
    G is symmetric for a symmetric κ_ij (a pair's r, F_ij and V_i V_j are the same from either end)."""
    for i in prange(count.shape[0]):
        diag = 0.0
        for k in range(first[i], first[i] + count[i]):
            j = neighbour[k]
            dx, dy, dz = displacement(x, y, z, i, j, box)
            lap_k = laplacian_factor(dwr[k], dx * dx + dy * dy + dz * dz, eta2)
            kij = -volume[i] * volume[j] * harmonic_mean(kappa[i], kappa[j]) * lap_k
            data[k] = -kij
            diag += kij
        data[first[i] - 1] = diag


@njit(cache=True, inline="always")
def _wall_neighbours(i, data, indptr, indices, dirichlet, x, y, z, wall_axis, wall_plane, beta_max, known_u, known_v,
                     known_w, theta):
    """Row i of the μ graph Laplacian with its Dirichlet neighbours (walls) moved to the right side, each with
    the wall extrapolation β of ``operators.wall_extrapolation``: K_ij (u_i − u_j) becomes β K_ij (u_i − u_w), so
    (β − 1) K_ij joins the diagonal and β K_ij u_w the right side; the other off-diagonal entries are scaled by
    θ. Returns the diagonal (unscaled), the right side's wall parts and Σ_j G_ij u_j over the free j, for the
    θ-method's explicit part."""
    diagonal = data[indptr[i]]
    bu = 0.0
    bv = 0.0
    bw = 0.0
    gu = 0.0
    gv = 0.0
    gw = 0.0
    for k in range(indptr[i] + 1, indptr[i + 1]):
        j = indices[k]
        if dirichlet[j]:
            beta = wall_extrapolation(x[i], y[i], z[i], x[j], y[j], z[j], wall_axis[j], wall_plane[j], beta_max)
            bu -= beta * data[k] * known_u[j]
            bv -= beta * data[k] * known_v[j]
            bw -= beta * data[k] * known_w[j]
            diagonal -= (beta - 1.0) * data[k]
            data[k] = 0.0
        else:
            gu += data[k] * known_u[j]
            gv += data[k] * known_v[j]
            gw += data[k] * known_w[j]
            data[k] *= theta
    return diagonal, bu, bv, bw, gu, gv, gw


@njit(cache=True, parallel=True)
def viscous_system(data, indptr, indices, dirichlet, rho, volume, a_trace, reynolds, dt, theta, u, v, w, gx, gy, gz,
                   x, y, z, wall_axis, wall_plane, beta_max, rhs_u, rhs_v, rhs_w):
    """The 2-D ``sph.integration.viscous_system`` in 3-D: the μ graph Laplacian G_μ of
    ``assemble_laplacian_matrix`` (κ = μ) turned, in place, into the θ-method form of Eq. (21) scaled by
    c_i = ρ_i Re V_i tr a_i/(2d Δt), d = 3: (c_i + θ G_μ) u* = c_i (uⁿ + Δt g) − (1 − θ) G_μ uⁿ. Dirichlet rows
    (walls) become u* = uⁿ (the wall's velocity); a fluid row's wall neighbours go to the right side with the
    wall extrapolation (``_wall_neighbours``). Non-Dirichlet rows of the result keep the matrix symmetric."""
    for i in prange(rho.shape[0]):
        r0 = indptr[i]
        if dirichlet[i]:
            data[r0] = 1.0
            for k in range(r0 + 1, indptr[i + 1]):
                data[k] = 0.0
            rhs_u[i] = u[i]
            rhs_v[i] = v[i]
            rhs_w[i] = w[i]
            continue
        c = rho[i] * reynolds * volume[i] * a_trace[i] / (2.0 * DIM * dt)
        diagonal, bu, bv, bw, gu, gv, gw = _wall_neighbours(i, data, indptr, indices, dirichlet, x, y, z, wall_axis,
                                                            wall_plane, beta_max, u, v, w, theta)
        bu += c * (u[i] + dt * gx[i])
        bv += c * (v[i] + dt * gy[i])
        bw += c * (w[i] + dt * gz[i])
        if theta != 1.0:
            bu -= (1.0 - theta) * (gu + diagonal * u[i])
            bv -= (1.0 - theta) * (gv + diagonal * v[i])
            bw -= (1.0 - theta) * (gw + diagonal * w[i])
        data[r0] = c + theta * diagonal
        rhs_u[i] = bu
        rhs_v[i] = bv
        rhs_w[i] = bw


@njit(cache=True, parallel=True)
def stokes_system(data, indptr, indices, dirichlet, volume, a_trace, fx, fy, fz, known_u, known_v, known_w, x, y, z,
                  wall_axis, wall_plane, beta_max, rhs_u, rhs_v, rhs_w):
    """The steady Stokes problem ∇·(μ∇u) = −f (Eq. 14 at rest in time, no pressure gradient beyond the driving
    force f per unit volume) from the μ graph Laplacian G_μ, in place: G_μ u = (V_i tr a_i/2d) f_i on the free
    rows, d = 3, with the wall neighbours on the right side as in ``viscous_system``; Dirichlet rows u = known."""
    for i in prange(volume.shape[0]):
        r0 = indptr[i]
        if dirichlet[i]:
            data[r0] = 1.0
            for k in range(r0 + 1, indptr[i + 1]):
                data[k] = 0.0
            rhs_u[i] = known_u[i]
            rhs_v[i] = known_v[i]
            rhs_w[i] = known_w[i]
            continue
        diagonal, bu, bv, bw, _, _, _ = _wall_neighbours(i, data, indptr, indices, dirichlet, x, y, z, wall_axis,
                                                         wall_plane, beta_max, known_u, known_v, known_w, 1.0)
        scale = volume[i] * a_trace[i] / (2.0 * DIM)
        data[r0] = diagonal
        rhs_u[i] = bu + scale * fx[i]
        rhs_v[i] = bv + scale * fy[i]
        rhs_w[i] = bw + scale * fz[i]
