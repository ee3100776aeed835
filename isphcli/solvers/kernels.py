"""Compiled kernels that every solver of the package shares: CSR products with one and with two vectors, the
serial dot product and norm, and the chunked parallel reduction.

A matrix travels to a kernel as the tuple ``(data, indices, indptr)`` of a CSR matrix whose diagonal is the first
entry of each row (the step's matrices are assembled so), with its index arrays ``unsigned``.

Parallel sums are cut into ``REDUCTION_CHUNKS`` fixed chunks, each summed in row order by one thread, and the
chunks' partial sums are then added in chunk order: the result is the same whatever the thread count. The serial
``dot`` is kept for the one-field solvers, whose iterations are defined by its order of summation.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

REDUCTION_CHUNKS = 64  # fixed, so that a parallel sum is the same whatever the thread count


def unsigned(index: np.ndarray) -> np.ndarray:
    """A non-negative int32 index array viewed as uint32 (no copy): numba then skips the negative-index
    test on every access, which halves the time of a CSR loop. Other types are returned as they are
    (uint64 would turn mixed arithmetic with int64 into floats)."""
    return index.view(np.uint32) if index.dtype == np.int32 else index


def csr_tuple(A) -> tuple:
    """The ``(data, indices, indptr)`` of a scipy CSR matrix as the kernels take it."""
    return A.data, unsigned(A.indices), unsigned(A.indptr)


@njit(cache=True, parallel=True)
def csr_matvec(data, indices, indptr, x, out):
    for i in prange(indptr.shape[0] - 1):
        s = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            s += data[k] * x[indices[k]]
        out[i] = s


@njit(cache=True, inline="always")
def pair_row(i, data, indices, indptr, xa, xb):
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
        out_a[i], out_b[i] = pair_row(i, data, indices, indptr, xa, xb)


@njit(cache=True)
def dot(a, b):
    """a·b summed serially in row order."""
    s = 0.0
    for i in range(a.shape[0]):
        s += a[i] * b[i]
    return s


@njit(cache=True)
def norm(a):
    return math.sqrt(dot(a, a))


@njit(cache=True, inline="always")
def chunk_bounds(c, n):
    """Rows [lo, hi) of chunk c of ``REDUCTION_CHUNKS`` over n rows."""
    size = (n + REDUCTION_CHUNKS - 1) // REDUCTION_CHUNKS
    return min(c * size, n), min((c + 1) * size, n)


@njit(cache=True, inline="always")
def sum_chunks(partial, column):
    """The chunks' partial sums of one quantity (``partial[:, column]``) added in chunk order."""
    t = 0.0
    for c in range(REDUCTION_CHUNKS):
        t += partial[c, column]
    return t


def chunk_partials() -> np.ndarray:
    """The partial sums of up to two quantities, one row per chunk."""
    return np.zeros((REDUCTION_CHUNKS, 2))


@njit(cache=True, parallel=True)
def pair_dots(a1, b1, a2, b2, partial):
    """(a1·b1, a2·b2), summed in fixed chunks and then in chunk order."""
    n = a1.shape[0]
    for c in prange(REDUCTION_CHUNKS):
        lo, hi = chunk_bounds(c, n)
        s1 = 0.0
        s2 = 0.0
        for i in range(lo, hi):
            s1 += a1[i] * b1[i]
            s2 += a2[i] * b2[i]
        partial[c, 0] = s1
        partial[c, 1] = s2
    return sum_chunks(partial, 0), sum_chunks(partial, 1)


@njit(cache=True, parallel=True)
def pair_residual(b_a, b_b, q_a, q_b, r_a, r_b):
    """r ← b − q for both components."""
    for i in prange(b_a.shape[0]):
        r_a[i] = b_a[i] - q_a[i]
        r_b[i] = b_b[i] - q_b[i]
