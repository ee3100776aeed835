"""Conjugate gradients for the two velocity components of the implicit viscous predictor (Eq. 21), preconditioned
by an exact solve on the stiff rows (the solid and its band) and the diagonal elsewhere; and the detection of
those rows, which the coupled solver (``coupled_cg``) shares.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numba import njit, prange

from .base import LinearSolver, Scratch
from .kernels import chunk_partials, csr_matvec_pair, csr_tuple, pair_dots, pair_residual


@njit(cache=True, inline="always")
def _store_row_ratio(i, off, excess, ratio):
    """Row i's ratio of off-diagonal magnitude to diagonal excess; returns (its log, 1) when it counts
    towards the typical row, else (0, 0)."""
    if off > 0.0 and excess > 0.0:
        ratio[i] = off / excess
        return math.log(ratio[i]), 1
    ratio[i] = np.inf if off > 0.0 else 0.0
    return 0.0, 0


@njit(cache=True)
def mark_above_typical(ratio, log_sum, counted, relative, mark):
    """Mark the rows whose ratio exceeds 1 and ``relative`` times the geometric mean of the counted rows' ratios;
    returns the count."""
    threshold = 1.0
    if counted > 0:
        threshold = max(1.0, relative * math.exp(log_sum / counted))
    count = 0
    for i in range(ratio.shape[0]):
        mark[i] = ratio[i] > threshold
        if mark[i]:
            count += 1
    return count


@njit(cache=True, inline="always")
def _off_diagonal_magnitude(data, indptr, i):
    """Σ |a_ij| over row i's off-diagonal entries (the diagonal is stored first in each row)."""
    off = 0.0
    for k in range(indptr[i] + 1, indptr[i + 1]):
        off += abs(data[k])
    return off


@njit(cache=True)
def stiff_rows(data, indptr, relative, ratio, mark):
    """Mark the rows dominated by their coupling far more than the typical row: the ratio of a row's
    off-diagonal magnitude to its diagonal excess over it exceeds both 1 and ``relative`` times the
    geometric mean of that ratio over all rows. The typical (fluid) row's ratio grows as Δt/(Re h²), so
    an absolute threshold would take in the whole fluid at fine resolution; the solid's rows stand out
    by about λ_μ whatever the resolution. Returns the count."""
    log_sum = 0.0
    counted = 0
    for i in range(indptr.shape[0] - 1):
        off = _off_diagonal_magnitude(data, indptr, i)
        lg, c = _store_row_ratio(i, off, data[indptr[i]] - off, ratio)
        log_sum += lg
        counted += c
    return mark_above_typical(ratio, log_sum, counted, relative, mark)


@njit(cache=True)
def coupled_stiff_rows(data, indptr, c_ptr, cxx, cyy, relative, ratio, mark):
    """``stiff_rows`` for the coupled system: a row's coupling counts with the mean magnitude of its xx and
    yy entries beside the scalar matrix's off-diagonal ones."""
    log_sum = 0.0
    counted = 0
    for i in range(indptr.shape[0] - 1):
        off = _off_diagonal_magnitude(data, indptr, i)
        excess = data[indptr[i]] - off
        for k in range(c_ptr[i] + 1, c_ptr[i + 1]):
            off += 0.5 * (abs(cxx[k]) + abs(cyy[k]))
        lg, c = _store_row_ratio(i, off, excess, ratio)
        log_sum += lg
        counted += c
    return mark_above_typical(ratio, log_sum, counted, relative, mark)


@njit(cache=True)
def stiff_block(matrix, rows, position, coupling, coupled):
    """The submatrix of the marked ``rows`` as COO triplets, in the block's own numbering: the scalar matrix
    A_RR of ``matrix`` (data, indices, indptr), or with ``coupled`` the 2m × 2m block
    [[A + C_xx, C_xy], [C_xy, A + C_yy]]_RR of both velocity components (``coupling``: indptr, indices, xx, xy, yy).
    Sized by the block, not by the whole system: ``position`` (−1 everywhere on entry and on return) maps a row to
    its place in the block."""
    data, indices, indptr = matrix
    c_ptr, c_idx, cxx, cxy, cyy = coupling
    m = rows.shape[0]
    for k in range(m):
        position[rows[k]] = k
    count = 0
    for k in range(m):
        i = rows[k]
        for e in range(indptr[i], indptr[i + 1]):
            if position[indices[e]] >= 0:
                count += 1
        if coupled:
            for e in range(c_ptr[i], c_ptr[i + 1]):
                if position[c_idx[e]] >= 0:
                    count += 1
    total = (2 if coupled else 1) * count + (2 * count if coupled else 0)
    r = np.empty(total, np.int64)
    c = np.empty(total, np.int64)
    v = np.empty(total)
    w = 0
    for k in range(m):
        i = rows[k]
        for e in range(indptr[i], indptr[i + 1]):
            q = position[indices[e]]
            if q >= 0:
                r[w] = k
                c[w] = q
                v[w] = data[e]
                w += 1
                if coupled:
                    r[w] = k + m
                    c[w] = q + m
                    v[w] = data[e]
                    w += 1
        if coupled:
            for e in range(c_ptr[i], c_ptr[i + 1]):
                q = position[c_idx[e]]
                if q >= 0:
                    r[w] = k
                    c[w] = q
                    v[w] = cxx[e]
                    r[w + 1] = k + m
                    c[w + 1] = q + m
                    v[w + 1] = cyy[e]
                    r[w + 2] = k
                    c[w + 2] = q + m
                    v[w + 2] = cxy[e]
                    r[w + 3] = k + m
                    c[w + 3] = q
                    v[w + 3] = cxy[e]
                    w += 4
    for k in range(m):
        position[rows[k]] = -1
    return r[:w], c[:w], v[:w]


@njit(cache=True, parallel=True)
def _diagonal_part(data, indptr, r_a, r_b, z_a, z_b):
    for i in prange(r_a.shape[0]):
        d = data[indptr[i]]
        z_a[i] = r_a[i] / d
        z_b[i] = r_b[i] / d


@njit(cache=True, parallel=True)
def _pair_update(alpha_a, alpha_b, p_a, p_b, q_a, q_b, x_a, x_b, r_a, r_b):
    for i in prange(p_a.shape[0]):
        x_a[i] += alpha_a * p_a[i]
        x_b[i] += alpha_b * p_b[i]
        r_a[i] -= alpha_a * q_a[i]
        r_b[i] -= alpha_b * q_b[i]


@njit(cache=True, parallel=True)
def _pair_direction(beta_a, beta_b, z_a, z_b, p_a, p_b):
    for i in prange(p_a.shape[0]):
        p_a[i] = z_a[i] + beta_a * p_a[i]
        p_b[i] = z_b[i] + beta_b * p_b[i]


class StiffBlockCG(LinearSolver):
    """Conjugate gradients for two right-hand sides of one symmetric positive definite matrix (the two
    velocity components of the implicit viscous predictor), both advanced with one pass over the matrix
    per iteration.

    Preconditioner: block Jacobi with two blocks. Rows far more dominated by their couplings than the
    typical row (in the viscous system: the solid's particles and, with WAM, the fluid band beside them,
    where μ is λ_μ times the fluid's; see ``stiff_rows``) form a small stiff block that is factorised
    exactly (sparse LU); every other row is scaled by its diagonal. The stiff block holds the large eigenvalues
    that make the diagonal preconditioner's iteration count grow with λ_μ and with (D/Δx)², so the iteration count
    no longer depends on either. The factorisation is redone at every solve (a few hundred to a few
    thousand rows). The result does not depend on the thread count: dot products are summed in fixed chunks.
    """

    components = (2,)

    def __init__(self, name: str, tol: float, max_iter: int, stiff_relative: float = 4.0,
                 scratch: Scratch | None = None):
        super().__init__(name, tol, max_iter, scratch)
        self.stiff_relative = stiff_relative
        self.stiff_count = 0
        self._mark = None
        self._ratio = None
        self._position = None
        self._partial = chunk_partials()

    def _factorise(self, A: sp.csr_matrix):
        n = A.shape[0]
        if self._mark is None or self._mark.shape[0] != n:
            self._mark = np.zeros(n, np.bool_)
            self._ratio = np.zeros(n)
        self.stiff_count = stiff_rows(A.data, A.indptr, self.stiff_relative, self._ratio, self._mark)
        if self.stiff_count == 0:
            return None, None
        rows = np.flatnonzero(self._mark)
        if self._position is None or self._position.shape[0] != n:
            self._position = np.full(n, -1, np.int64)
        empty = np.zeros(0)
        no_coupling = (np.zeros(1, A.indptr.dtype), np.zeros(0, A.indices.dtype), empty, empty, empty)
        r, c, v = stiff_block((A.data, A.indices, A.indptr), rows, self._position, no_coupling, False)
        self.setups += 1
        return rows, spla.splu(sp.csc_matrix((v, (r, c)), shape=(rows.shape[0],) * 2))

    def solve(self, A, rhs, x, coupling=None):
        """Both components to ``tol`` each; the statistics' residual is the worse component's."""
        self._check_call(rhs, x, coupling)
        (b_a, b_b), (x_a, x_b) = rhs, x
        n = A.shape[0]
        norms = (float(np.linalg.norm(b_a)), float(np.linalg.norm(b_b)))
        if not all(math.isfinite(v) for v in norms):
            raise self._not_finite()
        r_a, r_b, z_a, z_b, p_a, p_b, q_a, q_b = self._scratch.rows(8, n)
        rows, lu = self._factorise(A)
        data, indices, indptr = csr_tuple(A)

        def precondition():
            _diagonal_part(data, indptr, r_a, r_b, z_a, z_b)
            if lu is not None:
                z = lu.solve(np.column_stack((r_a[rows], r_b[rows])))
                z_a[rows] = z[:, 0]
                z_b[rows] = z[:, 1]

        bn_a = norms[0] if norms[0] > 0.0 else 1.0
        bn_b = norms[1] if norms[1] > 0.0 else 1.0
        if norms[0] == 0.0:
            x_a[:] = 0.0
        if norms[1] == 0.0:
            x_b[:] = 0.0
        csr_matvec_pair(data, indices, indptr, x_a, x_b, q_a, q_b)
        pair_residual(b_a, b_b, q_a, q_b, r_a, r_b)
        part = self._partial
        ra, rb = pair_dots(r_a, r_a, r_b, r_b, part)
        rel_a, rel_b = math.sqrt(ra) / bn_a, math.sqrt(rb) / bn_b
        precondition()
        p_a[:] = z_a
        p_b[:] = z_b
        rz_a, rz_b = pair_dots(r_a, z_a, r_b, z_b, part)
        it = 0
        while (rel_a > self.tol or rel_b > self.tol) and it < self.max_iter:
            csr_matvec_pair(data, indices, indptr, p_a, p_b, q_a, q_b)
            pq_a, pq_b = pair_dots(p_a, q_a, p_b, q_b, part)
            # a component already converged is frozen (alpha = 0) rather than iterated on round-off
            alpha_a = rz_a / pq_a if rel_a > self.tol and pq_a > 0.0 else 0.0
            alpha_b = rz_b / pq_b if rel_b > self.tol and pq_b > 0.0 else 0.0
            _pair_update(alpha_a, alpha_b, p_a, p_b, q_a, q_b, x_a, x_b, r_a, r_b)
            ra, rb = pair_dots(r_a, r_a, r_b, r_b, part)
            rel_a, rel_b = math.sqrt(ra) / bn_a, math.sqrt(rb) / bn_b
            precondition()
            new_a, new_b = pair_dots(r_a, z_a, r_b, z_b, part)
            beta_a = new_a / rz_a if alpha_a != 0.0 and rz_a > 0.0 else 0.0
            beta_b = new_b / rz_b if alpha_b != 0.0 and rz_b > 0.0 else 0.0
            rz_a, rz_b = new_a, new_b
            _pair_direction(beta_a, beta_b, z_a, z_b, p_a, p_b)
            it += 1
        return self._finish(it, max(rel_a, rel_b))
