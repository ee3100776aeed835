"""The 3-D Laplacian matrix (isphcli/sph/space3d/assembly.py) is the operator of isphcli/sph/space3d/pairs.py:
G f = −(V tr a / 2d) ∇·(κ∇f) with d = 3, G symmetric for the symmetric harmonic mean, with zero row sums."""

import numpy as np
import pytest


@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("by_moment", [False, True])
def test_the_laplacian_matrix_is_the_operator(make_lattice, make_operators, periodic, by_moment):
    n = 10
    dx = 1.0 / n
    x, y, z = make_lattice(n, dx, jitter=0.25, periodic=periodic, seed=4)
    ops = make_operators(x, y, z, 1.2 * dx, 1.0, periodic=periodic, skin=0.4, by_moment=by_moment)
    rng = np.random.default_rng(0)
    N = ops.n
    kappa = rng.uniform(0.5, 2.0, N) * np.where(x < 0.5, 1.0, 100.0)  # a jump of two decades
    f = rng.normal(size=N)
    G = ops.laplacian_matrix(kappa)
    assert np.all(G.data[ops.pairs.indptr[:-1]] == G.diagonal())  # the diagonal first in each row
    assert abs(G - G.T).max() < 1e-13 * abs(G).max()
    assert np.abs(G @ np.ones(N)).max() < 1e-12 * abs(G).max()
    lap = ops.laplacian(kappa, f)
    scale = -ops.volume * ops.a_trace / 6.0
    assert np.abs(G @ f - scale * lap).max() < 1e-12 * np.abs(G @ f).max()
