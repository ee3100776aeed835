"""Conjugate gradients preconditioned by the diagonal: a choice for the well-conditioned implicit viscous system
(Eq. 21), with no set-up and a cheap iteration."""

from __future__ import annotations

import math

from numba import njit

from .base import FieldByFieldSolver
from .kernels import csr_matvec, csr_tuple, dot


@njit(cache=True)
def diagonal_pcg(matrix, b, x, work, tol, bnorm, max_iter):
    """Conjugate gradients on ``matrix`` (data, indices, indptr) preconditioned by its diagonal (stored first in each
    row); ``work`` is (r, z, p, q). Serial dot products keep the result independent of the thread count. Returns
    (iterations, relative residual)."""
    data, indices, indptr = matrix
    r, z, p, q = work
    n = b.shape[0]
    csr_matvec(data, indices, indptr, x, q)
    for i in range(n):
        r[i] = b[i] - q[i]
        z[i] = r[i] / data[indptr[i]]
        p[i] = z[i]
    rz = dot(r, z)
    rel = math.sqrt(dot(r, r)) / bnorm
    it = 0
    while rel > tol and it < max_iter:
        csr_matvec(data, indices, indptr, p, q)
        alpha = rz / dot(p, q)
        for i in range(n):
            x[i] += alpha * p[i]
            r[i] -= alpha * q[i]
            z[i] = r[i] / data[indptr[i]]
        rz_new = dot(r, z)
        beta = rz_new / rz
        rz = rz_new
        for i in range(n):
            p[i] = z[i] + beta * p[i]
        it += 1
        rel = math.sqrt(dot(r, r)) / bnorm
    return it, rel


class DiagonalCG(FieldByFieldSolver):
    """Diagonal-preconditioned conjugate gradients, warm-started, one field at a time."""

    def _iterate(self, A, b, x, bnorm):
        w = self._vectors(b.shape[0])
        return diagonal_pcg(csr_tuple(A), b, x, (w[0], w[1], w[2], w[3]), self.tol, bnorm, self.max_iter)

