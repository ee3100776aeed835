"""The stiff-block conjugate gradients of the implicit viscous predictor against direct solves
(isphcli/solvers/stiff_block_cg.py)."""

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from isphcli.solvers.base import SolverDidNotConverge
from isphcli.solvers.diagonal_cg import DiagonalCG
from isphcli.solvers.stiff_block_cg import StiffBlockCG

from .matrices import viscous_like_matrix


@pytest.mark.parametrize("stiffness", [1.0, 100.0, 1e4])
def test_stiff_block_pair_cg_matches_a_direct_solve(stiffness):
    A, _ = viscous_like_matrix(30, stiffness)
    rng = np.random.default_rng(7)
    b_a, b_b = rng.standard_normal(A.shape[0]), rng.standard_normal(A.shape[0])
    solver = StiffBlockCG("test", tol=1e-10, max_iter=500)
    x_a, x_b = np.zeros_like(b_a), np.zeros_like(b_b)
    its, rel = solver.solve(A, (b_a, b_b), (x_a, x_b))
    exact_a, exact_b = spla.spsolve(A.tocsc(), b_a), spla.spsolve(A.tocsc(), b_b)
    assert rel <= 1e-10
    for x, e in ((x_a, exact_a), (x_b, exact_b)):
        assert np.linalg.norm(x - e) / np.linalg.norm(e) < 1e-8
    assert its < 60


def test_stiff_block_iterations_do_not_grow_with_the_contrast():
    """The diagonal preconditioner's iterations grow with the viscosity contrast; with the stiff block
    factorised they stay put (the property the implicit SDD runs rely on)."""
    counts_block, counts_diag = [], []
    rng = np.random.default_rng(3)
    for stiffness in (10.0, 1e3, 1e5):
        A, inside = viscous_like_matrix(40, stiffness)
        b = rng.standard_normal(A.shape[0])
        block = StiffBlockCG("test", tol=1e-8, max_iter=5000)
        its, _ = block.solve(A, (b, b.copy()), (np.zeros_like(b), np.zeros_like(b)))
        counts_block.append(its)
        # the stiff block is the high-viscosity square and its one-row rim, not the whole matrix
        assert inside.sum() <= block.stiff_count <= 1.5 * inside.sum()
        diag = DiagonalCG("test", 1e-8, 5000, singular=False)
        counts_diag.append(diag.solve(A, (b,), (np.zeros_like(b),)).iterations)
    assert max(counts_block) - min(counts_block) <= 3
    assert counts_diag[-1] > 3 * counts_block[-1]


def test_stiff_block_pair_cg_keeps_a_zero_component_at_zero_and_reports_non_convergence():
    A, _ = viscous_like_matrix(20, 50.0)
    b = np.random.default_rng(1).standard_normal(A.shape[0])
    x_a, x_b = np.zeros_like(b), np.full_like(b, 3.0)
    StiffBlockCG("test", 1e-10, 500).solve(A, (b, np.zeros_like(b)), (x_a, x_b))
    assert np.all(x_b == 0.0)
    with pytest.raises(SolverDidNotConverge, match="relative residual"):
        StiffBlockCG("test", 1e-14, 1).solve(A, (b, b), (np.zeros_like(b), np.zeros_like(b)))


@pytest.mark.parametrize("mass", [10.0, 1.0, 0.1])
def test_stiff_block_is_the_high_viscosity_region_whatever_the_fluid_rows_ratio(mass):
    """A smaller mass term (a larger Δt/h², as at fine resolution) makes every row more coupling-dominated;
    the stiff block must stay the high-viscosity square, not grow into the whole matrix."""
    A, inside = viscous_like_matrix(40, 1e3, mass=mass)
    b = np.random.default_rng(5).standard_normal(A.shape[0])
    block = StiffBlockCG("test", 1e-8, 5000)
    its, _ = block.solve(A, (b, b.copy()), (np.zeros_like(b), np.zeros_like(b)))
    assert inside.sum() <= block.stiff_count <= 1.5 * inside.sum()
    assert its < 80
