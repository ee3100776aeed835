"""The AMG-preconditioned and the diagonal conjugate gradients against direct solves (isphcli/solvers/amg_cg.py,
isphcli/solvers/diagonal_cg.py)."""

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from isphcli.solvers import amg_cg
from isphcli.solvers.amg_cg import AmgCG
from isphcli.solvers.diagonal_cg import DiagonalCG
from isphcli.solvers.multigrid import VCycle

from .matrices import diagonal_first, graph_laplacian, viscous_like_matrix


@pytest.mark.parametrize("method", [AmgCG, DiagonalCG])
def test_a_field_by_field_solver_solves_two_components_one_after_the_other(method):
    A, _ = viscous_like_matrix(20, 100.0)
    rng = np.random.default_rng(3)
    b_a, b_b = rng.standard_normal(A.shape[0]), rng.standard_normal(A.shape[0])
    x_a, x_b = np.zeros_like(b_a), np.zeros_like(b_b)
    its, rel = method("test", 1e-10, 5000, singular=False).solve(A, (b_a, b_b), (x_a, x_b))
    assert rel <= 1e-10 and its > 0
    exact_a, exact_b = spla.spsolve(A.tocsc(), b_a), spla.spsolve(A.tocsc(), b_b)
    assert np.max(abs(x_a - exact_a)) <= 1e-8 * np.max(abs(exact_a))
    assert np.max(abs(x_b - exact_b)) <= 1e-8 * np.max(abs(exact_b))


def test_amg_cg_falls_back_to_the_full_matrix_when_the_filtered_hierarchy_fails(monkeypatch):
    """A hierarchy on the filtered copy that is no preconditioner for A (here the copy is replaced by the
    same graph Laplacian with its unknowns shuffled) must not end the solve: the solver retries on the
    full matrix's hierarchy, and the bad tries cost their quick caps, not the whole iteration cap."""
    A, _ = viscous_like_matrix(48, 1.0, mass=0.0)
    rng = np.random.default_rng(5)
    shuffle = rng.permutation(A.shape[0])
    unrelated = diagonal_first(A[shuffle][:, shuffle])

    def shuffled(data, indices, indptr, theta, room=0.0):
        return unrelated.data.copy(), unrelated.indices.copy(), unrelated.indptr.copy()

    monkeypatch.setattr(amg_cg, "filtered_matrix", shuffled)
    b = rng.standard_normal(A.shape[0])
    b -= b.mean()
    solver = AmgCG("test", 1e-8, 5000, singular=True)
    x = np.zeros_like(b)
    its, rel = solver.solve(A, (b,), (x,))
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
    A, _ = viscous_like_matrix(40, 100.0)
    assert not A.has_sorted_indices
    indices, data, indptr = A.indices.copy(), A.data.copy(), A.indptr.copy()
    solver = AmgCG("test", 1e-8, 200, singular=False)
    VCycle(solver.amg_hierarchy(A, filtered=filtered))
    assert np.array_equal(A.indices, indices) and np.array_equal(A.data, data) and np.array_equal(A.indptr, indptr)


def test_the_lean_prolongation_smoother_builds_pyamg_s_hierarchy_bitwise(monkeypatch):
    """The set-up's Jacobi prolongation smoother without pyamg's stacked copy of the Krylov basis, with the spectral
    estimate iterating on D⁻¹A unformed and D⁻¹A formed on A's index arrays (``lean_prolongation_smoothing``) builds
    bitwise the hierarchy of pyamg's own, whose V-cycle preconditions
    a solve to its tolerance; pyamg's own smoother is back in place after the set-up."""
    import contextlib

    import pyamg.aggregation.aggregation as aggregation

    own = aggregation.jacobi_prolongation_smoother
    A, _ = viscous_like_matrix(95, 100.0)  # more rows than one block of the restart vector's product
    for singular in (False, True):
        M = graph_laplacian(70) if singular else A
        assert M.shape[0] > amg_cg._ROWS_PER_BLOCK
        solver = AmgCG("test", 1e-8, 200, singular=singular)
        lean = VCycle(solver.amg_hierarchy(M)).state_arrays()
        assert aggregation.jacobi_prolongation_smoother is own
        monkeypatch.setattr(amg_cg, "lean_prolongation_smoothing", contextlib.nullcontext)
        reference = VCycle(solver.amg_hierarchy(M)).state_arrays()
        monkeypatch.undo()
        assert lean.keys() == reference.keys()
        assert all(np.array_equal(lean[k], reference[k]) for k in lean)
        cycle = VCycle.from_state_arrays(lean)
        b = M @ np.random.default_rng(3).standard_normal(M.shape[0])
        precondition = spla.LinearOperator(M.shape, matvec=lambda r: cycle.apply(np.ascontiguousarray(r),
                                                                                  np.zeros(M.shape[0])))
        x, info = spla.cg(M, b, rtol=1e-8, maxiter=60, M=precondition)
        assert info == 0 and np.linalg.norm(b - M @ x) <= 1e-8 * np.linalg.norm(b)


def test_the_galerkin_product_by_blocks_of_rows_is_scipy_s_product_entry_for_entry(monkeypatch):
    """``lean_galerkin_product`` forms R A P a block of R's rows at a time: its arrays (values, column indices and
    their order, row pointers, index types) are those of scipy's ``R @ A @ P``, for every Galerkin product of a
    hierarchy's set-up, here with more coarse rows than one block. (Compared as made: the set-up sorts the coarse
    matrix in place afterwards.)"""
    products = []
    own = amg_cg.lean_galerkin_product

    def compared(R, A, P):
        lean, reference = own(R, A, P), R @ A @ P
        same = lean.format == reference.format and lean.blocksize == reference.blocksize and all(
            getattr(lean, name).dtype == getattr(reference, name).dtype
            and np.array_equal(getattr(lean, name), getattr(reference, name)) for name in ("data", "indices", "indptr"))
        products.append((R.shape[0], same))
        return lean

    monkeypatch.setattr(amg_cg, "lean_galerkin_product", compared)
    AmgCG("test", 1e-8, 200, singular=False).amg_hierarchy(viscous_like_matrix(95, 100.0)[0])
    assert products and products[0][0] > amg_cg._GALERKIN_ROWS_PER_BLOCK
    assert all(same for _, same in products)
