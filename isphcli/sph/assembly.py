"""The matrices of the implicit solves over the pairs of ``pairs.PairCache`` (Eqs. 15, 16, 21, 24): the graph
Laplacian of a pair coefficient, whose column indices and row pointers are the cache's, and the excess
viscosity's 2×2 coupling blocks with the right-side terms of the implicit viscous system. The pair formulas are
``sph/operators.py``'s; the matrix applied to f is the operator of ``pairs`` applied to f
(tests/sph/test_assembly.py).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .neighbors import displacement
from .operators import (DIM, VISCOUS_BODY_RELATIVE, VISCOUS_STRESS, harmonic_mean, laplacian_coefficient,
                        laplacian_factor, pair_form)


@njit(cache=True, parallel=True)
def assemble_laplacian_matrix(x, y, box, first, count, neighbour, dwr, eta2, volume, kappa, form, kappa_base, body_of,
                              data):
    """The values of the symmetric form of the operator of Eq. (15), K_ij = −V_i V_j κ_ij F_ij (≥ 0) as a graph
    Laplacian, (G f)_i = Σ_j K_ij (f_i − f_j) = −(V_i tr a_i / 2d) [∇·(κ∇f)]_i, in the cache's packed rows: the
    matrix is (data, ``PairCache.neighbour[:nnz]``, ``PairCache.indptr``), the diagonal Σ_j K_ij first in each row.
    The pair coefficient κ_ij is the one of the form ``form`` (``operators.laplacian_coefficient``): the harmonic
    mean of Eq. (16) in the Laplacian form (the pressure matrix, κ = 1/ρ, and the viscous one, κ = μ); in the
    body-relative form κ_ij = μ_b (``kappa_base``) on a pair inside one body (``body_of``), whose excess
    ``assemble_coupling`` adds in the central form (``operators.pair_form``)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(count.shape[0]):
        diag = 0.0
        for k in range(first[i], first[i] + count[i]):
            j = neighbour[k]
            dx, dy = displacement(x, y, i, j, len_x, len_y, per_x, per_y)
            lap_k = laplacian_factor(dwr[k], dx * dx + dy * dy, eta2)
            kappa_ij = laplacian_coefficient(pair_form(form, body_of[i], body_of[j]), kappa[i], kappa[j], kappa_base)
            kij = -volume[i] * volume[j] * kappa_ij * lap_k
            data[k] = -kij
            diag += kij
        data[first[i] - 1] = diag


@njit(cache=True, inline="always")
def _central_excess(form, mu_i, mu_j, mu_base, body_i, body_j):
    """The excess viscosity a pair carries in the central form: every excess pair of the stress form, the pairs
    inside one body of the body-relative form (``operators.pair_form``); 0 otherwise."""
    if pair_form(form, body_i, body_j) != VISCOUS_STRESS:
        return 0.0
    return harmonic_mean(mu_i, mu_j) - mu_base


class CouplingMatrix:
    """The excess-viscosity part of the implicit stress-form viscous operator: per pair a 2×2 block
    B_ij = θ K_ij e_ij e_ijᵀ with K_ij = −(d + 2) V_i V_j (μ_ij − μ_b) F_ij ≥ 0, stored as CSR (diagonal first
    in each row) in three arrays for the xx, xy and yy entries. Only rows with an excess pair (a body and the
    band around it) hold entries. Sized by its entries (``pairs.grown_capacity``; regrown only when they outgrow it)."""

    def __init__(self, n: int):
        self.indptr = np.zeros(n + 1, np.int32)
        self.capacity = 0
        self.indices = np.zeros(0, np.int32)
        self.xx = np.zeros(0)
        self.xy = np.zeros(0)
        self.yy = np.zeros(0)
        self.nnz = 0

    def ensure(self, capacity: int) -> None:
        if capacity > self.capacity:
            self.capacity = capacity
            self.indices = np.zeros(capacity, np.int32)
            self.xx = np.zeros(capacity)
            self.xy = np.zeros(capacity)
            self.yy = np.zeros(capacity)


@njit(cache=True, parallel=True)
def _coupling_row_lengths(start, count, neighbour, mu, mu_base, form, body_of, dirichlet, lengths):
    for i in prange(count.shape[0]):
        c = 0
        if not dirichlet[i]:
            for k in range(start[i], start[i] + count[i]):
                j = neighbour[k]
                if _central_excess(form, mu[i], mu[j], mu_base, body_of[i], body_of[j]) > 0.0:
                    c += 1
            if c > 0:
                c += 1
        lengths[i] = c


@njit(cache=True)
def coupling_row_pointers(start, count, neighbour, mu, mu_base, form, body_of, dirichlet, indptr):
    """Row pointers of the coupling: the diagonal and one entry per central excess pair (``_central_excess``), in
    rows that are not Dirichlet (walls, held bodies). Returns the number of entries."""
    n = count.shape[0]
    _coupling_row_lengths(start, count, neighbour, mu, mu_base, form, body_of, dirichlet, indptr[1:])
    indptr[0] = 0
    for i in range(n):
        indptr[i + 1] += indptr[i]
    return indptr[n]


@njit(cache=True, parallel=True)
def assemble_coupling(x, y, box, start, count, neighbour, dwr, eta2, volume, mu, mu_base, form, body_of, dirichlet,
                      theta, u, v, indptr, indices, cxx, cxy, cyy, rhs_u, rhs_v):
    """Fill the coupling blocks θ B_ij (``CouplingMatrix``) of the θ-method system of Eq. (21) and update its
    right side: a Dirichlet neighbour's known velocity moves there, and with θ < 1 the explicit part
    −(1 − θ) Σ_j B_ij (u_i − u_j) of the current velocity is added."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(count.shape[0]):
        row = indptr[i]
        if indptr[i + 1] == row:
            continue
        indices[row] = i
        dxx = 0.0
        dxy = 0.0
        dyy = 0.0
        bu = 0.0
        bv = 0.0
        eu = 0.0
        ev = 0.0
        pos = row + 1
        for k in range(start[i], start[i] + count[i]):
            j = neighbour[k]
            excess = _central_excess(form, mu[i], mu[j], mu_base, body_of[i], body_of[j])
            if excess <= 0.0:
                continue
            dx, dy = displacement(x, y, i, j, len_x, len_y, per_x, per_y)
            r2 = dx * dx + dy * dy
            kij = -(DIM + 2) * volume[i] * volume[j] * excess * laplacian_factor(dwr[k], r2, eta2) / r2
            bxx = kij * dx * dx
            bxy = kij * dx * dy
            byy = kij * dy * dy
            dxx += bxx
            dxy += bxy
            dyy += byy
            du = u[i] - u[j]
            dv = v[i] - v[j]
            eu += bxx * du + bxy * dv
            ev += bxy * du + byy * dv
            indices[pos] = j
            if dirichlet[j]:
                bu += theta * (bxx * u[j] + bxy * v[j])
                bv += theta * (bxy * u[j] + byy * v[j])
                cxx[pos] = 0.0
                cxy[pos] = 0.0
                cyy[pos] = 0.0
            else:
                cxx[pos] = -theta * bxx
                cxy[pos] = -theta * bxy
                cyy[pos] = -theta * byy
            pos += 1
        cxx[row] = theta * dxx
        cxy[row] = theta * dxy
        cyy[row] = theta * dyy
        rhs_u[i] += bu - (1.0 - theta) * eu
        rhs_v[i] += bv - (1.0 - theta) * ev


@njit(cache=True, parallel=True)
def add_band_rotation(x, y, box, start, count, neighbour, dwr, eta2, volume, mu, mu_base, band_omega, body_of,
                      dirichlet, rhs_u, rhs_v):
    """The body-relative form's rotation term on the right side of the implicit system of Eq. (21): with the
    Laplacian matrix of the full μ on the left, Σ_j K^e_ij (Ω_ij × r_ij), K^e_ij = −V_i V_j (μ_ij − μ_b) F_ij ≥ 0,
    the band's excess pairs' part of that matrix (``assemble_laplacian_matrix`` of the body-relative form) applied
    to the band's rigid rotation (Ω_ij lagged, from the last projection), so that a rigid motion at Ω_ij feels no
    excess
    (``operators.viscous_pair``). Antisymmetric pair by pair: it adds no momentum."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(count.shape[0]):
        if dirichlet[i]:
            continue
        bu = 0.0
        bv = 0.0
        for k in range(start[i], start[i] + count[i]):
            j = neighbour[k]
            if pair_form(VISCOUS_BODY_RELATIVE, body_of[i], body_of[j]) != VISCOUS_BODY_RELATIVE:
                continue
            excess = harmonic_mean(mu[i], mu[j]) - mu_base
            if excess <= 0.0:
                continue
            dx, dy = displacement(x, y, i, j, len_x, len_y, per_x, per_y)
            q = -volume[i] * volume[j] * excess * laplacian_factor(dwr[k], dx * dx + dy * dy, eta2) \
                * 0.5 * (band_omega[i] + band_omega[j])
            bu -= q * dy
            bv += q * dx
        rhs_u[i] += bu
        rhs_v[i] += bv
