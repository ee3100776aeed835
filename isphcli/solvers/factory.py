"""The solvers a config's ``numerics`` uses, and only those.

The pressure Poisson equation (Eq. 24) is solved by ``numerics.pressure_solver``. The implicit viscous predictor
(Eq. 21) has two systems: the scalar one on each velocity component, and, for a viscous form that couples the
components (``stress``, ``body_relative``), the coupled one, used in the steps whose excess viscosity gives it
coupling entries; both are preconditioned as ``numerics.viscous_preconditioner`` says. An explicit predictor
needs neither.
"""

from __future__ import annotations

from ..config.models import PressureSolver, ViscousForm, ViscousIntegration, ViscousPreconditioner
from .amg_cg import AmgCG
from .base import LinearSolver, Scratch
from .coupled_cg import CoupledCG
from .diagonal_cg import DiagonalCG
from .jacobi import Jacobi
from .stiff_block_cg import StiffBlockCG


def couples_components(numerics) -> bool:
    """Whether the implicit viscous predictor of ``numerics`` solves the coupled system."""
    return numerics.viscous is ViscousIntegration.implicit and numerics.viscous_form is not ViscousForm.laplacian


def build_pressure_solver(numerics, scratch: Scratch) -> LinearSolver:
    """The solver of the pressure Poisson equation: its graph Laplacian has the constant null space."""
    tol, cap = numerics.pressure_tolerance, numerics.pressure_max_iterations
    if numerics.pressure_solver is PressureSolver.jacobi:
        return Jacobi("pressure", tol, cap, singular=True, scratch=scratch)
    return AmgCG("pressure", tol, cap, singular=True, scratch=scratch,
                 rebuild_excess=numerics.pressure_rebuild_excess)


def build_viscous_solver(numerics, scratch: Scratch, coupled: bool) -> LinearSolver | None:
    """The solver of the implicit viscous predictor's scalar system, or with ``coupled`` of its coupled system;
    None when the config does not solve that system (an explicit predictor; the coupled system of the
    Laplacian form)."""
    if numerics.viscous is not ViscousIntegration.implicit or (coupled and not couples_components(numerics)):
        return None
    tol, cap = numerics.viscous_tolerance, numerics.viscous_max_iterations
    preconditioner = numerics.viscous_preconditioner
    if coupled:
        # with the diagonal (or AMG, allowed only without a viscosity contrast) the coupled system is preconditioned
        # by its 2×2 diagonal blocks alone
        stiff = preconditioner is ViscousPreconditioner.stiff_block
        return CoupledCG("implicit viscous (coupled)", tol, cap, stiff=stiff, scratch=scratch)
    if preconditioner is ViscousPreconditioner.stiff_block:
        return StiffBlockCG("implicit viscous", tol, cap, scratch=scratch)
    if preconditioner is ViscousPreconditioner.diagonal:
        return DiagonalCG("implicit viscous", tol, cap, singular=False, scratch=scratch)
    return AmgCG("implicit viscous", tol, cap, singular=False, scratch=scratch)
