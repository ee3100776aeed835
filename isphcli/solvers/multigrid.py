"""The V-cycle of a smoothed-aggregation AMG hierarchy as one compiled kernel.

pyamg builds the hierarchy (aggregation, smoothed prolongators, Galerkin coarse operators); applying it
as a preconditioner through pyamg costs a Python call per level and smoother, two extra residual
norms per cycle and BSR kernels on the coarse levels. ``VCycle`` copies the hierarchy into flat CSR
arrays once and runs the same cycle as ``MultilevelSolver.aspreconditioner(cycle="V")`` with forward
Gauss–Seidel before and backward Gauss–Seidel after the coarse correction, and the pseudo-inverse on the
coarsest level: one V-cycle from a zero start. Forward-then-backward Gauss–Seidel keeps the cycle a
symmetric positive (semi-)definite operator, as conjugate gradients need. The whole cycle is serial: the
smoothers are sequential by nature, and the residuals and transfers are too short for a parallel region
to pay (docs/results.md, Linear solvers), so the result does not depend on the thread count.

The kernel takes the flat hierarchy as one tuple, ``VCycle.arrays()``: the level matrices A, the prolongators P
and the restrictions R, each as (data, indices, indptr, row0), then the level sizes, each level's start in the
vectors of all levels, and the coarsest level's pseudo-inverse; and its work vectors as ``VCycle.work()``.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numba import njit


# Index arrays are unsigned (uint32) and global: column indices point into the vector of all levels
# together and row pointers into the data of all levels together. An unsigned index spares numba the
# negative-index (wrap-around) test on every entry, which would make these loops twice as slow as scipy's.


@njit(cache=True)
def _gauss_seidel(data, indices, indptr, row0, v, n, x, b, forward):
    for step in range(n):
        i = step if forward else n - 1 - step
        g = v + i
        diag = 0.0
        s = b[g]
        for k in range(indptr[row0 + i], indptr[row0 + i + 1]):
            j = indices[k]
            if j == g:
                diag += data[k]
            else:
                s -= data[k] * x[j]
        if diag != 0.0:
            x[g] = s / diag


@njit(cache=True)
def _residual(data, indices, indptr, row0, v, n, x, b, out):
    for i in range(n):
        s = b[v + i]
        for k in range(indptr[row0 + i], indptr[row0 + i + 1]):
            s -= data[k] * x[indices[k]]
        out[v + i] = s


@njit(cache=True)
def _transfer(data, indices, indptr, row0, dst0, n_rows, src, dst, accumulate):
    """dst[dst0:dst0+n_rows] (+)= M src, M one block of the flat arrays (its columns global in src)."""
    for i in range(n_rows):
        s = 0.0
        for k in range(indptr[row0 + i], indptr[row0 + i + 1]):
            s += data[k] * src[indices[k]]
        if accumulate:
            dst[dst0 + i] += s
        else:
            dst[dst0 + i] = s


@njit(cache=True)
def v_cycle(hierarchy, work, rhs, out):
    """out = one V-cycle applied to rhs (zero start); ``hierarchy`` is ``VCycle.arrays()``, ``work`` its
    ``VCycle.work()`` (x, b, res: vectors of all levels together)."""
    a_data, a_indices, a_indptr, a_row0 = hierarchy[0]
    p_data, p_indices, p_indptr, p_row0 = hierarchy[1]
    r_data, r_indices, r_indptr, r_row0 = hierarchy[2]
    sizes = hierarchy[3]
    vec0 = hierarchy[4]
    coarse_inverse = hierarchy[5]
    x, b, res = work
    levels = sizes.shape[0]
    n0 = sizes[0]
    for i in range(n0):
        b[i] = rhs[i]
    for lvl in range(levels - 1):
        n = sizes[lvl]
        v = vec0[lvl]
        for i in range(n):
            x[v + i] = 0.0
        _gauss_seidel(a_data, a_indices, a_indptr, a_row0[lvl], v, n, x, b, True)
        _residual(a_data, a_indices, a_indptr, a_row0[lvl], v, n, x, b, res)
        _transfer(r_data, r_indices, r_indptr, r_row0[lvl], vec0[lvl + 1], sizes[lvl + 1], res, b, False)
    last = levels - 1
    nc = sizes[last]
    vc = vec0[last]
    for i in range(nc):
        s = 0.0
        for j in range(nc):
            s += coarse_inverse[i, j] * b[vc + j]
        x[vc + i] = s
    for lvl in range(levels - 2, -1, -1):
        n = sizes[lvl]
        v = vec0[lvl]
        _transfer(p_data, p_indices, p_indptr, p_row0[lvl], v, n, x, x, True)
        _gauss_seidel(a_data, a_indices, a_indptr, a_row0[lvl], v, n, x, b, False)
    for i in range(n0):
        out[i] = x[i]


def _extension(prefix: np.ndarray, room: np.ndarray | None, size: int, dtype) -> np.ndarray | None:
    """The first ``size`` elements of ``room`` as ``dtype`` when ``prefix`` is the start of ``room`` (the same memory)
    and ``room`` holds that many, else None."""
    if room is None:
        return None
    owner = room
    while isinstance(owner.base, np.ndarray):
        owner = owner.base
    if (owner.ndim != 1 or not owner.flags.c_contiguous or owner.dtype.itemsize != np.dtype(dtype).itemsize
            or owner.size < size or prefix.__array_interface__["data"][0] != owner.__array_interface__["data"][0]
            or not prefix.flags.c_contiguous):
        return None
    return owner.view(dtype)[:size]


def _flatten(levels, name, column_offsets, room=None):
    """The CSR matrices ``level.<name>`` of the levels concatenated with global indices (uint32): data, indices
    (+ the block's column offset), indptr (+ the block's start in data), and each block's start in indptr. Each
    level's matrix (and its smoothers, which hold it) is released from the hierarchy once copied, so that the copy
    holds at most one level twice: the hierarchy is consumed. ``room``: (data, indices, indptr) buffers whose starts
    are the first level's arrays (``amg_cg.filtered_matrix``); the first level is then left where it is and the
    others written after it, so that no level is held twice."""
    rows = sum(getattr(lvl, name).shape[0] + 1 for lvl in levels)
    nnz = sum(getattr(lvl, name).nnz for lvl in levels)
    if max(nnz, rows) >= 2 ** 32:
        raise ValueError("hierarchy too large for 32-bit indices")
    if not levels:
        return np.zeros(1), np.zeros(1, np.uint32), np.zeros(1, np.uint32), np.zeros(1, np.int64)
    in_place = None
    if room is not None and int(column_offsets[0]) == 0:
        first = sp.csr_matrix(getattr(levels[0], name))
        first.sort_indices()
        in_place = (_extension(first.data, room[0], nnz, np.float64),
                    _extension(first.indices, room[1], nnz, np.uint32),
                    _extension(first.indptr, room[2], rows, np.uint32))
        if any(a is None for a in in_place) or first.indices.dtype != np.int32 or first.indptr.dtype != np.int32:
            in_place = None
        del first
    if in_place is not None:
        data, indices, indptr = in_place
    else:
        data = np.empty(nnz)
        indices = np.empty(nnz, np.uint32)
        indptr = np.empty(rows, np.uint32)
    row0 = np.zeros(len(levels), np.int64)
    r = z = 0
    for k, lvl in enumerate(levels):
        m = sp.csr_matrix(getattr(lvl, name))
        setattr(lvl, name, None)
        for smoother in ("presmoother", "postsmoother"):
            if name == "A" and hasattr(lvl, smoother):
                delattr(lvl, smoother)
        m.sort_indices()
        if int(m.indices.max(initial=0)) + int(column_offsets[k]) >= 2 ** 32:
            raise ValueError("hierarchy too large for 32-bit indices")
        row0[k] = r
        if not (k == 0 and in_place is not None):  # the first level's arrays are already the flat arrays' start
            data[z:z + m.nnz] = m.data
            indices[z:z + m.nnz] = m.indices
            indices[z:z + m.nnz] += np.uint32(column_offsets[k])
            indptr[r:r + m.shape[0] + 1] = m.indptr
            indptr[r:r + m.shape[0] + 1] += np.uint32(z)
        r += m.shape[0] + 1
        z += m.nnz
        del m
    return data, indices, indptr, row0


class VCycle:
    """``apply(r, out)``: the V-cycle of a pyamg hierarchy (Gauss–Seidel forward/backward smoothing and a
    pseudo-inverse coarse solve, as built by ``amg_cg.AmgCG``), allocation-free after construction. It consumes
    the hierarchy: each level's matrices are released as they are copied."""

    def __init__(self, hierarchy):
        from scipy.linalg import pinv

        levels = hierarchy.levels
        self.sizes = np.array([lvl.A.shape[0] for lvl in levels], np.int64)
        self.vec0 = np.concatenate(([0], np.cumsum(self.sizes)[:-1])).astype(np.int64)
        self.coarse_inverse = np.ascontiguousarray(pinv(levels[-1].A.toarray()), dtype=np.float64)
        fine = levels[:-1]
        self._r = _flatten(fine, "R", self.vec0[:len(fine)])
        self._p = _flatten(fine, "P", self.vec0[1:len(fine) + 1])
        self._a = _flatten(fine, "A", self.vec0[:len(fine)], getattr(levels[0], "room", None))
        total = int(self.sizes.sum())
        self._x = np.zeros(total)
        self._b = np.zeros(total)
        self._res = np.zeros(total)

    _STATE = ("sizes", "vec0", "coarse_inverse")

    def state_arrays(self) -> dict[str, np.ndarray]:
        """The flat hierarchy as plain arrays (no Python objects): what a checkpoint stores."""
        out = {name: getattr(self, name) for name in self._STATE}
        for tag, parts in (("a", self._a), ("p", self._p), ("r", self._r)):
            for k, arr in enumerate(parts):
                out[f"{tag}{k}"] = arr
        return out

    @classmethod
    def from_state_arrays(cls, arrays: dict[str, np.ndarray]) -> "VCycle":
        """The V-cycle whose ``state_arrays`` these are (bitwise the same cycle)."""
        cycle = cls.__new__(cls)
        for name in cls._STATE:
            setattr(cycle, name, np.ascontiguousarray(arrays[name]))
        for tag in ("a", "p", "r"):
            setattr(cycle, f"_{tag}", tuple(np.ascontiguousarray(arrays[f"{tag}{k}"]) for k in range(4)))
        total = int(cycle.sizes.sum())
        cycle._x = np.zeros(total)
        cycle._b = np.zeros(total)
        cycle._res = np.zeros(total)
        return cycle

    def arrays(self) -> tuple:
        """The flat hierarchy, ``v_cycle``'s first argument (for compiled callers such as ``amg_cg``'s conjugate
        gradients)."""
        return self._a, self._p, self._r, self.sizes, self.vec0, self.coarse_inverse

    def work(self) -> tuple:
        """The cycle's work vectors, ``v_cycle``'s second argument."""
        return self._x, self._b, self._res

    def apply(self, rhs: np.ndarray, out: np.ndarray) -> np.ndarray:
        v_cycle(self.arrays(), self.work(), rhs, out)
        return out
