"""Conjugate gradients preconditioned by one V-cycle of smoothed-aggregation AMG (pyamg's hierarchy, applied by
``multigrid.v_cycle``): the pressure solver of the step (Eq. 24) and a choice for the implicit viscous one.

The hierarchy is kept across steps, since the matrix changes little from one step to the next and a slightly stale
preconditioner is still a symmetric positive definite one. It is rebuilt once the iterations it has cost above the
fewest since its set-up add up to about what a set-up costs (``rebuild_excess``, in iterations): a hierarchy
that ages slowly is kept long, one that ages fast is rebuilt often, and a set-up is bought only once the aged
hierarchy has cost about as much (docs/method.md, Pressure solve).
"""

from __future__ import annotations

import contextlib
import math

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numba import njit

from .base import FieldByFieldSolver, Scratch
from .kernels import csr_matvec, csr_tuple, dot
from .multigrid import VCycle, v_cycle


@njit(cache=True)
def _filtered_row_counts(data, indices, indptr, theta):
    """Each row's largest off-diagonal magnitude and the running count of the entries ``filtered_matrix`` keeps."""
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
    return rowmax, counts


@njit(cache=True)
def _fill_filtered(data, indices, indptr, theta, rowmax, counts, out_data, out_indices, out_indptr):
    n = indptr.shape[0] - 1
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
    for i in range(n + 1):
        out_indptr[i] = counts[i]


# room after the filtered matrix's arrays for the coarse levels' matrices, as a fraction of their length: the coarse
# levels hold 11 % of the finest level's entries in 3-D (ten Cate, d/Δx = 4); a hierarchy that needs more is copied.
# The room is allocated, not written, but the kernel may back it with huge pages in time (numpy asks for them on
# large arrays): hence no more than this
COARSE_ROOM = 0.25


def filtered_matrix(data, indices, indptr, theta, room=0.0):
    """Sparser copy of a symmetric matrix with non-positive off-diagonals, for building the AMG hierarchy:
    off-diagonal a_ij is kept when |a_ij| ≥ θ √(m_i m_j), m_i the largest off-diagonal magnitude of row i
    (a symmetric criterion), and a dropped entry is added to the diagonal so that row sums (zero for a
    graph Laplacian) are preserved. The diagonal becomes the first entry of each row. Returns (data, indices
    int32, indptr int32), each the start of a buffer ``room`` times longer again: allocated, not written, so
    not resident until used (``multigrid.VCycle`` writes the coarse levels there)."""
    rowmax, counts = _filtered_row_counts(data, indices, indptr, theta)
    nnz, rows = int(counts[-1]), indptr.shape[0]
    out_data = np.empty(nnz + int(room * nnz))
    out_indices = np.empty(nnz + int(room * nnz), np.int32)
    out_indptr = np.empty(rows + int(room * rows), np.int32)
    _fill_filtered(data, indices, indptr, theta, rowmax, counts, out_data, out_indices, out_indptr)
    return out_data[:nnz], out_indices[:nnz], out_indptr[:rows]


_ROWS_PER_BLOCK = 4096  # rows of the Krylov basis stacked at a time for the restart vector (0.5 MB with 15 vectors)


def lean_spectral_radius(A, tol=0.01, maxiter=15, restart=5):
    """pyamg's ``approximate_spectral_radius`` (restarted Arnoldi from a random start, the arguments pyamg's
    Jacobi prolongation smoother passes), bitwise: the restart vector, the Krylov basis times the dominant Ritz
    vector, is the same ``np.dot`` of the stacked basis, done a block of rows at a time instead of on a stacked
    copy of the whole basis (15 vectors: 120 bytes per row, the largest transient of the set-up)."""
    from pyamg.util.linalg import _approximate_eigenvalues

    if hasattr(A, "rho"):
        return A.rho
    n = A.shape[0]
    v0 = np.random.rand(A.shape[1], 1)
    for _ in range(restart + 1):
        evect, ev, H, V, breakdown = _approximate_eigenvalues(A, maxiter, False, initial_guess=v0)
        nvecs = ev.shape[0]
        k = np.abs(ev).argmax()
        error = H[nvecs, nvecs - 1] * evect[-1, k]
        ritz = evect[:, k].reshape(-1, 1)
        v0 = np.empty((n, 1), dtype=np.result_type(V[0], ritz))
        for a in range(0, n, _ROWS_PER_BLOCK):
            v0[a:a + _ROWS_PER_BLOCK] = np.dot(np.hstack([v[a:a + _ROWS_PER_BLOCK] for v in V[:-1]]), ritz)
        del V
        if np.abs(error) / np.abs(ev[k]) < tol or breakdown:
            break
    A.rho = np.abs(ev[k])
    return A.rho


@njit(cache=True)
def scaled_rows(data, indptr, row_scale, factor):
    """The data of diag(row_scale) M scaled by ``factor``, each entry rounded as pyamg's ``scale_rows`` and a
    following in-place product round it: (m_ij s_i) · factor."""
    out = np.empty(data.shape[0])
    for i in range(indptr.shape[0] - 1):
        for k in range(indptr[i], indptr[i + 1]):
            out[k] = data[k] * row_scale[i] * factor
    return out


@njit(cache=True)
def scaled_rows_matvec(data, indices, indptr, row_scale, x, out):
    """out = diag(row_scale) M x with each entry scaled on the fly, bitwise scipy's product of the scaled copy
    (each entry m_ij s_i rounded, then summed in row order from zero)."""
    for i in range(indptr.shape[0] - 1):
        s = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            s += (data[k] * row_scale[i]) * x[indices[k]]
        out[i] = s


class RowScaledOperator(spla.LinearOperator):
    """D⁻¹S as a linear operator on S's arrays (no scaled copy): what ``lean_spectral_radius`` iterates on."""

    def __init__(self, S: sp.csr_matrix, row_scale: np.ndarray):
        super().__init__(np.float64, S.shape)
        self.S, self.row_scale = S, row_scale

    def _matvec(self, x: np.ndarray) -> np.ndarray:
        out = np.empty(self.shape[0])
        scaled_rows_matvec(self.S.data, self.S.indices, self.S.indptr, self.row_scale,
                           np.ascontiguousarray(x, dtype=np.float64).ravel(), out)
        return out


def lean_jacobi_prolongation_smoother(S, T, C, B, omega=4.0 / 3.0, degree=1, filter_entries=False,
                                      weighting="diagonal"):
    """pyamg's ``jacobi_prolongation_smoother`` for a CSR float64 S with diagonal weighting and no filtering (what
    the hierarchy uses), bitwise: P = (I − ω/ρ(D⁻¹S) D⁻¹S) T, with ρ from ``lean_spectral_radius`` iterating on
    D⁻¹S without forming it, then ω/ρ D⁻¹S formed once on S's index arrays (pyamg forms a full copy of S before the
    estimate and keeps it through P's product) and released before P's subtraction. Other options go to pyamg's
    own."""
    import pyamg.aggregation.smooth as smooth
    from pyamg.util.utils import get_diagonal

    if (filter_entries or weighting != "diagonal" or not (sp.issparse(S) and S.format == "csr")
            or S.dtype != np.float64):
        return smooth.jacobi_prolongation_smoother(S, T, C, B, omega=omega, degree=degree,
                                                   filter_entries=filter_entries, weighting=weighting)
    inverse_diagonal = np.asarray(get_diagonal(S, inv=True), dtype=np.float64)
    factor = omega / lean_spectral_radius(RowScaledOperator(S, inverse_diagonal))
    D_inv_S = sp.csr_matrix((scaled_rows(S.data, S.indptr, inverse_diagonal, factor), S.indices, S.indptr),
                            shape=S.shape)
    P = T
    for k in range(degree):
        smoothing = D_inv_S @ P
        if k == degree - 1:
            del D_inv_S
        P = P - smoothing
        del smoothing
    return P


# coarse rows of R A formed at a time in the Galerkin product (a 3-D aggregate has about 25 fine rows)
_GALERKIN_ROWS_PER_BLOCK = 256


def lean_galerkin_product(R, A, P):
    """The Galerkin coarse operator R A P of a BSR R and P, bitwise pyamg's ``R @ A @ P``, formed a block of R's rows
    at a time so that R A, the largest transient of the product, is never held whole: scipy forms each row of a
    sparse product from that row of the left factor alone, in the same order, so the blocks' rows are the
    product's rows."""
    if not (sp.issparse(R) and R.format == "bsr" and sp.issparse(P) and P.format == "bsr"):
        return R @ A @ P
    block_rows = R.blocksize[0]
    n_block_rows = R.shape[0] // block_rows
    if n_block_rows <= _GALERKIN_ROWS_PER_BLOCK:
        return R @ A @ P
    pieces = []
    for first in range(0, n_block_rows, _GALERKIN_ROWS_PER_BLOCK):
        last = min(first + _GALERKIN_ROWS_PER_BLOCK, n_block_rows)
        start, stop = int(R.indptr[first]), int(R.indptr[last])
        rows = sp.bsr_array((R.data[start:stop], R.indices[start:stop], R.indptr[first:last + 1] - start),
                            shape=((last - first) * block_rows, R.shape[1]), blocksize=R.blocksize)
        pieces.append(rows @ A @ P)
        del rows
    offsets = np.cumsum([0] + [piece.indices.shape[0] for piece in pieces])
    index_dtype = np.result_type(np.int32, *(piece.indices.dtype for piece in pieces))
    if offsets[-1] >= np.iinfo(index_dtype).max:
        index_dtype = np.dtype(np.int64)
    indptr = np.concatenate([pieces[0].indptr[:1].astype(index_dtype)]
                            + [(piece.indptr[1:] + offsets[k]).astype(index_dtype) for k, piece in enumerate(pieces)])
    indices = np.concatenate([piece.indices.astype(index_dtype) for piece in pieces])
    data = np.concatenate([piece.data for piece in pieces])
    shape = (R.shape[0], P.shape[1])
    blocksize = pieces[0].blocksize
    del pieces
    return sp.bsr_array((data, indices, indptr), shape=shape, blocksize=blocksize)


_PYAMG_EXTEND_HIERARCHY = None  # pyamg's own, for the options lean_extend_hierarchy leaves to it


def lean_extend_hierarchy(levels, strength, aggregate, smooth, improve_candidates, diagonal_dominance=False,
                          keep=True):
    """pyamg's ``_extend_hierarchy`` (one more level of smoothed aggregation) for the options the hierarchy uses
    (symmetric problem, predefined or symmetric strength, standard aggregation, Jacobi prolongation smoothing, no
    kept intermediates), bitwise: the strength matrix, the aggregates and the tentative prolongator are released
    before the Galerkin product, which is ``lean_galerkin_product``. Other options go to pyamg's own."""
    import pyamg.aggregation.aggregation as aggregation
    from pyamg.multilevel import MultilevelSolver
    from pyamg.relaxation.utils import relaxation_as_linear_operator
    from pyamg.strength import symmetric_strength_of_connection

    def unpack(v):
        return (v[0], v[1]) if isinstance(v, tuple) else (v, {})

    depth = len(levels) - 1
    A, B = levels[-1].A, levels[-1].B
    strength_fn, strength_kw = unpack(strength[depth])
    aggregate_fn, aggregate_kw = unpack(aggregate[depth])
    smooth_fn, smooth_kw = unpack(smooth[depth])
    improve_fn, improve_kw = unpack(improve_candidates[depth])
    if (keep or diagonal_dominance or A.symmetry not in ("hermitian", "symmetric")
            or strength_fn not in ("predefined", "symmetric") or aggregate_fn != "standard" or smooth_fn != "jacobi"):
        return _PYAMG_EXTEND_HIERARCHY(levels, strength, aggregate, smooth, improve_candidates, diagonal_dominance,
                                       keep)
    C = symmetric_strength_of_connection(A, **strength_kw) if strength_fn == "symmetric" else strength_kw["C"].tocsr()
    AggOp, _ = aggregation.standard_aggregation(C, **aggregate_kw)
    if improve_fn is not None:
        b = np.zeros((A.shape[0], 1), dtype=A.dtype)
        B = relaxation_as_linear_operator((improve_fn, improve_kw), A, b) @ B
        levels[-1].B = B
    T, B = aggregation.fit_candidates(AggOp, B)
    del AggOp
    P = aggregation.jacobi_prolongation_smoother(A, T, C, B, **smooth_kw)
    del T, C
    symmetry = A.symmetry
    R = P.T.conjugate() if symmetry == "hermitian" else P.T
    levels[-1].P = P
    levels[-1].R = R
    levels.append(MultilevelSolver.Level())
    A = lean_galerkin_product(R, A, P)
    A.symmetry = symmetry
    levels[-1].A = A
    levels[-1].B = B


@contextlib.contextmanager
def lean_prolongation_smoothing():
    """pyamg's smoothed aggregation with ``lean_jacobi_prolongation_smoother`` in place of its own and
    ``lean_extend_hierarchy`` in place of its ``_extend_hierarchy`` (the same hierarchy, bitwise, with smaller
    transients), for the duration of the block."""
    global _PYAMG_EXTEND_HIERARCHY
    import pyamg.aggregation.aggregation as aggregation

    own_smoother, own_extend = aggregation.jacobi_prolongation_smoother, aggregation._extend_hierarchy
    _PYAMG_EXTEND_HIERARCHY = own_extend
    aggregation.jacobi_prolongation_smoother = lean_jacobi_prolongation_smoother
    aggregation._extend_hierarchy = lean_extend_hierarchy
    try:
        yield
    finally:
        aggregation.jacobi_prolongation_smoother = own_smoother
        aggregation._extend_hierarchy = own_extend


@njit(cache=True)
def amg_pcg(matrix, b, x, work, tol, bnorm, max_iter, hierarchy, cycle_work):
    """Conjugate gradients on ``matrix`` (data, indices, indptr) preconditioned by one AMG V-cycle (``hierarchy``
    and ``cycle_work`` as ``v_cycle`` takes them), in one compiled call; ``work`` is (r, z, p, q). Returns
    (iterations, relative residual ‖b − A x‖/‖b‖ recomputed at the end)."""
    data, indices, indptr = matrix
    r, z, p, q = work
    n = b.shape[0]
    csr_matvec(data, indices, indptr, x, q)
    for i in range(n):
        r[i] = b[i] - q[i]
    rel = math.sqrt(dot(r, r)) / bnorm
    it = 0
    if rel > tol:
        v_cycle(hierarchy, cycle_work, r, z)
        for i in range(n):
            p[i] = z[i]
        rz = dot(r, z)
        while rel > tol and it < max_iter:
            csr_matvec(data, indices, indptr, p, q)
            pq = dot(p, q)
            if not pq > 0.0:
                break
            alpha = rz / pq
            for i in range(n):
                x[i] += alpha * p[i]
                r[i] -= alpha * q[i]
            it += 1
            rel = math.sqrt(dot(r, r)) / bnorm
            if not rel > tol:
                break
            v_cycle(hierarchy, cycle_work, r, z)
            rz_new = dot(r, z)
            beta = rz_new / rz
            rz = rz_new
            for i in range(n):
                p[i] = z[i] + beta * p[i]
    csr_matvec(data, indices, indptr, x, q)
    for i in range(n):
        r[i] = b[i] - q[i]
    return it, math.sqrt(dot(r, r)) / bnorm


class AmgCG(FieldByFieldSolver):
    """AMG-preconditioned conjugate gradients with a kept hierarchy, warm-started, one field at a time.

    ``rebuild_excess``: the hierarchy is rebuilt for the next solve once the solves since its set-up have taken,
    summed, this many iterations more than the fewest of them (0: a fresh hierarchy for every solve)."""

    def __init__(self, name: str, tol: float, max_iter: int, singular: bool, filter_theta: float = 0.2,
                 scratch: Scratch | None = None, rebuild_excess: int = 30):
        super().__init__(name, tol, max_iter, singular, scratch)
        self.filter_theta = filter_theta
        self.rebuild_excess = rebuild_excess
        self._cycle = None  # the kept AMG hierarchy as a compiled V-cycle (multigrid.VCycle)
        self._fewest_since_setup = None  # the fewest iterations of a solve since the set-up (None: no solve yet)
        self._excess_since_setup = 0  # the solves' iterations above that fewest, summed
        self.full_matrix_fallbacks = 0

    def checkpoint_state(self) -> tuple[dict, dict]:
        """The counters of the rebuild rule and the kept AMG hierarchy as the V-cycle's flat arrays (no Python
        objects, so a checkpoint holds no pickle)."""
        scalars, _ = super().checkpoint_state()
        # the fewest count keeps the key of the count it replaced, so that earlier checkpoints resume
        scalars.update(iterations_after_setup=self._fewest_since_setup,
                       excess_iterations_since_setup=self._excess_since_setup,
                       full_matrix_fallbacks=self.full_matrix_fallbacks)
        return scalars, (self._cycle.state_arrays() if self._cycle is not None else {})

    def restore_checkpoint_state(self, scalars: dict, arrays: dict) -> None:
        super().restore_checkpoint_state(scalars, arrays)
        self._cycle = VCycle.from_state_arrays(arrays) if arrays else None
        self._fewest_since_setup = scalars["iterations_after_setup"]
        self._excess_since_setup = scalars.get("excess_iterations_since_setup", 0)
        self.full_matrix_fallbacks = scalars.get("full_matrix_fallbacks", 0)

    def sets_up_for(self, A: sp.csr_matrix) -> bool:
        return not self._has_cycle_for(A)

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
            fd, fi, fp = filtered_matrix(A.data, A.indices, A.indptr, self.filter_theta, room=COARSE_ROOM)
            F = sp.csr_matrix((fd, fi, fp), shape=A.shape)
            room = (fd, fi, fp)
        else:
            # a copy: pyamg and the V-cycle sort the hierarchy's matrices in place, and the step's matrices share
            # their index arrays with the pair cache (pairs.PairCache)
            F = A.copy()
            room = None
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
            # the prolongation smoother's spectral-radius estimate, done without pyamg's stacked copy of its
            # Krylov basis (docs/results.md, Speed and memory of the step)
            with lean_prolongation_smoothing():
                hierarchy = pyamg.smoothed_aggregation_solver(F, **kw)
            if room is not None:
                # the V-cycle's flat copy of the levels' matrices extends the finest level's arrays in place rather
                # than holding a second copy of them (multigrid.VCycle)
                hierarchy.levels[0].room = room
            return hierarchy
        finally:
            np.random.set_state(state)

    def _preconditioner(self, A: sp.csr_matrix, force: bool, filtered: bool = True) -> VCycle:
        if force or not self._has_cycle_for(A):
            self._cycle = VCycle(self.amg_hierarchy(A, filtered))
            self._fewest_since_setup = None
            self._excess_since_setup = 0
            self.setups += 1
        return self._cycle

    def _iterate(self, A, b, x, bnorm):
        """A hierarchy whose iterations above the fewest since its set-up have added up to ``rebuild_excess`` is
        rebuilt for the next solve (``_count_iterations``). A solve that fails is retried from the warm start with a
        fresh hierarchy on the filtered matrix (unless it had just been built) and then, should that fail too, on
        the full matrix: the filtered copy can lose the spectral equivalence with A (docs/results.md, Linear
        solvers). Each try but the last is capped at four times the fewest count (200 before the count is known),
        so that a bad preconditioner costs tens of iterations rather than the whole cap."""
        fewest = self._fewest_since_setup
        quick = min(self.max_iter, 200 if fewest is None else max(50, 4 * fewest))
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
            # the count of a retried solve says nothing about the fresh hierarchy: the next solve's sets the fewest
            self._fewest_since_setup = None
        else:
            self._count_iterations(its)
        return its, rel

    def _count_iterations(self, its: int) -> None:
        """The rebuild rule: with the fewest iterations f since the set-up, a solve of k iterations adds k − f to
        the excess, and the hierarchy is dropped (rebuilt at the next solve) once the excess reaches
        ``rebuild_excess``. Integers only, so that the rule is the same on any thread count and after a restart."""
        if self._fewest_since_setup is None:
            self._fewest_since_setup = its
        else:
            self._fewest_since_setup = min(self._fewest_since_setup, its)
            self._excess_since_setup += its - self._fewest_since_setup
        if self._excess_since_setup >= self.rebuild_excess:
            self._cycle = None

    def _pcg(self, A, b, x, bnorm, force_setup, max_iter, filtered=True):
        cycle = self._preconditioner(A, force_setup, filtered)
        w = self._vectors(b.shape[0])
        return amg_pcg(csr_tuple(A), b, x, (w[0], w[1], w[2], w[3]), self.tol, bnorm, max_iter, cycle.arrays(),
                       cycle.work())
