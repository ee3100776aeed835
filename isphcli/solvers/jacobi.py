"""The paper's Jacobi iteration for the pressure Poisson equation (Eq. 24)."""

from __future__ import annotations

import numpy as np
from numba import njit

from .base import FieldByFieldSolver
from .kernels import csr_tuple, norm


@njit(cache=True)
def jacobi(matrix, b, x, work, tol, bnorm, max_iter, check_every, project_mean):
    """Jacobi iteration x ← D⁻¹ (b − (A − D) x) on ``matrix`` (data, indices, indptr), diagonal stored first in each
    row; ``work`` is (next iterate, residual). The residual is checked every ``check_every`` iterations, after the
    mean is removed when ``project_mean``. Returns (iterations, relative residual)."""
    data, indices, indptr = matrix
    tmp, resid = work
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
            rel = norm(resid) / bnorm
            if rel <= tol:
                break
    return it, rel


class Jacobi(FieldByFieldSolver):
    """The Jacobi iteration, warm-started, one field at a time; the residual is checked every tenth iteration."""

    CHECK_EVERY = 10

    def _iterate(self, A, b, x, bnorm):
        w = self._vectors(b.shape[0])
        return jacobi(csr_tuple(A), b, x, (w[0], w[1]), self.tol, bnorm, self.max_iter, self.CHECK_EVERY,
                      self.singular)
