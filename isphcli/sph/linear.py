"""Solvers for the symmetric systems of the step: the pressure Poisson equation (Eq. 24) and the
implicit viscous predictor.

Both systems are assembled as symmetric CSR matrices (graph Laplacians, plus a positive diagonal for
the viscous one). The Krylov path is conjugate gradients preconditioned by smoothed-aggregation AMG
(pyamg), or by the diagonal alone for the well-conditioned viscous system; the AMG hierarchy is kept across
steps and rebuilt only when the iteration count has grown, since the matrix changes little from one step to
the next and a slightly stale preconditioner is still a symmetric positive definite one. The Jacobi path is
the paper's. Every solve reports its iterations and final relative residual; hitting the iteration cap raises
``SolverDidNotConverge``.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numba import njit, prange

from .multigrid import VCycle, v_cycle


class SolverDidNotConverge(RuntimeError):
    pass


def unsigned(index: np.ndarray) -> np.ndarray:
    """A non-negative int32 index array viewed as uint32 (no copy): numba then skips the negative-index
    test on every access, which halves the time of a CSR loop. Other types are returned as they are
    (uint64 would turn mixed arithmetic with int64 into floats)."""
    return index.view(np.uint32) if index.dtype == np.int32 else index


@njit(cache=True, parallel=True)
def csr_matvec(data, indices, indptr, x, out):
    for i in prange(indptr.shape[0] - 1):
        s = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            s += data[k] * x[indices[k]]
        out[i] = s


@njit(cache=True)
def _norm(a):
    s = 0.0
    for i in range(a.shape[0]):
        s += a[i] * a[i]
    return math.sqrt(s)


@njit(cache=True)
def _jacobi(data, indices, indptr, b, x, tmp, resid, tol, bnorm, max_iter, check_every, project_mean):
    """Jacobi iteration x ← D⁻¹ (b − (A − D) x), diagonal stored first in each row."""
    n = b.shape[0]
    it = 0
    rel = np.inf
    while it < max_iter:
        for i in range(n):
            s = b[i]
            for k in range(indptr[i] + 1, indptr[i + 1]):
                s -= data[k] * x[indices[k]]
            tmp[i] = s / data[indptr[i]]
        x[:] = tmp
        it += 1
        if it % check_every == 0 or it == max_iter:
            if project_mean:
                x -= x.mean()
            for i in range(n):
                s = 0.0
                for k in range(indptr[i], indptr[i + 1]):
                    s += data[k] * x[indices[k]]
                resid[i] = b[i] - s
            rel = _norm(resid) / bnorm
            if rel <= tol:
                break
    return it, rel


@njit(cache=True)
def filtered_matrix(data, indices, indptr, theta):
    """Sparser copy of a symmetric matrix with non-positive off-diagonals, for building the AMG hierarchy:
    off-diagonal a_ij is kept when |a_ij| ≥ θ √(m_i m_j), m_i the largest off-diagonal magnitude of row i
    (a symmetric criterion), and a dropped entry is added to the diagonal so that row sums (zero for a
    graph Laplacian) are preserved. The diagonal becomes the first entry of each row."""
    n = indptr.shape[0] - 1
    rowmax = np.zeros(n)
    for i in range(n):
        m = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            if indices[k] != i:
                m = max(m, abs(data[k]))
        rowmax[i] = m
    counts = np.zeros(n + 1, np.int64)
    for i in range(n):
        c = 1
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if j != i and abs(data[k]) >= theta * math.sqrt(rowmax[i] * rowmax[j]):
                c += 1
        counts[i + 1] = counts[i] + c
    out_data = np.empty(counts[n])
    out_indices = np.empty(counts[n], np.int32)
    for i in range(n):
        w = counts[i]
        out_indices[w] = i
        diag = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            if indices[k] == i:
                diag += data[k]
        w += 1
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if j == i:
                continue
            if abs(data[k]) >= theta * math.sqrt(rowmax[i] * rowmax[j]):
                out_data[w] = data[k]
                out_indices[w] = j
                w += 1
            else:
                diag += data[k]
        out_data[counts[i]] = diag
    return out_data, out_indices, counts.astype(np.int32)


@njit(cache=True)
def _dot(a, b):
    s = 0.0
    for i in range(a.shape[0]):
        s += a[i] * b[i]
    return s


@njit(cache=True)
def _diagonal_pcg(data, indices, indptr, b, x, r, z, p, q, tol, bnorm, max_iter):
    """Conjugate gradients preconditioned by the diagonal (stored first in each row); serial dot
    products keep the result independent of the thread count."""
    n = b.shape[0]
    csr_matvec(data, indices, indptr, x, q)
    for i in range(n):
        r[i] = b[i] - q[i]
        z[i] = r[i] / data[indptr[i]]
        p[i] = z[i]
    rz = _dot(r, z)
    rel = math.sqrt(_dot(r, r)) / bnorm
    it = 0
    while rel > tol and it < max_iter:
        csr_matvec(data, indices, indptr, p, q)
        alpha = rz / _dot(p, q)
        for i in range(n):
            x[i] += alpha * p[i]
            r[i] -= alpha * q[i]
            z[i] = r[i] / data[indptr[i]]
        rz_new = _dot(r, z)
        beta = rz_new / rz
        rz = rz_new
        for i in range(n):
            p[i] = z[i] + beta * p[i]
        it += 1
        rel = math.sqrt(_dot(r, r)) / bnorm
    return it, rel


@njit(cache=True)
def _amg_pcg(data, indices, indptr, b, x, r, z, p, q, tol, bnorm, max_iter,
             a_data, a_indices, a_indptr, a_row0, p_data, p_indices, p_indptr, p_row0,
             r_data, r_indices, r_indptr, r_row0, sizes, vec0, coarse_inverse, cx, cb, cres):
    """Conjugate gradients preconditioned by one AMG V-cycle (``multigrid.v_cycle``), in one compiled
    call; returns (iterations, relative residual ‖b − A x‖/‖b‖ recomputed at the end)."""
    n = b.shape[0]
    csr_matvec(data, indices, indptr, x, q)
    for i in range(n):
        r[i] = b[i] - q[i]
    rel = math.sqrt(_dot(r, r)) / bnorm
    it = 0
    if rel > tol:
        v_cycle(a_data, a_indices, a_indptr, a_row0, p_data, p_indices, p_indptr, p_row0,
                r_data, r_indices, r_indptr, r_row0, sizes, vec0, coarse_inverse, r, cx, cb, cres, z)
        for i in range(n):
            p[i] = z[i]
        rz = _dot(r, z)
        while rel > tol and it < max_iter:
            csr_matvec(data, indices, indptr, p, q)
            pq = _dot(p, q)
            if not pq > 0.0:
                break
            alpha = rz / pq
            for i in range(n):
                x[i] += alpha * p[i]
                r[i] -= alpha * q[i]
            it += 1
            rel = math.sqrt(_dot(r, r)) / bnorm
            if not rel > tol:
                break
            v_cycle(a_data, a_indices, a_indptr, a_row0, p_data, p_indices, p_indptr, p_row0,
                    r_data, r_indices, r_indptr, r_row0, sizes, vec0, coarse_inverse, r, cx, cb, cres, z)
            rz_new = _dot(r, z)
            beta = rz_new / rz
            rz = rz_new
            for i in range(n):
                p[i] = z[i] + beta * p[i]
    csr_matvec(data, indices, indptr, x, q)
    for i in range(n):
        r[i] = b[i] - q[i]
    return it, math.sqrt(_dot(r, r)) / bnorm


class Scratch:
    """Work vectors for solvers that run one after another and keep nothing in them between solves (the viscous
    predictor's conjugate gradients, then the pressure solve's): each ``rows(k, n)`` is a view of one buffer, sized
    by the largest request (allocated once, at the first step)."""

    def __init__(self):
        self._buffer = np.zeros((0, 0))

    def rows(self, k: int, n: int) -> np.ndarray:
        if self._buffer.shape[0] < k or self._buffer.shape[1] != n:
            self._buffer = np.empty((max(k, self._buffer.shape[0] if self._buffer.shape[1] == n else 0), n))
        return self._buffer[:k]


class SymmetricSolver:
    """Solves A x = b for a symmetric positive (semi-)definite CSR matrix, warm-started.

    ``singular=True`` marks a graph Laplacian with the constant null space (closed or periodic
    domain): the right-hand side is projected onto the range and the mean of x is set to zero.
    """

    def __init__(self, method: str, tol: float, max_iter: int, singular: bool, name: str,
                 filter_theta: float = 0.2, scratch: Scratch | None = None):
        if method not in ("cg", "diagonal_cg", "jacobi"):
            raise ValueError(f"unknown solver {method!r}; allowed: cg, diagonal_cg, jacobi")
        self.method = method
        self.tol = tol
        self.max_iter = max_iter
        self.singular = singular
        self.name = name
        self.filter_theta = filter_theta
        self._cycle = None  # the kept AMG hierarchy as a compiled V-cycle (multigrid.VCycle)
        self._iterations_after_setup = None
        self.setups = 0
        self.full_matrix_fallbacks = 0
        self.last_iterations = 0
        self.last_residual = 0.0
        self._tmp = None
        self._resid = None
        self._scratch = scratch if scratch is not None else Scratch()

    def _vectors(self, n: int) -> np.ndarray:
        """Six work vectors: the conjugate gradients' r, z, p, q, the warm start kept for a retry, the projected
        right side."""
        return self._scratch.rows(6, n)

    def checkpoint_state(self) -> tuple[dict, dict]:
        """What a restarted run needs to continue bit for bit: its counters (JSON scalars) and the kept AMG
        hierarchy as the V-cycle's flat arrays (no Python objects, so a checkpoint holds no pickle)."""
        scalars = {"iterations_after_setup": self._iterations_after_setup, "setups": self.setups,
                   "full_matrix_fallbacks": self.full_matrix_fallbacks, "last_iterations": self.last_iterations,
                   "last_residual": self.last_residual}
        return scalars, (self._cycle.state_arrays() if self._cycle is not None else {})

    def restore_checkpoint_state(self, scalars: dict, arrays: dict) -> None:
        self._cycle = VCycle.from_state_arrays(arrays) if arrays else None
        self._iterations_after_setup = scalars["iterations_after_setup"]
        self.setups = scalars["setups"]
        self.full_matrix_fallbacks = scalars.get("full_matrix_fallbacks", 0)
        self.last_iterations = scalars["last_iterations"]
        self.last_residual = scalars["last_residual"]

    def sets_up_for(self, A: sp.csr_matrix) -> bool:
        """Whether the next ``solve`` with A starts by building an AMG hierarchy (the step's memory peak)."""
        return self.method == "cg" and not self._has_cycle_for(A)

    def _has_cycle_for(self, A: sp.csr_matrix) -> bool:
        return self._cycle is not None and int(self._cycle.sizes[0]) == A.shape[0]

    def amg_hierarchy(self, A: sp.csr_matrix, filtered: bool = True):
        """The smoothed-aggregation hierarchy (pyamg) this solver builds for A: on the filtered copy of A unless
        ``filtered`` is false; the same for the same A (its random start vector is seeded)."""
        import pyamg

        if filtered and self.filter_theta > 0.0:
            # The hierarchy is built on a sparser copy of A (a quarter of its entries for the SPH
            # Laplacian at h = Δx): each V-cycle then costs a few matrix-vector products of A, and the
            # conjugate gradients on A itself keep the full accuracy.
            fd, fi, fp = filtered_matrix(A.data, A.indices, A.indptr, self.filter_theta)
            F = sp.csr_matrix((fd, fi, fp), shape=A.shape)
        else:
            # a copy: pyamg and the V-cycle sort the hierarchy's matrices in place, and the step's matrices share
            # their index arrays with the pair cache (pairs.PairCache)
            F = A.copy()
        # The finest level's strength of connection is the matrix itself (sorted, as pyamg's own measure would
        # leave it): with θ = 0 the symmetric measure keeps every entry, so the aggregates are the same, and its
        # copy of the matrix, the largest transient of the set-up, is not made (docs/method.md, Memory).
        F.sort_indices()
        kw = dict(symmetry="hermitian", max_coarse=200, keep=False,
                  strength=[("predefined", {"C": F})] + ["symmetric"] * 9,
                  presmoother=("gauss_seidel", {"sweep": "forward"}),
                  postsmoother=("gauss_seidel", {"sweep": "backward"}))
        if self.singular:
            kw["B"] = np.ones((A.shape[0], 1))
        # pyamg estimates spectral radii from a random start vector drawn from numpy's global
        # generator; a fixed seed makes the hierarchy, and so the run, reproducible
        state = np.random.get_state()
        np.random.seed(20150515)
        try:
            return pyamg.smoothed_aggregation_solver(F, **kw)
        finally:
            np.random.set_state(state)

    def _preconditioner(self, A: sp.csr_matrix, force: bool, filtered: bool = True):
        if force or not self._has_cycle_for(A):
            self._cycle = VCycle(self.amg_hierarchy(A, filtered))
            self._iterations_after_setup = None
            self.setups += 1
        return self._cycle

    def solve(self, A: sp.csr_matrix, b: np.ndarray, x: np.ndarray) -> tuple[int, float]:
        """Overwrites x (the warm start) with the solution; returns (iterations, relative residual)."""
        if self.singular:
            b = np.subtract(b, b.mean(), out=self._vectors(b.shape[0])[5])
        bnorm = float(np.linalg.norm(b))
        if bnorm == 0.0 or not math.isfinite(bnorm):
            if not math.isfinite(bnorm):
                raise SolverDidNotConverge(f"{self.name} solve: right-hand side is not finite")
            x[:] = 0.0
            self.last_iterations, self.last_residual = 0, 0.0
            return 0, 0.0
        if self.method == "jacobi":
            its, rel = self._solve_jacobi(A, b, x, bnorm)
        elif self.method == "diagonal_cg":
            its, rel = self._solve_diagonal_cg(A, b, x, bnorm)
        else:
            its, rel = self._solve_cg(A, b, x, bnorm)
        if self.singular:
            x -= x.mean()
        self.last_iterations, self.last_residual = its, rel
        if not (rel <= self.tol):
            raise SolverDidNotConverge(
                f"{self.name} solve did not converge: relative residual {rel:.3e} > {self.tol:.1e} "
                f"after {its} iterations (cap {self.max_iter})"
            )
        return its, rel

    def solve_pair(self, A: sp.csr_matrix, b_a: np.ndarray, b_b: np.ndarray, x_a: np.ndarray,
                   x_b: np.ndarray) -> tuple[int, float]:
        """Two right-hand sides of one matrix, one after the other; returns (iterations of both together,
        worse relative residual)."""
        its_a, rel_a = self.solve(A, b_a, x_a)
        its_b, rel_b = self.solve(A, b_b, x_b)
        return its_a + its_b, max(rel_a, rel_b)

    def _solve_jacobi(self, A, b, x, bnorm):
        n = b.shape[0]
        if self._tmp is None or self._tmp.shape[0] != n:
            self._tmp = np.empty(n)
            self._resid = np.empty(n)
        return _jacobi(A.data, unsigned(A.indices), unsigned(A.indptr), b, x, self._tmp, self._resid, self.tol, bnorm,
                       self.max_iter, 10, self.singular)

    def _solve_diagonal_cg(self, A, b, x, bnorm):
        w = self._vectors(b.shape[0])
        return _diagonal_pcg(A.data, unsigned(A.indices), unsigned(A.indptr), b, x, w[0], w[1], w[2], w[3], self.tol,
                             bnorm, self.max_iter)

    def _solve_cg(self, A, b, x, bnorm):
        """AMG-preconditioned CG with a kept hierarchy. A hierarchy that has gone stale (iterations up by
        half) is rebuilt for the next step. A solve that fails is retried from the warm start with a fresh
        hierarchy on the filtered matrix (unless it had just been built) and then, should that fail too,
        on the full matrix: the
        filtered copy can lose the spectral equivalence with A (measured on the SDD at D/Δx = 36, where
        its hierarchy left CG at a relative residual of 1e-3 after 300 iterations and the full matrix's
        converged in 21). Each try but the last is capped at four times the usual count (200 before the
        count is known), so that a bad preconditioner costs tens of iterations rather than the whole cap."""
        usual = self._iterations_after_setup
        quick = min(self.max_iter, 200 if usual is None else max(50, 4 * usual))
        start = self._vectors(x.shape[0])[4]
        start[:] = x
        fresh = not self._has_cycle_for(A)
        its, rel = self._pcg(A, b, x, bnorm, force_setup=False, max_iter=quick)
        if rel > self.tol:
            # a failed try may have diverged: each retry starts again from the warm start
            if not fresh:
                x[:] = start
                its2, rel = self._pcg(A, b, x, bnorm, force_setup=True, max_iter=quick)
                its += its2
            if rel > self.tol:
                x[:] = start
                its3, rel = self._pcg(A, b, x, bnorm, force_setup=True, filtered=False, max_iter=self.max_iter)
                its += its3
                self.full_matrix_fallbacks += 1
            self._iterations_after_setup = None
        elif usual is None:
            self._iterations_after_setup = its
        elif its > max(1.5 * usual, usual + 4):
            # the kept hierarchy has gone stale: rebuild it for the next steps
            self._cycle = None
        return its, rel

    def _pcg(self, A, b, x, bnorm, force_setup, max_iter, filtered=True):
        cycle = self._preconditioner(A, force_setup, filtered)
        w = self._vectors(b.shape[0])
        return _amg_pcg(A.data, unsigned(A.indices), unsigned(A.indptr), b, x, w[0], w[1], w[2], w[3], self.tol, bnorm,
                        max_iter, *cycle.kernel_arguments())


@njit(cache=True, inline="always")
def _pair_row(i, data, indices, indptr, xa, xb):
    """Row i of one matrix applied to two vectors, in one pass over the row's entries."""
    sa = 0.0
    sb = 0.0
    for k in range(indptr[i], indptr[i + 1]):
        a = data[k]
        j = indices[k]
        sa += a * xa[j]
        sb += a * xb[j]
    return sa, sb


@njit(cache=True, parallel=True)
def csr_matvec_pair(data, indices, indptr, xa, xb, out_a, out_b):
    """Two products with one matrix in one pass over its entries (the pass is bound by memory traffic)."""
    for i in prange(indptr.shape[0] - 1):
        out_a[i], out_b[i] = _pair_row(i, data, indices, indptr, xa, xb)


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
def _mark_above_typical(ratio, log_sum, counted, relative, mark):
    threshold = 1.0
    if counted > 0:
        threshold = max(1.0, relative * math.exp(log_sum / counted))
    count = 0
    for i in range(ratio.shape[0]):
        mark[i] = ratio[i] > threshold
        if mark[i]:
            count += 1
    return count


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
        off = 0.0
        for k in range(indptr[i] + 1, indptr[i + 1]):
            off += abs(data[k])
        lg, c = _store_row_ratio(i, off, data[indptr[i]] - off, ratio)
        log_sum += lg
        counted += c
    return _mark_above_typical(ratio, log_sum, counted, relative, mark)


@njit(cache=True)
def stiff_block(data, indices, indptr, rows, position, c_ptr, c_idx, cxx, cxy, cyy, coupled):
    """The submatrix of the marked ``rows`` as COO triplets, in the block's own numbering: the scalar matrix
    A_RR, or with ``coupled`` the 2m × 2m block [[A + C_xx, C_xy], [C_xy, A + C_yy]]_RR of both velocity
    components. Sized by the block, not by the whole system: ``position`` (−1 everywhere on entry and on
    return) maps a row to its place in the block."""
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


REDUCTION_CHUNKS = 64  # fixed, so that a parallel sum is the same whatever the thread count


@njit(cache=True, inline="always")
def _chunk(c, n):
    size = (n + REDUCTION_CHUNKS - 1) // REDUCTION_CHUNKS
    return min(c * size, n), min((c + 1) * size, n)


@njit(cache=True, parallel=True)
def _pair_dots(a1, b1, a2, b2, partial):
    """(a1·b1, a2·b2), summed in fixed chunks and then in chunk order."""
    n = a1.shape[0]
    for c in prange(REDUCTION_CHUNKS):
        lo, hi = _chunk(c, n)
        s1 = 0.0
        s2 = 0.0
        for i in range(lo, hi):
            s1 += a1[i] * b1[i]
            s2 += a2[i] * b2[i]
        partial[c, 0] = s1
        partial[c, 1] = s2
    t1 = 0.0
    t2 = 0.0
    for c in range(REDUCTION_CHUNKS):
        t1 += partial[c, 0]
        t2 += partial[c, 1]
    return t1, t2


@njit(cache=True, parallel=True)
def _pair_residual(b_a, b_b, q_a, q_b, r_a, r_b):
    for i in prange(b_a.shape[0]):
        r_a[i] = b_a[i] - q_a[i]
        r_b[i] = b_b[i] - q_b[i]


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


class StiffBlockPairCG:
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

    def __init__(self, tol: float, max_iter: int, name: str, stiff_relative: float = 4.0,
                 scratch: Scratch | None = None):
        self.tol = tol
        self.max_iter = max_iter
        self.name = name
        self.stiff_relative = stiff_relative
        self.method = "stiff_block_cg"
        self.setups = 0
        self.stiff_count = 0
        self.last_iterations = 0
        self.last_residual = 0.0
        self._scratch = scratch if scratch is not None else Scratch()
        self._mark = None
        self._ratio = None
        self._position = None
        self._partial = np.zeros((REDUCTION_CHUNKS, 2))

    def checkpoint_state(self) -> tuple[dict, dict]:
        """The counters only: the factorisation is redone at every solve."""
        return {"setups": self.setups, "last_iterations": self.last_iterations,
                "last_residual": self.last_residual}, {}

    def restore_checkpoint_state(self, scalars: dict, arrays: dict) -> None:
        self.setups = scalars["setups"]
        self.last_iterations = scalars["last_iterations"]
        self.last_residual = scalars["last_residual"]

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
        r, c, v = stiff_block(A.data, A.indices, A.indptr, rows, self._position, np.zeros(1, A.indptr.dtype),
                              np.zeros(0, A.indices.dtype), empty, empty, empty, False)
        self.setups += 1
        return rows, spla.splu(sp.csc_matrix((v, (r, c)), shape=(rows.shape[0],) * 2))

    def solve_pair(self, A: sp.csr_matrix, b_a: np.ndarray, b_b: np.ndarray, x_a: np.ndarray, x_b: np.ndarray):
        """Overwrites x_a, x_b (warm starts) with the solutions; returns (iterations, worse relative residual)."""
        n = A.shape[0]
        norms = (float(np.linalg.norm(b_a)), float(np.linalg.norm(b_b)))
        if not all(math.isfinite(v) for v in norms):
            raise SolverDidNotConverge(f"{self.name} solve: right-hand side is not finite")
        r_a, r_b, z_a, z_b, p_a, p_b, q_a, q_b = self._scratch.rows(8, n)
        rows, lu = self._factorise(A)
        data, indices, indptr = A.data, unsigned(A.indices), unsigned(A.indptr)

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
        _pair_residual(b_a, b_b, q_a, q_b, r_a, r_b)
        part = self._partial
        ra, rb = _pair_dots(r_a, r_a, r_b, r_b, part)
        rel_a, rel_b = math.sqrt(ra) / bn_a, math.sqrt(rb) / bn_b
        precondition()
        p_a[:] = z_a
        p_b[:] = z_b
        rz_a, rz_b = _pair_dots(r_a, z_a, r_b, z_b, part)
        it = 0
        while (rel_a > self.tol or rel_b > self.tol) and it < self.max_iter:
            csr_matvec_pair(data, indices, indptr, p_a, p_b, q_a, q_b)
            pq_a, pq_b = _pair_dots(p_a, q_a, p_b, q_b, part)
            # a component already converged is frozen (alpha = 0) rather than iterated on round-off
            alpha_a = rz_a / pq_a if rel_a > self.tol and pq_a > 0.0 else 0.0
            alpha_b = rz_b / pq_b if rel_b > self.tol and pq_b > 0.0 else 0.0
            _pair_update(alpha_a, alpha_b, p_a, p_b, q_a, q_b, x_a, x_b, r_a, r_b)
            ra, rb = _pair_dots(r_a, r_a, r_b, r_b, part)
            rel_a, rel_b = math.sqrt(ra) / bn_a, math.sqrt(rb) / bn_b
            precondition()
            new_a, new_b = _pair_dots(r_a, z_a, r_b, z_b, part)
            beta_a = new_a / rz_a if alpha_a != 0.0 and rz_a > 0.0 else 0.0
            beta_b = new_b / rz_b if alpha_b != 0.0 and rz_b > 0.0 else 0.0
            rz_a, rz_b = new_a, new_b
            _pair_direction(beta_a, beta_b, z_a, z_b, p_a, p_b)
            it += 1
        rel = max(rel_a, rel_b)
        self.last_iterations, self.last_residual = it, rel
        if not (rel <= self.tol):
            raise SolverDidNotConverge(
                f"{self.name} solve did not converge: relative residual {rel:.3e} > {self.tol:.1e} "
                f"after {it} iterations (cap {self.max_iter})"
            )
        return it, rel


@njit(cache=True, inline="always")
def _coupled_row(i, data, indices, indptr, c_ptr, c_idx, cxx, cxy, cyy, xa, xb):
    """Row i of (A ⊗ I + C)(x_a, x_b)."""
    sa, sb = _pair_row(i, data, indices, indptr, xa, xb)
    for k in range(c_ptr[i], c_ptr[i + 1]):
        j = c_idx[k]
        sa += cxx[k] * xa[j] + cxy[k] * xb[j]
        sb += cxy[k] * xa[j] + cyy[k] * xb[j]
    return sa, sb


@njit(cache=True, parallel=True)
def coupled_matvec(data, indices, indptr, c_ptr, c_idx, cxx, cxy, cyy, xa, xb, out_a, out_b):
    """(A ⊗ I + C) applied to (x_a, x_b): the scalar matrix on each component plus the 2×2-block
    coupling C (rows without coupling entries cost one test)."""
    for i in prange(indptr.shape[0] - 1):
        out_a[i], out_b[i] = _coupled_row(i, data, indices, indptr, c_ptr, c_idx, cxx, cxy, cyy, xa, xb)


@njit(cache=True)
def coupled_stiff_rows(data, indptr, c_ptr, cxx, cyy, relative, ratio, mark):
    """``stiff_rows`` for the coupled system: a row's coupling counts with the mean magnitude of its xx and
    yy entries beside the scalar matrix's off-diagonal ones."""
    log_sum = 0.0
    counted = 0
    for i in range(indptr.shape[0] - 1):
        off = 0.0
        for k in range(indptr[i] + 1, indptr[i + 1]):
            off += abs(data[k])
        excess = data[indptr[i]] - off
        for k in range(c_ptr[i] + 1, c_ptr[i + 1]):
            off += 0.5 * (abs(cxx[k]) + abs(cyy[k]))
        lg, c = _store_row_ratio(i, off, excess, ratio)
        log_sum += lg
        counted += c
    return _mark_above_typical(ratio, log_sum, counted, relative, mark)


@njit(cache=True, parallel=True)
def _coupled_direction_product(first, beta, data, indices, indptr, c_ptr, c_idx, cxx, cxy, cyy, z_a, z_b, p_a, p_b,
                               q_a, q_b, partial):
    """The new search direction p ← z + βp and its product q ← (A ⊗ I + C) z + βq (= the product of the new p,
    without a second pass), and p·q, in one parallel region; ``first``: p ← z, q ← the product of z. Summed in
    fixed chunks (the result does not depend on the thread count)."""
    n = indptr.shape[0] - 1
    for c in prange(REDUCTION_CHUNKS):
        lo, hi = _chunk(c, n)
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
    t = 0.0
    for c in range(REDUCTION_CHUNKS):
        t += partial[c, 0]
    return t


@njit(cache=True, inline="always")
def _block_diagonal_solve(data, indptr, c_ptr, cxx, cxy, cyy, i, ra, rb):
    d = data[indptr[i]]
    if c_ptr[i + 1] > c_ptr[i]:
        k = c_ptr[i]
        pxx = d + cxx[k]
        pxy = cxy[k]
        pyy = d + cyy[k]
        det = pxx * pyy - pxy * pxy
        return (pyy * ra - pxy * rb) / det, (pxx * rb - pxy * ra) / det
    return ra / d, rb / d


@njit(cache=True, parallel=True)
def _coupled_step_and_precondition(alpha, data, indptr, c_ptr, cxx, cxy, cyy, stiff, p_a, p_b, q_a, q_b, x_a, x_b,
                                   r_a, r_b, z_a, z_b, partial):
    """x ← x + αp, r ← r − αq, z ← the 2×2 block-diagonal preconditioner applied to r, in one parallel region;
    returns r·r and r·z over the rows outside the stiff block (whose z the caller sets), in fixed chunks."""
    n = indptr.shape[0] - 1
    for c in prange(REDUCTION_CHUNKS):
        lo, hi = _chunk(c, n)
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
    t_rr = 0.0
    t_rz = 0.0
    for c in range(REDUCTION_CHUNKS):
        t_rr += partial[c, 0]
        t_rz += partial[c, 1]
    return t_rr, t_rz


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


class CoupledStiffBlockCG(StiffBlockPairCG):
    """Conjugate gradients on the coupled system of the stress-form implicit viscous predictor: the scalar
    matrix A (the base viscosity, one per velocity component) plus the 2×2-block coupling C of the excess
    viscosity (``assembly.CouplingMatrix``). Both are symmetric, so the system is symmetric positive
    definite. Preconditioner as ``StiffBlockPairCG``: the stiff rows (a body and its band) form one block of
    both components, factorised exactly (sparse LU), every other row is scaled by its own 2×2 diagonal block
    (with ``stiff=False`` only the latter). Converged when the residual of both components together is below
    ``tol`` relative to the right side; dot products are summed in fixed chunks, so the result does not
    depend on the thread count.

    Each iteration is two parallel regions (``_coupled_direction_product``, ``_coupled_step_and_precondition``)
    and the stiff block's triangular solves between them: a parallel region costs a thread wake-up, and on a
    machine whose cores are shared a wake-up can wait a whole scheduler slice (measured: seven regions per
    iteration made two threads 5.7× slower than one on the 2-core machine beside another run).

    The factorised block is kept from step to step, like the pressure solver's AMG hierarchy: a body's own
    rows change little (its particles move rigidly), and a slightly stale factorisation of an SPD block is
    still an SPD preconditioner. It is redone when the iteration count has grown (by half, or by three) over
    the count after the last factorisation, and when the system's size changes; the checkpoint keeps the
    block's entries, so that a restarted run refactorises exactly the same block."""

    def __init__(self, tol: float, max_iter: int, name: str, stiff: bool = True, stiff_relative: float = 4.0,
                 scratch: Scratch | None = None):
        super().__init__(tol, max_iter, name, stiff_relative, scratch)
        self.stiff = stiff
        self.method = "coupled_stiff_block_cg" if stiff else "coupled_block_diagonal_cg"
        self._rows = None
        self._lu = None
        self._block = None  # (row, column, value) of the factorised block, in the block's numbering
        self._mark = np.zeros(0, np.bool_)  # the rows of the kept block (none while not stiff)
        self._iterations_after_setup = None
        self._stale = True
        self._gathered = np.zeros(0)

    def checkpoint_state(self) -> tuple[dict, dict]:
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
        self._block = stiff_block(A.data, A.indices, A.indptr, rows, self._position, c_ptr, c_idx, cxx, cxy, cyy, True)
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

    def solve_pair(self, A: sp.csr_matrix, coupling, b_a: np.ndarray, b_b: np.ndarray, x_a: np.ndarray,
                   x_b: np.ndarray):
        """Overwrites x_a, x_b (warm starts) with the solution; returns (iterations, relative residual).
        ``coupling`` is (indptr, indices, xx, xy, yy) of the coupling blocks."""
        n = A.shape[0]
        part = self._partial
        bb_a, bb_b = _pair_dots(b_a, b_a, b_b, b_b, part)
        bnorm = math.sqrt(bb_a + bb_b)
        if not math.isfinite(bnorm):
            raise SolverDidNotConverge(f"{self.name} solve: right-hand side is not finite")
        if bnorm == 0.0:
            x_a[:] = 0.0
            x_b[:] = 0.0
            self.last_iterations, self.last_residual = 0, 0.0
            return 0, 0.0
        r_a, r_b, z_a, z_b, p_a, p_b, q_a, q_b = self._scratch.rows(8, n)
        rows, lu = self._factorise(A, coupling)
        data, indices, indptr = A.data, unsigned(A.indices), unsigned(A.indptr)
        c_ptr, c_idx, cxx, cxy, cyy = coupling
        c_ptr, c_idx = unsigned(c_ptr), unsigned(c_idx)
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

        coupled_matvec(data, indices, indptr, c_ptr, c_idx, cxx, cxy, cyy, x_a, x_b, q_a, q_b)
        _pair_residual(b_a, b_b, q_a, q_b, r_a, r_b)
        # r, z of the warm start: the update kernel with α = 0 (p cleared so that 0·p is 0)
        p_a[:] = 0.0
        p_b[:] = 0.0
        rr, rz = _coupled_step_and_precondition(0.0, data, indptr, c_ptr, cxx, cxy, cyy, mark, p_a, p_b, q_a, q_b,
                                                x_a, x_b, r_a, r_b, z_a, z_b, part)
        rel = math.sqrt(rr) / bnorm
        rz = stiff_part(rz)
        it = 0
        first = True
        beta = 0.0
        while rel > self.tol and it < self.max_iter:
            pq = _coupled_direction_product(first, beta, data, indices, indptr, c_ptr, c_idx, cxx, cxy, cyy, z_a, z_b,
                                            p_a, p_b, q_a, q_b, part)
            first = False
            if not pq > 0.0:
                break
            rr, rz_new = _coupled_step_and_precondition(rz / pq, data, indptr, c_ptr, cxx, cxy, cyy, mark, p_a, p_b,
                                                        q_a, q_b, x_a, x_b, r_a, r_b, z_a, z_b, part)
            rel = math.sqrt(rr) / bnorm
            rz_new = stiff_part(rz_new)
            beta = rz_new / rz
            rz = rz_new
            it += 1
        self.last_iterations, self.last_residual = it, rel
        if not (rel <= self.tol):
            self._stale = True
            raise SolverDidNotConverge(
                f"{self.name} solve did not converge: relative residual {rel:.3e} > {self.tol:.1e} "
                f"after {it} iterations (cap {self.max_iter})"
            )
        self._count_iterations(it)
        return it, rel
