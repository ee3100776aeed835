"""The step's fast path for the corrected operators (Eqs. 13, 14, 15, 16, 17): the kernel values of every pair inside
the support are computed once per step, at the positions where all the step's operators are evaluated,
and reused by each later pass.

The pair passes of ``operators`` spend their time reading the neighbours' positions and evaluating r, W'(r) and
the Laplacian factor of Eq. (15) (reading and r alone are about half of a pass: docs/results.md, Speed and
memory of the step), and a Verlet list with a skin holds about a third more pairs than the support.
``PairCache.fill`` keeps only the pairs with 0 < r < 3h, packed row by row, with W'(r)/r, and computes ψ and ĉ
in the same pass. Each row starts with a slot for the diagonal, so that the
cache's neighbour indices and row pointers are also the column indices and row pointers of the step's Laplacian
matrices, which then hold only their values. The functions below are the operators of ``operators`` over that
cache: same sums in the same order, so they agree with the direct forms to round-off
(tests/sph/test_pair_cache.py).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .kernels import QUINTIC_SUPPORT, cubic_w, quintic_dwdr, quintic_w
from .neighbors import minimum_image
from .operators import (DIM, ETA2_FACTOR, VISCOUS_BODY_RELATIVE, VISCOUS_STRESS, _store_inverse, harmonic_mean,
                        pair_form, viscous_pair, wall_extrapolation)


def grown_capacity(capacity: int, need: int) -> int:
    """Capacity for ``need`` entries: kept while it suffices, else ``need`` and an eighth more, so that a slowly
    growing count (the support pairs, a body's band) reallocates rarely."""
    return capacity if need <= capacity else need + need // 8 + 16


class PairCache:
    """The support's pairs, packed: row i holds a diagonal slot at ``indptr[i]`` (neighbour i, W'/r = 0, never
    visited by the pair passes) and its ``count[i]`` pairs from ``first[i] = indptr[i] + 1``. The pair passes
    take (``first``, ``count``, ``neighbour``, ``dwr``); a matrix over the pairs is
    (values, ``neighbour[:nnz]``, ``indptr``). Regrown, an eighth above need, only when the support holds more
    pairs than ever before (never otherwise inside a step)."""

    def __init__(self, n: int):
        self.count = np.zeros(n, np.int32)
        self.first = np.zeros(n, np.int32)
        self.indptr = np.zeros(n + 1, np.int32)
        self.capacity = 0
        self.neighbour = np.zeros(0, np.int32)
        self.dwr = np.zeros(0)

    @property
    def nnz(self) -> int:
        """Entries of a matrix over the pairs: the diagonals and the pairs."""
        return int(self.indptr[-1])

    @property
    def pairs(self) -> int:
        return int(self.count.sum())

    def release_kernel_gradients(self) -> None:
        """Free W'(r)/r (two thirds of the cache) while something that needs no pair pass takes much memory: the
        pressure solve's AMG set-up, the step's peak. ``restore_kernel_gradients`` computes it again."""
        self.dwr = np.zeros(0)

    def restore_kernel_gradients(self, x, y, box, h) -> None:
        """W'(r)/r again at the positions of the last ``fill``, bitwise as ``fill`` computed it."""
        if self.dwr.shape[0] != self.capacity:
            self.dwr = np.zeros(self.capacity)
            kernel_gradients(x, y, box, self.first, self.count, self.neighbour, h, self.dwr)

    def fill(self, x, y, box, start, index, h, colour, psi, colour_smoothed, counted: bool = False) -> None:
        """Cache the support's pairs of the neighbour list (``start``, ``index``) at x, y, with ψ and ĉ
        (``pair_geometry``). ``counted``: ``count`` already holds each row's support pairs at x, y (the neighbour
        list's build counted them, ``NeighborList.build``), so the counting pass is skipped; a row whose count
        turns out wrong is never overrun, and the cache is then counted and filled again."""
        if not counted:
            support_counts(x, y, box, start, index, h, self.count)
        if self._pack(x, y, box, start, index, h, colour, psi, colour_smoothed) > 0:
            support_counts(x, y, box, start, index, h, self.count)
            if self._pack(x, y, box, start, index, h, colour, psi, colour_smoothed) > 0:
                raise RuntimeError("pair cache: support counts disagree with the pairs found")

    def _pack(self, x, y, box, start, index, h, colour, psi, colour_smoothed) -> int:
        nnz = row_pointers(self.count, self.first, self.indptr)
        if nnz >= 2 ** 31:
            raise ValueError(f"{nnz} matrix entries exceed the 32-bit row pointers of the pair cache")
        capacity = grown_capacity(self.capacity, nnz)
        if capacity != self.capacity:
            self.capacity = capacity
            self.neighbour = np.zeros(capacity, np.int32)
            self.dwr = np.zeros(capacity)
        return pair_geometry(x, y, box, start, index, h, colour, self.first, self.count, self.neighbour, self.dwr,
                             psi, colour_smoothed)


@njit(cache=True, inline="always")
def _displacement(x, y, i, j, len_x, len_y, per_x, per_y):
    return minimum_image(x[i] - x[j], len_x, per_x), minimum_image(y[i] - y[j], len_y, per_y)


@njit(cache=True, parallel=True)
def support_counts(x, y, box, start, index, h, count):
    """The number of listed pairs with 0 < r < 3h in each row (``pair_geometry``'s test, on the same r)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    r_support = QUINTIC_SUPPORT * h
    for i in prange(x.shape[0]):
        c = 0
        for k in range(start[i], start[i + 1]):
            dx, dy = _displacement(x, y, i, index[k], len_x, len_y, per_x, per_y)
            r = math.sqrt(dx * dx + dy * dy)
            if r > 0.0 and r < r_support:
                c += 1
        count[i] = c


@njit(cache=True)
def row_pointers(count, first, indptr):
    """The packed rows' pointers (a diagonal slot, then the pairs); returns the entries of a matrix over them."""
    n = count.shape[0]
    indptr[0] = 0
    for i in range(n):
        first[i] = indptr[i] + 1
        indptr[i + 1] = indptr[i] + 1 + count[i]
    return indptr[n]


@njit(cache=True, parallel=True)
def kernel_gradients(x, y, box, first, count, neighbour, h, dwr):
    """W'(r)/r of the cached pairs, with ``pair_geometry``'s arithmetic."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        for k in range(first[i], first[i] + count[i]):
            dx, dy = _displacement(x, y, i, neighbour[k], len_x, len_y, per_x, per_y)
            r = math.sqrt(dx * dx + dy * dy)
            dwr[k] = quintic_dwdr(r, h) / r


@njit(cache=True, parallel=True)
def pair_geometry(x, y, box, start, index, h, colour, first, count, neighbour, dwr, psi, colour_smoothed):
    """Cache the pairs with 0 < r < 3h with W'(r)/r in the rows of ``row_pointers``; ψ_i = Σ_j W_ij with the self
    term and the Shepard-normalised colour ĉ_i (Eq. 6) from the same pass. The Laplacian factor F_ij of Eq. (15)
    is not stored: ``laplacian_factor`` gives it from W'(r)/r and r² in the passes that need it, which read r
    anyway. Returns the number of rows whose pairs did not match ``count`` (never written past their end)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    w0 = quintic_w(0.0, h)
    c0 = cubic_w(0.0, h)
    r_support = QUINTIC_SUPPORT * h
    mismatched = 0
    for i in prange(x.shape[0]):
        s = w0
        num = colour[i] * c0
        den = c0
        w = first[i]
        end = first[i] + count[i]
        found = 0
        neighbour[w - 1] = i
        dwr[w - 1] = 0.0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx, dy = _displacement(x, y, i, j, len_x, len_y, per_x, per_y)
            r2 = dx * dx + dy * dy
            r = math.sqrt(r2)
            s += quintic_w(r, h)
            wc = cubic_w(r, h)
            num += colour[j] * wc
            den += wc
            if r > 0.0 and r < r_support:
                found += 1
                if w < end:
                    dw = quintic_dwdr(r, h)
                    neighbour[w] = j
                    dwr[w] = dw / r
                    w += 1
        psi[i] = s
        colour_smoothed[i] = num / den
        if found != count[i]:
            mismatched += 1
    return mismatched


def eta_squared(h: float) -> float:
    """η² of the Laplacian factor (Eq. 15), for the passes' ``eta2`` argument."""
    return ETA2_FACTOR * h * h


@njit(cache=True, inline="always")
def laplacian_factor(dwr_k, r2, eta2):
    """F_ij = W'(r) r/(r² + η²) (Eq. 15) from the cached W'(r)/r."""
    return dwr_k * r2 / (r2 + eta2)


@njit(cache=True, inline="always")
def _tensor_terms(volume_j, dwr_k, lap_k, dx, dy):
    """One pair's contributions to a_i (Eq. 17) and to the second moment of ``_store_inverse``."""
    f = -volume_j * dwr_k
    return f * dx * dx, f * dx * dy, f * dy * dy, -volume_j * lap_k * (dx * dx + dy * dy)


@njit(cache=True, parallel=True)
def correction_tensor(x, y, box, start, count, neighbour, dwr, eta2, volume, by_moment, a_inv, a_trace, singular):
    """``operators.correction_tensor`` (Eq. 17) over the cache."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        axx = 0.0
        axy = 0.0
        ayy = 0.0
        moment = 0.0
        for k in range(start[i], start[i] + count[i]):
            j = neighbour[k]
            dx, dy = _displacement(x, y, i, j, len_x, len_y, per_x, per_y)
            lap_k = laplacian_factor(dwr[k], dx * dx + dy * dy, eta2)
            txx, txy, tyy, tm = _tensor_terms(volume[j], dwr[k], lap_k, dx, dy)
            axx += txx
            axy += txy
            ayy += tyy
            moment += tm
        _store_inverse(i, axx, axy, ayy, moment, by_moment, a_inv, a_trace, singular)


@njit(cache=True, parallel=True)
def correction_tensor_and_viscous_force(x, y, box, start, count, neighbour, dwr, eta2, volume, by_moment, a_inv,
                                        a_trace, singular, mu, mu_base, form, band_omega, body_of, u, v,
                                        wall_axis, wall_plane, beta_max, out_x, out_y):
    """``correction_tensor`` (Eq. 17) and ``viscous_force`` (Eq. 14) in one pass over the cache: the
    viscous sum needs tr a_i only as a final scale."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        axx = 0.0
        axy = 0.0
        ayy = 0.0
        moment = 0.0
        sx = 0.0
        sy = 0.0
        own_wall = wall_axis[i] >= 0
        for k in range(start[i], start[i] + count[i]):
            j = neighbour[k]
            dx, dy = _displacement(x, y, i, j, len_x, len_y, per_x, per_y)
            lap_k = laplacian_factor(dwr[k], dx * dx + dy * dy, eta2)
            txx, txy, tyy, tm = _tensor_terms(volume[j], dwr[k], lap_k, dx, dy)
            axx += txx
            axy += txy
            ayy += tyy
            moment += tm
            beta = 1.0
            if not own_wall:
                beta = wall_extrapolation(x[i], y[i], x[j], y[j], wall_axis[j], wall_plane[j], beta_max)
            fx, fy = viscous_pair(volume[j], mu[i], mu[j], mu_base, pair_form(form, body_of[i], body_of[j]), lap_k,
                                  beta, dx, dy, u[i] - u[j], v[i] - v[j], 0.5 * (band_omega[i] + band_omega[j]))
            sx += fx
            sy += fy
        _store_inverse(i, axx, axy, ayy, moment, by_moment, a_inv, a_trace, singular)
        scale = 2.0 * DIM / a_trace[i]
        out_x[i] = scale * sx
        out_y[i] = scale * sy


@njit(cache=True, parallel=True)
def viscous_force(x, y, box, start, count, neighbour, dwr, eta2, volume, a_trace, mu, mu_base, form, band_omega,
                  body_of, u, v, wall_axis, wall_plane, beta_max, out_x, out_y):
    """The viscous force of Eq. (14), in the form ``form`` (``operators.viscous_pair``; ``band_omega`` and
    ``body_of``, the band's angular velocity and each particle's body, are read by the body-relative form alone); wall
    neighbours carry the velocity extrapolated through the wall (``operators.wall_extrapolation``)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        sx = 0.0
        sy = 0.0
        own_wall = wall_axis[i] >= 0
        for k in range(start[i], start[i] + count[i]):
            j = neighbour[k]
            dx, dy = _displacement(x, y, i, j, len_x, len_y, per_x, per_y)
            beta = 1.0
            if not own_wall:
                beta = wall_extrapolation(x[i], y[i], x[j], y[j], wall_axis[j], wall_plane[j], beta_max)
            lap_k = laplacian_factor(dwr[k], dx * dx + dy * dy, eta2)
            fx, fy = viscous_pair(volume[j], mu[i], mu[j], mu_base, pair_form(form, body_of[i], body_of[j]), lap_k,
                                  beta, dx, dy, u[i] - u[j], v[i] - v[j], 0.5 * (band_omega[i] + band_omega[j]))
            sx += fx
            sy += fy
        scale = 2.0 * DIM / a_trace[i]
        out_x[i] = scale * sx
        out_y[i] = scale * sy


@njit(cache=True, parallel=True)
def gradient(x, y, box, start, count, neighbour, dwr, volume, a_inv, f, grad_x, grad_y):
    """``operators.gradient`` (Eq. 13) over the cache."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        bx = 0.0
        by = 0.0
        for k in range(start[i], start[i] + count[i]):
            j = neighbour[k]
            dx, dy = _displacement(x, y, i, j, len_x, len_y, per_x, per_y)
            c = volume[j] * (f[j] - f[i]) * dwr[k]
            bx += c * dx
            by += c * dy
        grad_x[i] = a_inv[i, 0] * bx + a_inv[i, 1] * by
        grad_y[i] = a_inv[i, 1] * bx + a_inv[i, 2] * by


@njit(cache=True, inline="always")
def _divergence_row(i, x, y, len_x, len_y, per_x, per_y, start, count, neighbour, dwr, volume, a_inv, u, v):
    bxx = 0.0
    bxy = 0.0
    byx = 0.0
    byy = 0.0
    for k in range(start[i], start[i] + count[i]):
        j = neighbour[k]
        dx, dy = _displacement(x, y, i, j, len_x, len_y, per_x, per_y)
        c = volume[j] * dwr[k]
        du = c * (u[j] - u[i])
        dv = c * (v[j] - v[i])
        bxx += du * dx
        bxy += du * dy
        byx += dv * dx
        byy += dv * dy
    return bxx * a_inv[i, 0] + bxy * a_inv[i, 1] + byx * a_inv[i, 1] + byy * a_inv[i, 2]


@njit(cache=True, parallel=True)
def divergence(x, y, box, start, count, neighbour, dwr, volume, a_inv, u, v, div):
    """``operators.divergence`` (Eq. 13) over the cache."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        div[i] = _divergence_row(i, x, y, len_x, len_y, per_x, per_y, start, count, neighbour, dwr, volume, a_inv, u, v)


@njit(cache=True, parallel=True)
def divergence_of_two(x, y, box, start, count, neighbour, dwr, volume, a_inv, u_a, v_a, u_b, v_b, div_a, div_b):
    """``divergence`` of two velocity fields in one pass over the particles (each row's pairs are read again from
    cache for the second), bitwise as two calls."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        div_a[i] = _divergence_row(i, x, y, len_x, len_y, per_x, per_y, start, count, neighbour, dwr, volume, a_inv,
                                   u_a, v_a)
        div_b[i] = _divergence_row(i, x, y, len_x, len_y, per_x, per_y, start, count, neighbour, dwr, volume, a_inv,
                                   u_b, v_b)


@njit(cache=True, parallel=True)
def assemble_laplacian_matrix(x, y, box, first, count, neighbour, dwr, eta2, volume, kappa, data):
    """The values of the Laplacian matrix (Eqs. 15, 16, symmetric form; its direct form is
    tests/sph/direct_operators.py) over the cache, in the cache's packed rows: the matrix is
    (data, ``PairCache.neighbour``, ``PairCache.indptr``), the diagonal first in each row and no skin entries."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(count.shape[0]):
        diag = 0.0
        for k in range(first[i], first[i] + count[i]):
            j = neighbour[k]
            dx, dy = _displacement(x, y, i, j, len_x, len_y, per_x, per_y)
            lap_k = laplacian_factor(dwr[k], dx * dx + dy * dy, eta2)
            kij = -volume[i] * volume[j] * harmonic_mean(kappa[i], kappa[j]) * lap_k
            data[k] = -kij
            diag += kij
        data[first[i] - 1] = diag


@njit(cache=True, parallel=True)
def assemble_body_relative_matrix(x, y, box, first, count, neighbour, dwr, eta2, volume, mu, mu_base, body_of, data):
    """``assemble_laplacian_matrix`` of the body-relative form's velocity operator: κ_ij = μ_ij (Eq. 16) on the band's
    pairs, μ_b on a pair inside one body, whose excess ``assemble_coupling`` adds in the central form
    (``operators.pair_form``)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(count.shape[0]):
        diag = 0.0
        for k in range(first[i], first[i] + count[i]):
            j = neighbour[k]
            dx, dy = _displacement(x, y, i, j, len_x, len_y, per_x, per_y)
            lap_k = laplacian_factor(dwr[k], dx * dx + dy * dy, eta2)
            inner = pair_form(VISCOUS_BODY_RELATIVE, body_of[i], body_of[j]) == VISCOUS_STRESS
            kappa = mu_base if inner else harmonic_mean(mu[i], mu[j])
            kij = -volume[i] * volume[j] * kappa * lap_k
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
    band around it) hold entries. Sized by its entries (``grown_capacity``; regrown only when they outgrow it)."""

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
            dx, dy = _displacement(x, y, i, j, len_x, len_y, per_x, per_y)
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
    the band's excess pairs' part of that matrix (``assemble_body_relative_matrix``) applied to the band's rigid
    rotation (Ω_ij lagged, from the last projection), so that a rigid motion at Ω_ij feels no excess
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
            dx, dy = _displacement(x, y, i, j, len_x, len_y, per_x, per_y)
            q = -volume[i] * volume[j] * excess * laplacian_factor(dwr[k], dx * dx + dy * dy, eta2) \
                * 0.5 * (band_omega[i] + band_omega[j])
            bu -= q * dy
            bv += q * dx
        rhs_u[i] += bu
        rhs_v[i] += bv
