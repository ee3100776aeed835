"""The linear solvers of the step against direct solves (isphcli/sph/linear.py)."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from isphcli.sph.linear import SolverDidNotConverge, StiffBlockPairCG, SymmetricSolver


def _viscous_like_matrix(n_side, stiffness, mass=10.0):
    """c I + G_μ on an n_side² grid graph with μ = stiffness inside a central square and 1 outside:
    the structure of the implicit viscous system (diagonal first in each row)."""
    n = n_side * n_side
    ii, jj = np.meshgrid(np.arange(n_side), np.arange(n_side), indexing="ij")
    inside = (abs(ii - n_side / 2) < n_side / 6) & (abs(jj - n_side / 2) < n_side / 6)
    mu = np.where(inside.ravel(), stiffness, 1.0)
    rows, cols, vals = [], [], []
    idx = np.arange(n).reshape(n_side, n_side)
    for a, b in ((idx[:-1, :], idx[1:, :]), (idx[:, :-1], idx[:, 1:])):
        a, b = a.ravel(), b.ravel()
        k = 2 * mu[a] * mu[b] / (mu[a] + mu[b])
        rows += [a, b]
        cols += [b, a]
        vals += [-k, -k]
    rows, cols, vals = map(np.concatenate, (rows, cols, vals))
    off = sp.csr_matrix((vals, (rows, cols)), shape=(n, n))
    diag = mass - np.asarray(off.sum(axis=1)).ravel()
    # rebuild row by row with the diagonal first, as the step's assembly stores it
    indptr = [0]
    indices, data = [], []
    for i in range(n):
        lo, hi = off.indptr[i], off.indptr[i + 1]
        indices += [i] + list(off.indices[lo:hi])
        data += [diag[i]] + list(off.data[lo:hi])
        indptr.append(len(indices))
    return (sp.csr_matrix((np.array(data), np.array(indices, np.int32), np.array(indptr, np.int32)), shape=(n, n)),
            inside.ravel())


@pytest.mark.parametrize("stiffness", [1.0, 100.0, 1e4])
def test_stiff_block_pair_cg_matches_a_direct_solve(stiffness):
    A, _ = _viscous_like_matrix(30, stiffness)
    rng = np.random.default_rng(7)
    b_a, b_b = rng.standard_normal(A.shape[0]), rng.standard_normal(A.shape[0])
    solver = StiffBlockPairCG(tol=1e-10, max_iter=500, name="test")
    x_a, x_b = np.zeros_like(b_a), np.zeros_like(b_b)
    its, rel = solver.solve_pair(A, b_a, b_b, x_a, x_b)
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
        A, inside = _viscous_like_matrix(40, stiffness)
        b = rng.standard_normal(A.shape[0])
        block = StiffBlockPairCG(tol=1e-8, max_iter=5000, name="test")
        its, _ = block.solve_pair(A, b, b.copy(), np.zeros_like(b), np.zeros_like(b))
        counts_block.append(its)
        # the stiff block is the high-viscosity square and its one-row rim, not the whole matrix
        assert inside.sum() <= block.stiff_count <= 1.5 * inside.sum()
        diag = SymmetricSolver("diagonal_cg", 1e-8, 5000, singular=False, name="test")
        counts_diag.append(diag.solve(A, b, np.zeros_like(b))[0])
    assert max(counts_block) - min(counts_block) <= 3
    assert counts_diag[-1] > 3 * counts_block[-1]


def test_stiff_block_pair_cg_keeps_a_zero_component_at_zero_and_reports_non_convergence():
    A, _ = _viscous_like_matrix(20, 50.0)
    b = np.random.default_rng(1).standard_normal(A.shape[0])
    x_a, x_b = np.zeros_like(b), np.full_like(b, 3.0)
    StiffBlockPairCG(1e-10, 500, "test").solve_pair(A, b, np.zeros_like(b), x_a, x_b)
    assert np.all(x_b == 0.0)
    with pytest.raises(SolverDidNotConverge, match="relative residual"):
        StiffBlockPairCG(1e-14, 1, "test").solve_pair(A, b, b, np.zeros_like(b), np.zeros_like(b))


@pytest.mark.parametrize("mass", [10.0, 1.0, 0.1])
def test_stiff_block_is_the_high_viscosity_region_whatever_the_fluid_rows_ratio(mass):
    """A smaller mass term (a larger Δt/h², as at fine resolution) makes every row more coupling-dominated;
    the stiff block must stay the high-viscosity square, not grow into the whole matrix."""
    A, inside = _viscous_like_matrix(40, 1e3, mass=mass)
    b = np.random.default_rng(5).standard_normal(A.shape[0])
    block = StiffBlockPairCG(1e-8, 5000, "test")
    its, _ = block.solve_pair(A, b, b.copy(), np.zeros_like(b), np.zeros_like(b))
    assert inside.sum() <= block.stiff_count <= 1.5 * inside.sum()
    assert its < 80


@pytest.mark.parametrize("method", ["cg", "diagonal_cg"])
def test_symmetric_solver_pair_is_two_single_solves(method):
    A, _ = _viscous_like_matrix(20, 100.0)
    rng = np.random.default_rng(3)
    b_a, b_b = rng.standard_normal(A.shape[0]), rng.standard_normal(A.shape[0])
    x_a, x_b = np.zeros_like(b_a), np.zeros_like(b_b)
    its, rel = SymmetricSolver(method, 1e-10, 5000, False, "test").solve_pair(A, b_a, b_b, x_a, x_b)
    assert rel <= 1e-10 and its > 0
    exact_a, exact_b = spla.spsolve(A.tocsc(), b_a), spla.spsolve(A.tocsc(), b_b)
    assert np.max(abs(x_a - exact_a)) <= 1e-8 * np.max(abs(exact_a))
    assert np.max(abs(x_b - exact_b)) <= 1e-8 * np.max(abs(exact_b))


def _diagonal_first(M):
    M = sp.csr_matrix(M)
    M.sort_indices()
    n = M.shape[0]
    rows = np.repeat(np.arange(n), np.diff(M.indptr))
    order = np.lexsort((np.where(M.indices == rows, -1, M.indices), rows))
    return sp.csr_matrix((M.data[order], M.indices[order].astype(np.int32), M.indptr.astype(np.int32)), shape=M.shape)


def test_amg_cg_falls_back_to_the_full_matrix_when_the_filtered_hierarchy_fails(monkeypatch):
    """A hierarchy on the filtered copy that is no preconditioner for A (here the copy is replaced by the
    same graph Laplacian with its unknowns shuffled) must not end the solve: the solver retries on the
    full matrix's hierarchy, and the bad tries cost their quick caps, not the whole iteration cap."""
    import isphcli.sph.linear as linear

    A, _ = _viscous_like_matrix(48, 1.0, mass=0.0)
    rng = np.random.default_rng(5)
    shuffle = rng.permutation(A.shape[0])
    unrelated = _diagonal_first(A[shuffle][:, shuffle])

    def shuffled(data, indices, indptr, theta):
        return unrelated.data.copy(), unrelated.indices.copy(), unrelated.indptr.copy()

    monkeypatch.setattr(linear, "filtered_matrix", shuffled)
    b = rng.standard_normal(A.shape[0])
    b -= b.mean()
    solver = SymmetricSolver("cg", 1e-8, 5000, True, "test")
    x = np.zeros_like(b)
    its, rel = solver.solve(A, b, x)
    assert rel <= 1e-8
    assert solver.full_matrix_fallbacks == 1
    assert its <= 200 + 50
    exact = spla.lsqr(A, b, atol=1e-14, btol=1e-14, iter_lim=100000)[0]
    exact -= exact.mean()
    assert np.max(abs(x - exact)) <= 1e-6 * np.max(abs(exact))


@pytest.mark.parametrize("filtered", [True, False])
def test_amg_set_up_leaves_the_matrix_s_arrays_as_they_were(filtered):
    """The step's matrices share their column indices with the pair cache (diagonal first, then the neighbours in
    the cache's order), so building a hierarchy and its V-cycle must not sort them in place."""
    from isphcli.sph.multigrid import VCycle

    A, _ = _viscous_like_matrix(40, 100.0)
    assert not A.has_sorted_indices
    indices, data, indptr = A.indices.copy(), A.data.copy(), A.indptr.copy()
    solver = SymmetricSolver("cg", 1e-8, 200, singular=False, name="test")
    VCycle(solver.amg_hierarchy(A, filtered=filtered))
    assert np.array_equal(A.indices, indices) and np.array_equal(A.data, data) and np.array_equal(A.indptr, indptr)
