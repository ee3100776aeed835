"""Direct forms of the Laplacian (Eq. 15), the viscous force (Eq. 14) and the Laplacian matrix (Eqs. 15, 16, 24):
the kernel evaluated pair by pair over a neighbour list, as isphcli.sph.operators does for the gradient and
the divergence. The time step evaluates them over the pair cache (isphcli.sph.pair_cache); the tests use
these as its oracles and for the analytic checks of the operators."""

from numba import njit, prange

from isphcli.sph.neighbors import separation
from isphcli.sph.operators import (DIM, harmonic_mean, laplacian_pair_factor, pair_form, viscous_pair,
                                   wall_extrapolation)


@njit(cache=True, parallel=True)
def laplacian(x, y, box, start, index, h, volume, a_trace, kappa, f, out):
    """[∇·(κ∇f)]_i = (2d/tr a_i) Σ_j V_j κ_ij (f_i − f_j) F_ij (Eq. 15)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        s = 0.0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx, dy, r = separation(x, y, i, j, len_x, len_y, per_x, per_y)
            if r <= 0.0:
                continue
            s += volume[j] * harmonic_mean(kappa[i], kappa[j]) * (f[i] - f[j]) * laplacian_pair_factor(r, h)
        out[i] = 2.0 * DIM / a_trace[i] * s


@njit(cache=True, parallel=True)
def viscous_force(x, y, box, start, index, h, volume, a_trace, mu, mu_base, form, band_omega, body_of, u, v,
                  wall_axis, wall_plane, beta_max, out_x, out_y):
    """The viscous force for both velocity components (Eq. 14, operator of Eq. 15), in the form ``form``
    (``viscous_pair``); wall neighbours carry the velocity extrapolated through the wall
    (``wall_extrapolation``)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        sx = 0.0
        sy = 0.0
        own_wall = wall_axis[i] >= 0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx, dy, r = separation(x, y, i, j, len_x, len_y, per_x, per_y)
            if r <= 0.0:
                continue
            beta = 1.0
            if not own_wall:
                beta = wall_extrapolation(x[i], y[i], x[j], y[j], wall_axis[j], wall_plane[j], beta_max)
            fx, fy = viscous_pair(volume[j], mu[i], mu[j], mu_base, pair_form(form, body_of[i], body_of[j]),
                                  laplacian_pair_factor(r, h), beta, dx, dy, u[i] - u[j], v[i] - v[j],
                                  0.5 * (band_omega[i] + band_omega[j]))
            sx += fx
            sy += fy
        scale = 2.0 * DIM / a_trace[i]
        out_x[i] = scale * sx
        out_y[i] = scale * sy


@njit(cache=True, parallel=True)
def assemble_laplacian_matrix(x, y, box, start, index, h, volume, kappa, data, indices, indptr):
    """Symmetric form of the operator of Eq. (15): K_ij = −V_i V_j κ_ij F_ij (≥ 0) as a graph Laplacian.

    Row i holds its diagonal Σ_j K_ij first, then −K_ij for each neighbour, so that
    (G f)_i = Σ_j K_ij (f_i − f_j) = −(V_i tr a_i / 2d) [∇·(κ∇f)]_i.
    """
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    n = x.shape[0]
    for i in prange(n):
        row = start[i] + i
        indptr[i] = row
        indices[row] = i
        diag = 0.0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx, dy, r = separation(x, y, i, j, len_x, len_y, per_x, per_y)
            kij = 0.0
            if r > 0.0:
                kij = -volume[i] * volume[j] * harmonic_mean(kappa[i], kappa[j]) * laplacian_pair_factor(r, h)
            pos = row + 1 + (k - start[i])
            indices[pos] = j
            data[pos] = -kij
            diag += kij
        data[row] = diag
    indptr[n] = start[n] + n
