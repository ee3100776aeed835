"""Stage 4 in 3-D, the pressure projection in total form: the number density and density after the predictor
(Eqs. 22, 23), the pressure Poisson equation (Eq. 24) over every particle, walls included, and the velocity
correction with the corrected gradient (Eq. 25). 2-D's ``step/projection.py`` with ``pressure_projection``
'total' (the paper's); the constant null space of the closed box is the pressure solver's (``singular``: the right
side projected onto the range, the mean of p set to zero), as in 2-D."""

from __future__ import annotations

import numpy as np

from ...solvers.base import Scratch, SolverDidNotConverge
from ...solvers.factory import build_pressure_solver
from ...sph import integration as integ
from ...sph import properties
from ...sph.space3d import integration as integ3
from ...sph.space3d import pairs as pv3
from ..errors import SimulationUnstable
from ..timer import PhaseTimer
from .fields import ParticleFields3


class PressureProjection3:
    """pⁿ⁺¹ and the corrected velocity uⁿ⁺¹ written into the particles."""

    SETUP = ()
    STATE = ("p_previous",)  # pⁿ⁻¹: the linear extrapolation that warm-starts the solve

    def __init__(self, fields: ParticleFields3, numerics, scratch: Scratch):
        self.fields = fields
        self.settings = fields.settings
        n = fields.count
        self.div, self.rhs = np.zeros(n), np.zeros(n)
        self.gpx, self.gpy, self.gpz = np.zeros(n), np.zeros(n), np.zeros(n)
        self.psi_star, self.rho_star, self.kappa = np.zeros(n), np.zeros(n), np.zeros(n)
        self.p_previous = np.zeros(n)
        self.solver = build_pressure_solver(numerics, scratch)
        self.iterations = 0
        self.residual = 0.0

    def assemble(self, px, py, pz, us, vs, ws, dt: float):
        """Eqs. (22), (23) and the matrix and right side of Eq. (24) for the predicted velocity us, vs, ws."""
        F, P, s = self.fields, self.fields.particles, self.settings
        C = F.pairs
        pv3.divergence(px, py, pz, F.box, C.first, C.count, C.neighbour, C.dwr, F.vol, F.a_inv, us, vs, ws, self.div)
        integ.update_number_density(F.psi, self.div, dt, self.psi_star)
        properties.density(F.mass, self.psi_star, P.rest_density, F.chat, s.rho_solid, s.rho_fluid, s.scheme,
                           s.blend_density, self.rho_star)
        np.divide(1.0, self.rho_star, out=self.kappa)
        matrix = F.matrix(self.kappa, px, py, pz)
        integ3.pressure_rhs(self.div, F.vol, F.a_tr, dt, self.rhs)
        return matrix

    def solve(self, matrix) -> np.ndarray:
        """Eq. (24) for p^{n+1}, warm-started from the linear extrapolation 2pⁿ − pⁿ⁻¹."""
        P = self.fields.particles
        np.multiply(P.p, 2.0, out=self.gpx)
        self.gpx -= self.p_previous
        self.p_previous[:] = P.p
        P.p[:] = self.gpx
        try:
            self.iterations, self.residual = self.solver.solve(matrix, (self.rhs,), (P.p,))
        except SolverDidNotConverge as exc:
            raise SimulationUnstable(str(exc)) from None
        return P.p

    def correct(self, px, py, pz, pressure, us, vs, ws, dt: float) -> None:
        """Eq. (25): uⁿ⁺¹ = u* − Δt ∇p/ρ*, into the particles' velocities."""
        F, P = self.fields, self.fields.particles
        C = F.pairs
        pv3.gradient(px, py, pz, F.box, C.first, C.count, C.neighbour, C.dwr, F.vol, F.a_inv, pressure, self.gpx,
                     self.gpy, self.gpz)
        integ3.correct_velocity(us, vs, ws, self.gpx, self.gpy, self.gpz, self.rho_star, P.phase, dt, P.u, P.v, P.w)

    def project(self, px, py, pz, us, vs, ws, u_free, v_free, w_free, dt: float, timer: PhaseTimer) -> None:
        """Eqs. (22) to (25) in order: the divergence of the velocity the projection sees (held bodies imposed)
        is removed, and the correction is applied to the predictor's own u*, as in 2-D."""
        timer.start("pressure_assembly")
        matrix = self.assemble(px, py, pz, us, vs, ws, dt)
        timer.start("pressure_solve")
        pressure = self.solve(matrix)
        timer.start("correction")
        self.correct(px, py, pz, pressure, u_free, v_free, w_free, dt)
