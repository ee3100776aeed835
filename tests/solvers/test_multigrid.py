"""The compiled V-cycle is pyamg's V-cycle (same hierarchy, same smoothers), and symmetric."""

import numpy as np
import pyamg
import pytest
import scipy.sparse as sp

from isphcli.solvers import amg_cg
from isphcli.solvers.amg_cg import AmgCG, filtered_matrix
from isphcli.solvers.multigrid import VCycle

from .matrices import graph_laplacian




@pytest.mark.parametrize("n", [6, 60])  # one level (below max_coarse) and a four-level hierarchy
def test_compiled_v_cycle_equals_pyamg_and_is_symmetric(n):
    A = graph_laplacian(n)
    solver = AmgCG("test", 1e-8, 500, singular=True)
    hierarchy = solver.amg_hierarchy(A)
    rng = np.random.default_rng(0)
    u, v = rng.standard_normal((2, n * n))
    u -= u.mean()
    v -= v.mean()
    expected = hierarchy.aspreconditioner(cycle="V") @ u
    levels = len(hierarchy.levels)
    cycle = VCycle(hierarchy)  # consumes the hierarchy
    assert all(lvl.A is None and lvl.P is None and lvl.R is None for lvl in hierarchy.levels[:-1])
    stored = VCycle.from_state_arrays(cycle.state_arrays())  # what a checkpoint keeps: the same cycle
    assert len(cycle.sizes) == levels and (n > 10) == (levels > 1)
    got = cycle.apply(u, np.empty_like(u))
    assert np.linalg.norm(got - expected) <= 1e-13 * np.linalg.norm(expected)
    mv = cycle.apply(v, np.empty_like(v))
    assert abs(v @ got - u @ mv) <= 1e-12 * np.linalg.norm(got) * np.linalg.norm(v)
    assert np.array_equal(stored.apply(u, np.empty_like(u)), got)


def test_the_flat_hierarchy_extends_the_filtered_matrix_in_place(monkeypatch):
    """The V-cycle's flat matrices begin with the filtered matrix's own arrays when ``filtered_matrix`` leaves room
    enough after them for the coarse levels, so that the set-up holds the finest level once; the cycle is bitwise
    the one built from copies, and pyamg's own cycle on the same hierarchy. A 5-point Laplacian's coarse levels hold
    more than the default room (a quarter; 11 % in 3-D): its cycle is then built from copies, the same."""
    A = graph_laplacian(60)  # four levels
    solver = AmgCG("test", 1e-8, 500, singular=True)
    u = np.random.default_rng(2).standard_normal(A.shape[0])
    u -= u.mean()

    def cycle(room=None):
        if room is not None:
            monkeypatch.setattr(amg_cg, "COARSE_ROOM", room)
        hierarchy = solver.amg_hierarchy(A)
        monkeypatch.undo()
        finest = hierarchy.levels[0].A
        finest_arrays = (finest.data, finest.indices, finest.indptr)
        coarse_share = sum(lvl.A.nnz for lvl in hierarchy.levels[1:-1]) / finest.nnz
        expected = hierarchy.aspreconditioner(cycle="V") @ u
        built = VCycle(hierarchy)
        shared = [np.shares_memory(flat, own) for flat, own in zip(built.arrays()[0][:3], finest_arrays)]
        return built, shared, coarse_share, expected

    in_place, shared, coarse_share, expected = cycle(room=1.0)
    assert all(shared) and amg_cg.COARSE_ROOM < coarse_share < 1.0
    copied, shared, _, _ = cycle()
    assert not any(shared)
    kept, reference = in_place.state_arrays(), copied.state_arrays()
    assert kept.keys() == reference.keys() and all(np.array_equal(kept[k], reference[k]) for k in kept)
    got = in_place.apply(u, np.empty_like(u))
    assert np.linalg.norm(got - expected) <= 1e-13 * np.linalg.norm(expected)


def test_pressure_solve_with_the_compiled_cycle_converges_like_pyamg():
    A = pyamg.gallery.poisson((80, 80), format="csr")
    b = np.random.default_rng(1).standard_normal(A.shape[0])
    solver = AmgCG("test", 1e-10, 200, singular=False)
    x = np.zeros_like(b)
    its, rel = solver.solve(A, (b,), (x,))
    assert rel <= 1e-10 and np.linalg.norm(b - A @ x) <= 1e-10 * np.linalg.norm(b)
    ml = solver.amg_hierarchy(A)  # the hierarchy its solve used (built again: it keeps only the compiled cycle)
    residuals = []
    ml.solve(b, x0=np.zeros_like(b), tol=1e-10, accel="cg", residuals=residuals)
    assert abs(its - (len(residuals) - 1)) <= 1


def test_filtered_copy_is_symmetric_whatever_the_order_of_a_rows_entries():
    A = graph_laplacian(12)  # canonical CSR: the diagonal sits between its row's neighbours
    F = sp.csr_matrix(filtered_matrix(A.data, A.indices, A.indptr, 0.5), shape=A.shape)
    assert abs(F - F.T).max() == 0.0
    assert np.abs(np.asarray(F.sum(axis=1))).max() < 1e-12  # dropped entries lumped into the diagonal
    assert np.all(F.indices[F.indptr[:-1]] == np.arange(A.shape[0]))  # diagonal first
    assert F.nnz < A.nnz
