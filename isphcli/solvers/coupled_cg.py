"""Conjugate gradients on the coupled system of the stress-form and body-relative implicit viscous predictor
(Eq. 21): the scalar matrix A (the base viscosity, one per velocity component) plus the 2×2-block coupling C of the
excess viscosity (``assembly.CouplingMatrix``)."""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numba import njit, prange

from .base import LinearSolver, Scratch
from .kernels import REDUCTION_CHUNKS, chunk_bounds, chunk_partials, csr_tuple, pair_dots, pair_residual, pair_row, \
    sum_chunks, unsigned
from .stiff_block_cg import coupled_stiff_rows, stiff_block


@njit(cache=True, inline="always")
def _coupled_row(i, data, indices, indptr, c_ptr, c_idx, cxx, cxy, cyy, xa, xb):
    """Row i of (A ⊗ I + C)(x_a, x_b)."""
    sa, sb = pair_row(i, data, indices, indptr, xa, xb)
    for k in range(c_ptr[i], c_ptr[i + 1]):
        j = c_idx[k]
        sa += cxx[k] * xa[j] + cxy[k] * xb[j]
        sb += cxy[k] * xa[j] + cyy[k] * xb[j]
    return sa, sb


# The parallel kernels take their arrays one by one; the tuples of the solver's calls are opened by serial
# wrappers, since numba's parallel regions lose the writes to arrays taken out of a tuple argument.


@njit(cache=True, parallel=True)
def _coupled_matvec(data, indices, indptr, c_ptr, c_idx, cxx, cxy, cyy, xa, xb, out_a, out_b):
    for i in prange(indptr.shape[0] - 1):
        out_a[i], out_b[i] = _coupled_row(i, data, indices, indptr, c_ptr, c_idx, cxx, cxy, cyy, xa, xb)


@njit(cache=True)
def coupled_matvec(matrix, coupling, x, out):
    """(A ⊗ I + C) applied to x = (x_a, x_b), into out = (out_a, out_b): the scalar matrix (data, indices, indptr) on
    each component plus the 2×2-block coupling C (indptr, indices, xx, xy, yy); rows without coupling entries cost
    one test."""
    data, indices, indptr = matrix
    c_ptr, c_idx, cxx, cxy, cyy = coupling
    _coupled_matvec(data, indices, indptr, c_ptr, c_idx, cxx, cxy, cyy, x[0], x[1], out[0], out[1])


@njit(cache=True)
def _direction_and_product(first, beta, matrix, coupling, z, p, q, partial):
    """The new search direction p ← z + βp and its product q ← (A ⊗ I + C) z + βq (= the product of the new p,
    without a second pass), and p·q, in one parallel region; ``first``: p ← z, q ← the product of z. Each of z, p, q
    is the pair of components. Summed in fixed chunks (the result does not depend on the thread count)."""
    data, indices, indptr = matrix
    c_ptr, c_idx, cxx, cxy, cyy = coupling
    return _direction_and_product_rows(first, beta, data, indices, indptr, c_ptr, c_idx, cxx, cxy, cyy, z[0], z[1],
                                       p[0], p[1], q[0], q[1], partial)


@njit(cache=True, parallel=True)
def _direction_and_product_rows(first, beta, data, indices, indptr, c_ptr, c_idx, cxx, cxy, cyy, z_a, z_b, p_a, p_b,
                                q_a, q_b, partial):
    n = indptr.shape[0] - 1
    for c in prange(REDUCTION_CHUNKS):
        lo, hi = chunk_bounds(c, n)
        s = 0.0
        for i in range(lo, hi):
            sa, sb = _coupled_row(i, data, indices, indptr, c_ptr, c_idx, cxx, cxy, cyy, z_a, z_b)
            if first:
                pa, pb, qa, qb = z_a[i], z_b[i], sa, sb
            else:
                pa = z_a[i] + beta * p_a[i]
                pb = z_b[i] + beta * p_b[i]
                qa = sa + beta * q_a[i]
                qb = sb + beta * q_b[i]
            p_a[i] = pa
            p_b[i] = pb
            q_a[i] = qa
            q_b[i] = qb
            s += pa * qa + pb * qb
        partial[c, 0] = s
    return sum_chunks(partial, 0)


@njit(cache=True, inline="always")
def _block_diagonal_solve(data, indptr, c_ptr, cxx, cxy, cyy, i, ra, rb):
    """Row i's 2×2 diagonal block of A ⊗ I + C solved for (ra, rb)."""
    d = data[indptr[i]]
    if c_ptr[i + 1] > c_ptr[i]:
        k = c_ptr[i]
        pxx = d + cxx[k]
        pxy = cxy[k]
        pyy = d + cyy[k]
        det = pxx * pyy - pxy * pxy
        return (pyy * ra - pxy * rb) / det, (pxx * rb - pxy * ra) / det
    return ra / d, rb / d


@njit(cache=True)
def _step_and_precondition(alpha, matrix, coupling, stiff, p, q, x, r, z, partial):
    """x ← x + αp, r ← r − αq, z ← the 2×2 block-diagonal preconditioner applied to r, in one parallel region (each
    of p, q, x, r, z the pair of components); returns r·r and r·z over the rows outside the stiff block (whose z the
    caller sets), in fixed chunks."""
    return _step_and_precondition_rows(alpha, matrix[0], matrix[2], coupling[0], coupling[2], coupling[3], coupling[4],
                                       stiff, p[0], p[1], q[0], q[1], x[0], x[1], r[0], r[1], z[0], z[1], partial)


@njit(cache=True, parallel=True)
def _step_and_precondition_rows(alpha, data, indptr, c_ptr, cxx, cxy, cyy, stiff, p_a, p_b, q_a, q_b, x_a, x_b,
                                r_a, r_b, z_a, z_b, partial):
    n = indptr.shape[0] - 1
    for c in prange(REDUCTION_CHUNKS):
        lo, hi = chunk_bounds(c, n)
        rr = 0.0
        rz = 0.0
        for i in range(lo, hi):
            x_a[i] += alpha * p_a[i]
            x_b[i] += alpha * p_b[i]
            ra = r_a[i] - alpha * q_a[i]
            rb = r_b[i] - alpha * q_b[i]
            r_a[i] = ra
            r_b[i] = rb
            rr += ra * ra + rb * rb
            za, zb = _block_diagonal_solve(data, indptr, c_ptr, cxx, cxy, cyy, i, ra, rb)
            z_a[i] = za
            z_b[i] = zb
            if not stiff[i]:
                rz += ra * za + rb * zb
        partial[c, 0] = rr
        partial[c, 1] = rz
    return sum_chunks(partial, 0), sum_chunks(partial, 1)


@njit(cache=True)
def _gather_pair(rows, a, b, out):
    m = rows.shape[0]
    for k in range(m):
        out[k] = a[rows[k]]
        out[m + k] = b[rows[k]]


@njit(cache=True)
def _scatter_pair_dot(rows, z, r_a, r_b, z_a, z_b):
    """z_a, z_b ← the stiff block's solution on its rows; returns their r·z (in row order)."""
    m = rows.shape[0]
    s = 0.0
    for k in range(m):
        i = rows[k]
        z_a[i] = z[k]
        z_b[i] = z[m + k]
        s += r_a[i] * z[k] + r_b[i] * z[m + k]
    return s


class CoupledCG(LinearSolver):
    """Conjugate gradients on the coupled system A ⊗ I + C. Both are symmetric, so the system is symmetric positive
    definite. Preconditioner as ``stiff_block_cg.StiffBlockCG``: the stiff rows (a body and its band) form one block
    of both components, factorised exactly (sparse LU), every other row is scaled by its own 2×2 diagonal block
    (with ``stiff=False`` only the latter). Converged when the residual of both components together is below
    ``tol`` relative to the right side; dot products are summed in fixed chunks, so the result does not
    depend on the thread count.

    Each iteration is two parallel regions (``_direction_and_product``, ``_step_and_precondition``) and the stiff
    block's triangular solves between them: a parallel region costs a thread wake-up, and on a machine whose cores
    are shared a wake-up can wait a whole scheduler slice (docs/results.md, Linear solvers).

    The factorised block is kept from step to step, like the pressure solver's AMG hierarchy: a body's own
    rows change little (its particles move rigidly), and a slightly stale factorisation of an SPD block is
    still an SPD preconditioner. It is redone when the iteration count has grown (by half, or by three) over
    the count after the last factorisation, and when the system's size changes; the checkpoint keeps the
    block's entries, so that a restarted run refactorises exactly the same block."""

    components = (2,)
    couples = True

    def __init__(self, name: str, tol: float, max_iter: int, stiff: bool = True, stiff_relative: float = 4.0,
                 scratch: Scratch | None = None):
        super().__init__(name, tol, max_iter, scratch)
        self.stiff = stiff
        self.stiff_relative = stiff_relative
        self.stiff_count = 0
        self._rows = None
        self._lu = None
        self._block = None  # (row, column, value) of the factorised block, in the block's numbering
        self._mark = np.zeros(0, np.bool_)  # the rows of the kept block (none while not stiff)
        self._ratio = np.zeros(0)
        self._position = None
        self._partial = chunk_partials()
        self._iterations_after_setup = None
        self._stale = True
        self._gathered = np.zeros(0)

    def checkpoint_state(self) -> tuple[dict, dict]:
        """The counters, whether the block is to be refactorised, and the kept block's rows and entries."""
        scalars, _ = super().checkpoint_state()
        scalars.update(iterations_after_setup=self._iterations_after_setup, stale=self._stale,
                       size=int(self._mark.shape[0]))
        arrays = {}
        if self._block is not None:
            r, c, v = self._block
            arrays = {"rows": self._rows, "block_row": r, "block_column": c, "block_value": v}
        return scalars, arrays

    def restore_checkpoint_state(self, scalars: dict, arrays: dict) -> None:
        super().restore_checkpoint_state(scalars, arrays)
        self._iterations_after_setup = scalars.get("iterations_after_setup")
        self._stale = bool(scalars.get("stale", True))
        self._mark = np.zeros(int(scalars.get("size", 0)), np.bool_)
        self._ratio = np.zeros(self._mark.shape[0])
        if arrays:
            self._rows = np.ascontiguousarray(arrays["rows"], np.int64)
            self._block = tuple(np.ascontiguousarray(arrays[k]) for k in ("block_row", "block_column", "block_value"))
            self._mark[self._rows] = True
            self._lu = self._factor_block(self._rows.shape[0])
        else:
            self._rows = self._lu = self._block = None

    def refresh_preconditioner(self) -> None:
        """Factorise the stiff block anew at the next solve (for a system that is not the last one's next step)."""
        self._stale = True

    def _factor_block(self, m: int):
        r, c, v = self._block
        return spla.splu(sp.csc_matrix((v, (r, c)), shape=(2 * m, 2 * m)))

    def _factorise(self, A: sp.csr_matrix, coupling):
        """The stiff block's rows and LU factors: kept, or redone (see the class note)."""
        n = A.shape[0]
        if self._mark.shape[0] != n:
            self._mark = np.zeros(n, np.bool_)
            self._ratio = np.zeros(n)
            self._stale = True
        if not self.stiff:
            return None, None
        if not self._stale:
            return self._rows, self._lu
        c_ptr, c_idx, cxx, cxy, cyy = coupling
        self.stiff_count = coupled_stiff_rows(A.data, A.indptr, c_ptr, cxx, cyy, self.stiff_relative, self._ratio,
                                              self._mark)
        self._stale = False
        self._iterations_after_setup = None
        if self.stiff_count == 0:
            self._rows = self._lu = self._block = None
            return None, None
        rows = np.flatnonzero(self._mark)
        if self._position is None or self._position.shape[0] != n:
            self._position = np.full(n, -1, np.int64)
        self._block = stiff_block((A.data, A.indices, A.indptr), rows, self._position, tuple(coupling), True)
        self._rows = rows
        self.setups += 1
        self._lu = self._factor_block(rows.shape[0])
        return self._rows, self._lu

    def _count_iterations(self, it: int) -> None:
        usual = self._iterations_after_setup
        if usual is None:
            self._iterations_after_setup = it
        elif it > max(1.5 * usual, usual + 3):
            self._stale = True

    def solve(self, A, rhs, x, coupling=None):
        """Both components together to ``tol``; the statistics' residual is that of both together."""
        self._check_call(rhs, x, coupling)
        (b_a, b_b), (x_a, x_b) = rhs, x
        n = A.shape[0]
        part = self._partial
        bb_a, bb_b = pair_dots(b_a, b_a, b_b, b_b, part)
        bnorm = math.sqrt(bb_a + bb_b)
        if not math.isfinite(bnorm):
            raise self._not_finite()
        if bnorm == 0.0:
            x_a[:] = 0.0
            x_b[:] = 0.0
            return self._finish(0, 0.0)
        r_a, r_b, z_a, z_b, p_a, p_b, q_a, q_b = self._scratch.rows(8, n)
        r, z, p, q, x = (r_a, r_b), (z_a, z_b), (p_a, p_b), (q_a, q_b), (x_a, x_b)
        rows, lu = self._factorise(A, coupling)
        matrix = csr_tuple(A)
        c_ptr, c_idx, cxx, cxy, cyy = coupling
        coupling = (unsigned(c_ptr), unsigned(c_idx), cxx, cxy, cyy)
        mark = self._mark
        if rows is not None and self._gathered.shape[0] < 2 * rows.shape[0]:
            self._gathered = np.empty(2 * rows.shape[0])

        def stiff_part(rz):
            """The stiff block's exact solve on its rows; returns r·z with its rows added."""
            if lu is None:
                return rz
            g = self._gathered[:2 * rows.shape[0]]
            _gather_pair(rows, r_a, r_b, g)
            return rz + _scatter_pair_dot(rows, lu.solve(g), r_a, r_b, z_a, z_b)

        coupled_matvec(matrix, coupling, x, q)
        pair_residual(b_a, b_b, q_a, q_b, r_a, r_b)
        # r, z of the warm start: the update kernel with α = 0 (p cleared so that 0·p is 0)
        p_a[:] = 0.0
        p_b[:] = 0.0
        rr, rz = _step_and_precondition(0.0, matrix, coupling, mark, p, q, x, r, z, part)
        rel = math.sqrt(rr) / bnorm
        rz = stiff_part(rz)
        it = 0
        first = True
        beta = 0.0
        while rel > self.tol and it < self.max_iter:
            pq = _direction_and_product(first, beta, matrix, coupling, z, p, q, part)
            first = False
            if not pq > 0.0:
                break
            rr, rz_new = _step_and_precondition(rz / pq, matrix, coupling, mark, p, q, x, r, z, part)
            rel = math.sqrt(rr) / bnorm
            rz_new = stiff_part(rz_new)
            beta = rz_new / rz
            rz = rz_new
            it += 1
        if not (rel <= self.tol):
            self._stale = True
        stats = self._finish(it, rel)
        self._count_iterations(it)
        return stats
