"""Every linear solver follows the one interface of isphcli/solvers/base.py: the same call with a tuple of right
sides and a tuple of unknowns (and the coupling where the system has one), a statistics record returned and kept,
and a checkpoint of plain scalars and numeric arrays that a fresh solver continues from bit for bit."""

import json

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from isphcli.solvers.amg_cg import AmgCG
from isphcli.solvers.base import LinearSolver, SolveStatistics
from isphcli.solvers.coupled_cg import CoupledCG
from isphcli.solvers.diagonal_cg import DiagonalCG
from isphcli.solvers.jacobi import Jacobi
from isphcli.solvers.stiff_block_cg import StiffBlockCG

from .matrices import viscous_like_matrix

TOL = 1e-9
SOLVERS = {
    "amg_cg": lambda: AmgCG("test", TOL, 2000, singular=False),
    "diagonal_cg": lambda: DiagonalCG("test", TOL, 2000, singular=False),
    "jacobi": lambda: Jacobi("test", TOL, 20000, singular=False),
    "stiff_block_cg": lambda: StiffBlockCG("test", TOL, 2000),
    "coupled_cg": lambda: CoupledCG("test", TOL, 2000),
    "coupled_block_diagonal_cg": lambda: CoupledCG("test", TOL, 2000, stiff=False),
}


def _coupling(n_side):
    """C = L ⊗ M: a graph Laplacian L with a viscosity contrast (diagonal first) times a symmetric positive definite
    2×2 M, as (indptr, indices, xx, xy, yy): symmetric positive semi-definite, like the excess viscosity's."""
    L, _ = viscous_like_matrix(n_side, 50.0, mass=0.0)
    return L.indptr, L.indices, 1.0 * L.data, 0.3 * L.data, 0.5 * L.data


def _system(solver: LinearSolver, seed: int):
    """(A, right sides, coupling or None) of the shape the solver takes."""
    A, _ = viscous_like_matrix(16, 100.0, mass=10.0 if not isinstance(solver, Jacobi) else 40.0)
    rng = np.random.default_rng(seed)
    rhs = tuple(rng.standard_normal(A.shape[0]) for _ in range(2))
    return A, rhs, (_coupling(16) if solver.couples else None)


def _exact(A, rhs, coupling):
    if coupling is None:
        return [spla.spsolve(A.tocsc(), b) for b in rhs]
    indptr, indices, xx, xy, yy = coupling
    n = A.shape[0]
    C = [sp.csr_matrix((v, indices, indptr), shape=(n, n)) for v in (xx, xy, yy)]
    full = sp.bmat([[A + C[0], C[1]], [C[1], A + C[2]]]).tocsc()
    x = spla.spsolve(full, np.concatenate(rhs))
    return [x[:n], x[n:]]


@pytest.mark.parametrize("kind", sorted(SOLVERS))
def test_every_solver_takes_the_same_call_and_returns_its_statistics(kind):
    solver = SOLVERS[kind]()
    A, rhs, coupling = _system(solver, 1)
    x = tuple(np.zeros_like(b) for b in rhs)
    stats = solver.solve(A, rhs, x, coupling)
    assert isinstance(stats, SolveStatistics) and solver.statistics == stats
    assert stats.iterations > 0 and stats.residual <= TOL
    for got, exact in zip(x, _exact(A, rhs, coupling)):
        assert np.max(abs(got - exact)) <= 1e-6 * np.max(abs(exact))
    with pytest.raises(ValueError):
        solver.solve(A, rhs, x[:1], coupling)  # as many unknowns as right sides
    with pytest.raises(ValueError):
        solver.solve(A, rhs, x, None if solver.couples else _coupling(16))  # the coupling if and only if it couples


@pytest.mark.parametrize("kind", ["amg_cg", "diagonal_cg", "jacobi"])
def test_a_one_field_solve_has_the_same_shape(kind):
    solver = SOLVERS[kind]()
    A, rhs, _ = _system(solver, 2)
    x = np.zeros_like(rhs[0])
    stats = solver.solve(A, rhs[:1], (x,))
    assert stats.residual <= TOL
    assert np.max(abs(x - _exact(A, rhs[:1], None)[0])) <= 1e-6 * np.max(abs(x))


@pytest.mark.parametrize("kind", sorted(SOLVERS))
def test_a_restored_solver_continues_bit_for_bit(kind):
    """Two solves in a row against one solve, a checkpoint into a fresh solver, and the second solve there."""
    solver = SOLVERS[kind]()
    A, rhs, coupling = _system(solver, 3)
    x = tuple(np.zeros_like(b) for b in rhs)
    solver.solve(A, rhs, x, coupling)
    scalars, arrays = solver.checkpoint_state()
    scalars = json.loads(json.dumps(scalars))  # the checkpoint's header is JSON
    assert all(isinstance(a, np.ndarray) and a.dtype.kind in "biuf" for a in arrays.values())
    restored = SOLVERS[kind]()
    restored.restore_checkpoint_state(scalars, {k: np.array(v) for k, v in arrays.items()})
    assert restored.statistics == solver.statistics and restored.setups == solver.setups
    _, next_rhs, _ = _system(solver, 4)
    x_restored = tuple(v.copy() for v in x)
    first = solver.solve(A, next_rhs, x, coupling)
    second = restored.solve(A, next_rhs, x_restored, coupling)
    assert first == second
    for a, b in zip(x, x_restored):
        assert np.array_equal(a, b)
    assert restored.checkpoint_state()[0] == solver.checkpoint_state()[0]
