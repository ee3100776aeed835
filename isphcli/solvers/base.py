"""The one interface of the linear solvers of the step, and what they share.

Every solver solves the symmetric positive (semi-)definite systems of the step in the same call::

    statistics = solver.solve(A, rhs, x, coupling=None)

``rhs`` and ``x`` are tuples of fields, one per component: one for the pressure Poisson equation (Eq. 24), two
(u, v) for the implicit viscous predictor (Eq. 21). The system is A ⊗ I — the scalar matrix A on each component —
plus, for a viscous form that couples the components, the 2×2-block coupling C of ``coupling`` (the CSR arrays
``(indptr, indices, xx, xy, yy)`` of ``assembly.CouplingMatrix``). x holds the warm start and is overwritten
with the solution. The shape is one for one field and for two so that the caller need not know which solver it
holds: a solver of one field solves the components one after another (``FieldByFieldSolver``), a pair solver
advances both in one pass over the matrix, and the coupled solver needs both together; each returns the same
``SolveStatistics`` (iterations, relative residual) of the whole solve, and keeps it as ``statistics``.

A solve that reaches its iteration cap above its tolerance raises ``SolverDidNotConverge``. What a solver keeps
between solves (a preconditioner, counters) is saved by ``checkpoint_state()`` as JSON scalars and numeric arrays
(no Python objects) and put back by ``restore_checkpoint_state``, so that a restarted run continues bit for bit.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import scipy.sparse as sp


class SolverDidNotConverge(RuntimeError):
    pass


class SolveStatistics(NamedTuple):
    """Of one solve: its iterations (of all components together) and its relative residual ‖b − A x‖/‖b‖ (the
    worse component's, or both components' together for the coupled system). A named tuple, so that a caller may
    unpack it as (iterations, residual)."""

    iterations: int = 0
    residual: float = 0.0


class Scratch:
    """Work vectors for solvers that run one after another and keep nothing in them between solves (the viscous
    predictor's conjugate gradients, then the pressure solve's): each ``rows(k, n)`` is a view of one buffer, sized
    by the largest request (allocated once, at the first step)."""

    def __init__(self):
        self._buffer = np.zeros((0, 0))

    def rows(self, k: int, n: int) -> np.ndarray:
        if self._buffer.shape[0] < k or self._buffer.shape[1] != n:
            self._buffer = np.empty((max(k, self._buffer.shape[0] if self._buffer.shape[1] == n else 0), n))
        return self._buffer[:k]


class LinearSolver:
    """What every solver has: a name (for messages), a tolerance on the relative residual, an iteration cap, the
    statistics of the last solve and the count of preconditioner set-ups."""

    components = (1, 2)  # how many fields a solve may have
    couples = False  # whether it solves the coupled system (and needs ``coupling``)

    def __init__(self, name: str, tol: float, max_iter: int, scratch: Scratch | None = None):
        self.name = name
        self.tol = tol
        self.max_iter = max_iter
        self.setups = 0
        self.statistics = SolveStatistics()
        self._scratch = scratch if scratch is not None else Scratch()

    def solve(self, A: sp.csr_matrix, rhs: tuple[np.ndarray, ...], x: tuple[np.ndarray, ...],
              coupling: tuple | None = None) -> SolveStatistics:
        """Overwrites the fields of x (warm starts) with the solution of the system (see the module note)."""
        raise NotImplementedError

    def sets_up_for(self, A: sp.csr_matrix) -> bool:
        """Whether the next solve with A starts by building its preconditioner anew (the step's memory peak)."""
        return False

    def checkpoint_state(self) -> tuple[dict, dict]:
        """What a restarted run needs to continue bit for bit: JSON scalars and numeric arrays."""
        return {"setups": self.setups, "last_iterations": self.statistics.iterations,
                "last_residual": self.statistics.residual}, {}

    def restore_checkpoint_state(self, scalars: dict, arrays: dict) -> None:
        self.setups = scalars["setups"]
        self.statistics = SolveStatistics(scalars["last_iterations"], scalars["last_residual"])

    def _check_call(self, rhs, x, coupling) -> None:
        if len(rhs) not in self.components or len(x) != len(rhs):
            raise ValueError(f"{self.name} solve: {len(rhs)} right sides and {len(x)} unknowns; this solver takes "
                             f"{' or '.join(map(str, self.components))} of each")
        if (coupling is not None) != self.couples:
            raise ValueError(f"{self.name} solve: " + ("needs the coupling of the components" if self.couples else
                                                       "does not solve a coupled system"))

    def _finish(self, iterations: int, residual: float) -> SolveStatistics:
        """Record the solve's statistics; ``SolverDidNotConverge`` when it ended above the tolerance."""
        self.statistics = SolveStatistics(iterations, residual)
        if not (residual <= self.tol):
            raise SolverDidNotConverge(
                f"{self.name} solve did not converge: relative residual {residual:.3e} > {self.tol:.1e} "
                f"after {iterations} iterations (cap {self.max_iter})"
            )
        return self.statistics

    def _not_finite(self) -> SolverDidNotConverge:
        return SolverDidNotConverge(f"{self.name} solve: right-hand side is not finite")


class FieldByFieldSolver(LinearSolver):
    """A solver of one field at a time (``_iterate``), applied to each component in turn: the statistics are the
    iterations of all components together and the worse residual.

    ``singular=True`` marks a graph Laplacian with the constant null space (closed or periodic domain): the right
    side is projected onto the range and the mean of x is set to zero.
    """

    def __init__(self, name: str, tol: float, max_iter: int, singular: bool, scratch: Scratch | None = None):
        super().__init__(name, tol, max_iter, scratch)
        self.singular = singular

    def _vectors(self, n: int) -> np.ndarray:
        """Six work vectors: the conjugate gradients' r, z, p, q, the warm start kept for a retry, the projected
        right side."""
        return self._scratch.rows(6, n)

    def solve(self, A, rhs, x, coupling=None) -> SolveStatistics:
        self._check_call(rhs, x, coupling)
        iterations, residual = 0, 0.0
        for b, xi in zip(rhs, x):
            stats = self._solve_field(A, b, xi)
            iterations += stats.iterations
            residual = max(residual, stats.residual)
        self.statistics = SolveStatistics(iterations, residual)
        return self.statistics

    def _solve_field(self, A, b, x) -> SolveStatistics:
        if self.singular:
            b = np.subtract(b, b.mean(), out=self._vectors(b.shape[0])[5])
        bnorm = float(np.linalg.norm(b))
        if bnorm == 0.0 or not math.isfinite(bnorm):
            if not math.isfinite(bnorm):
                raise self._not_finite()
            x[:] = 0.0
            return self._finish(0, 0.0)
        its, rel = self._iterate(A, b, x, bnorm)
        if self.singular:
            x -= x.mean()
        return self._finish(its, rel)

    def _iterate(self, A, b, x, bnorm) -> tuple[int, float]:
        """Overwrites x with the solution of A x = b (‖b‖ = bnorm > 0); returns (iterations, relative residual)."""
        raise NotImplementedError
