"""The Laplacian matrix of the implicit solves in 3-D (Eqs. 15, 16) over the pairs of ``pairs.PairCache3``,
whose column indices and row pointers are the cache's: the matrix applied to f is the operator of
``pairs.laplacian`` applied to f, scaled row by row (tests/sph3d/test_assembly.py). The pair formulas are
``space3d/operators.py``'s.
"""

from __future__ import annotations

from numba import njit, prange

from .neighbors import displacement
from .operators import harmonic_mean, laplacian_factor


@njit(cache=True, parallel=True)
def assemble_laplacian_matrix(x, y, z, box, first, count, neighbour, dwr, eta2, volume, kappa, data):
    """The values of the symmetric form of the operator of Eq. (15), K_ij = −V_i V_j κ_ij F_ij (≥ 0, κ_ij the
    harmonic mean of Eq. 16), as a graph Laplacian (G f)_i = Σ_j K_ij (f_i − f_j) = −(V_i tr a_i / 2d) [∇·(κ∇f)]_i
    with d = 3, in the cache's packed rows: the matrix is (data, ``PairCache3.neighbour[:nnz]``,
    ``PairCache3.indptr``), the diagonal Σ_j K_ij first in each row. The row scale 2d/tr a_i is left out, so that
    G is symmetric for a symmetric κ_ij (a pair's r, F_ij and V_i V_j are the same from either end)."""
    for i in prange(count.shape[0]):
        diag = 0.0
        for k in range(first[i], first[i] + count[i]):
            j = neighbour[k]
            dx, dy, dz = displacement(x, y, z, i, j, box)
            lap_k = laplacian_factor(dwr[k], dx * dx + dy * dy + dz * dz, eta2)
            kij = -volume[i] * volume[j] * harmonic_mean(kappa[i], kappa[j]) * lap_k
            data[k] = -kij
            diag += kij
        data[first[i] - 1] = diag
