"""Stage 4, the pressure projection: the number density and density after the predictor (Eqs. 22, 23), the
pressure Poisson equation (Eq. 24) and the velocity correction (Eq. 25), in total or incremental form
(docs/method.md, Pressure projection, Divergence relaxation)."""

from __future__ import annotations

import numpy as np

from ..sph import integration as integ
from ..sph import pairs as pv
from ..sph import properties
from ..solvers.base import Scratch, SolverDidNotConverge
from ..solvers.factory import build_pressure_solver
from .errors import SimulationUnstable
from .fields import ParticleFields
from .timer import PhaseTimer


class PressureProjection:
    """pⁿ⁺¹ (or its increment) and the corrected velocity uⁿ⁺¹ written into the particles."""

    SETUP = ()
    STATE = ("p_previous",)  # pⁿ⁻¹: the linear extrapolation that warm-starts the solve

    def __init__(self, fields: ParticleFields, numerics, scratch: Scratch):
        self.fields = fields
        self.settings = s = fields.settings
        n = fields.count
        self.div, self.rhs, self.gpx, self.gpy = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
        self.psi_star, self.rho_star, self.kappa = np.zeros(n), np.zeros(n), np.zeros(n)
        # only the options that use them hold these (8 bytes per particle each)
        self.div_rhs = np.zeros(n) if s.divergence_relaxation > 0.0 else np.zeros(0)
        self.p_increment = np.zeros(n if s.incremental_pressure else 0)
        # carried_pressure 'filtered': the part of pⁿ the predictor carries and p^{n+1} starts from
        self.p_carried = np.zeros(n if s.filtered_pressure else 0)
        # 'incremental_total': u* with the old pressure's acceleration given back, whose divergence p^{n+1} removes
        self.u_given_back = np.zeros(n if s.total_pressure_solve else 0)
        self.v_given_back = np.zeros(n if s.total_pressure_solve else 0)
        self.p_previous = np.zeros(n)
        self.solver = build_pressure_solver(numerics, scratch)
        self.iterations = 0
        self.residual = 0.0

    def add_old_pressure_gradient(self, px, py) -> None:
        """The incremental projection's predictor carries −∇pⁿ/ρ (Eq. 13 for ∇pⁿ), added to the body force; with
        carried_pressure 'filtered' the pressure carried is ``carried_pressure``'s."""
        F, P = self.fields, self.fields.particles
        C = F.pairs
        carried = self._carried_pressure(px, py) if self.settings.filtered_pressure else P.p
        pv.gradient(px, py, F.box, C.first, C.count, C.neighbour, C.dwr, F.vol, F.a_inv, carried, self.gpx, self.gpy)
        integ.add_pressure_acceleration(self.gpx, self.gpy, F.rho, P.phase, F.gx_eff, F.gy_eff)

    def _carried_pressure(self, px, py):
        """p̄ = pⁿ − (I − S)² pⁿ into ``p_carried``, S the kernel average (``pairs.kernel_average``): the pressure
        less its part that is rough on the particle scale. The increment solved for from ∇·u* with −∇p̄/ρ carried
        gives p^{n+1} = p̄ + δp, so that only the smooth part is carried from step to step
        (docs/method.md, Carried pressure). ``gpx``, ``gpy`` serve as scratch until the gradient overwrites them."""
        F, P = self.fields, self.fields.particles
        C = F.pairs
        rough, averaged = self.gpy, self.gpx
        rough[:] = P.p
        for _ in range(2):
            pv.kernel_average(px, py, F.box, C.first, C.count, C.neighbour, self.settings.h, F.vol, rough, averaged)
            rough -= averaged
        np.subtract(P.p, rough, out=self.p_carried)
        return self.p_carried

    def assemble(self, px, py, us, vs, u_old, v_old, dt: float):
        """Eqs. (22), (23) and the matrix and right side of Eq. (24) for the predicted velocity us, vs."""
        F, P, s = self.fields, self.fields.particles, self.settings
        C = F.pairs
        if s.total_pressure_solve:
            us, vs = self._old_pressure_given_back(us, vs, dt)
        relaxed = s.divergence_relaxation > dt
        if relaxed:  # ∇·uⁿ too, for the relaxed right side (``_divergence_to_remove``), in the same pass
            pv.divergence_of_two(px, py, F.box, C.first, C.count, C.neighbour, C.dwr, F.vol, F.a_inv, us, vs,
                                 u_old, v_old, self.div, self.div_rhs)
        else:
            pv.divergence(px, py, F.box, C.first, C.count, C.neighbour, C.dwr, F.vol, F.a_inv, us, vs, self.div)
        integ.update_number_density(F.psi, self.div, dt, self.psi_star)
        properties.density(F.mass, self.psi_star, P.rest_density, F.chat, s.rho_solid, s.rho_fluid, s.scheme,
                           s.blend_density, self.rho_star)
        np.divide(1.0, self.rho_star, out=self.kappa)
        matrix = F.matrix(self.kappa, px, py)
        integ.pressure_rhs(self._divergence_to_remove(dt) if relaxed else self.div, F.vol, F.a_tr, dt, self.rhs)
        return matrix

    def _old_pressure_given_back(self, us, vs, dt):
        """u* + Δt ∇pⁿ/ρ: the predictor's velocity without the old pressure's acceleration (explicitly; the implicit
        solve smoothed it), so that Eq. (24) gives the whole p^{n+1} and carries nothing of pⁿ over
        (docs/method.md, Pressure projection). ``gpx``, ``gpy`` still hold ∇pⁿ of ``add_old_pressure_gradient``."""
        F, P = self.fields, self.fields.particles
        integ.correct_velocity(us, vs, self.gpx, self.gpy, F.rho, P.phase, -dt, self.u_given_back, self.v_given_back)
        # walls and held bodies keep the velocity they were given
        np.copyto(self.u_given_back, us, where=F.roles.dirichlet)
        np.copyto(self.v_given_back, vs, where=F.roles.dirichlet)
        return self.u_given_back, self.v_given_back

    def _divergence_to_remove(self, dt):
        """With a relaxation time τ > Δt, the right side of Eq. (24): ∇·u* − (1 − Δt/τ) ∇·uⁿ, the step's own change
        in full and the divergence uⁿ already has at the rate 1/τ (docs/method.md, Divergence relaxation), from
        ``div`` and the ∇·uⁿ that ``divergence_of_two`` left in ``div_rhs``."""
        tau = self.settings.divergence_relaxation
        np.multiply(self.div_rhs, dt / tau - 1.0, out=self.div_rhs)
        self.div_rhs += self.div
        return self.div_rhs

    def solve(self, matrix, px, py):
        """Eq. (24), warm-started from the linear extrapolation 2pⁿ − pⁿ⁻¹ of the last two pressures (the
        increment's from pⁿ − pⁿ⁻¹, the last increment). Returns the field the correction takes: p, or the
        increment (solved for with 'incremental', p^{n+1} − pⁿ with 'incremental_total')."""
        F, P = self.fields, self.fields.particles
        total_solve = self.settings.total_pressure_solve
        incremental = self.settings.incremental_pressure and not total_solve
        unknown = self.p_increment if incremental else P.p
        filtered = incremental and self.settings.filtered_pressure
        if filtered:  # p^{n+1} = p̄ + δp: the increment's warm start from 2pⁿ − pⁿ⁻¹ − p̄
            np.multiply(P.p, 2.0, out=unknown)
            unknown -= self.p_previous
            unknown -= self.p_carried
            self.p_previous[:] = P.p
        elif incremental:
            np.subtract(P.p, self.p_previous, out=unknown)
            self.p_previous[:] = P.p
        else:
            np.multiply(P.p, 2.0, out=self.gpx)
            self.gpx -= self.p_previous
            self.p_previous[:] = P.p
            P.p[:] = self.gpx
        # the hierarchy's set-up is the step's memory peak; W'/r is not needed during it and costs less to recompute
        # than to hold (docs/method.md, Memory)
        setting_up = self.solver.sets_up_for(matrix)
        if setting_up:
            F.pairs.release_kernel_gradients()
        try:
            self.iterations, self.residual = self.solver.solve(matrix, (self.rhs,), (unknown,))
        except SolverDidNotConverge as exc:
            raise SimulationUnstable(str(exc)) from None
        finally:
            if setting_up:
                F.pairs.restore_kernel_gradients(px, py, F.box, self.settings.h)
        if incremental:
            if filtered:
                P.p[:] = self.p_carried
            P.p += unknown
        elif total_solve:  # the predictor carried ∇pⁿ: the correction takes the increment p^{n+1} − pⁿ
            np.subtract(P.p, self.p_previous, out=self.p_increment)
            return self.p_increment
        return unknown

    def correct(self, px, py, unknown, u_free, v_free, dt: float) -> None:
        """Eq. (25): uⁿ⁺¹ = u* − Δt ∇p/ρ*, into the particles' velocities."""
        F, P = self.fields, self.fields.particles
        C = F.pairs
        pv.gradient(px, py, F.box, C.first, C.count, C.neighbour, C.dwr, F.vol, F.a_inv, unknown, self.gpx, self.gpy)
        integ.correct_velocity(u_free, v_free, self.gpx, self.gpy, self.rho_star, P.phase, dt, P.u, P.v)

    def project(self, px, py, us, vs, u_old, v_old, u_free, v_free, dt: float, timer: PhaseTimer) -> None:
        """Eqs. (22) to (25) in order."""
        timer.start("pressure_assembly")
        matrix = self.assemble(px, py, us, vs, u_old, v_old, dt)
        timer.start("pressure_solve")
        unknown = self.solve(matrix, px, py)
        timer.start("correction")
        self.correct(px, py, unknown, u_free, v_free, dt)
