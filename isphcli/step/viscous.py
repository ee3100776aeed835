"""Stage 3, the viscous predictor (Eq. 21): u* from uⁿ, the viscous force and the body force, explicit or
implicit (θ-method), and the viscous limit of the time step (Eq. 18). The body-relative form reads each band's
body rotation Ωⁿ (docs/method.md, The body-relative form)."""

from __future__ import annotations

import numpy as np

from ..sph import integration as integ
from ..sph import operators as op
from ..sph import assembly as asm
from ..sph import pairs as pv
from ..sph import rigid
from ..solvers.base import Scratch, SolverDidNotConverge
from ..solvers.factory import build_viscous_solver
from .errors import SimulationUnstable
from .fields import ParticleFields, ParticleRoles


class ViscousPredictor:
    """u* in ``us``, ``vs`` (Eq. 21); ``u_free``, ``v_free`` keep it before the held bodies' velocities are imposed."""

    SETUP = ()
    # the last step's predictor input uⁿ⁻¹ (``u_old``) and output u*ⁿ⁻¹ (``u_free``) with its Δt: the warm start
    STATE = ("u_free", "v_free", "u_old", "v_old", "previous_dt")

    def __init__(self, fields: ParticleFields, roles: ParticleRoles, numerics, scratch: Scratch):
        self.fields = fields
        self.roles = roles
        self.settings = fields.settings
        n = fields.count
        self.u_old, self.v_old, self.us, self.vs = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
        self.u_free, self.v_free = np.zeros(n), np.zeros(n)
        self.visc_x, self.visc_y = np.zeros(n), np.zeros(n)
        self.rhs_u, self.rhs_v = np.zeros(n), np.zeros(n)
        self.band_omega = np.zeros(n)  # the body-relative form's Ω of each particle's band (``update_band_rotation``)
        self.previous_dt = np.zeros(1)
        self.coupling = asm.CouplingMatrix(n)
        self.iterations = 0
        self.solver = build_viscous_solver(numerics, scratch, coupled=False)  # None where unused
        self.coupled_solver = build_viscous_solver(numerics, scratch, coupled=True)

    def begin(self, dt: float) -> None:
        """Before the step moves anything: the warm start of the implicit solve, then uⁿ kept in ``u_old``."""
        P = self.fields.particles
        if self.settings.implicit:
            self._warm_start(dt)
        self.u_old[:] = P.u
        self.v_old[:] = P.v

    def _warm_start(self, dt):
        """Leave in us, vs the last step's predictor increment u*ⁿ⁻¹ − uⁿ⁻¹ scaled by Δtⁿ/Δtⁿ⁻¹ (zero before the
        first step): the viscous solve then starts from uⁿ plus it, an O(Δt²) guess of u*ⁿ where uⁿ alone is
        O(Δt) off (docs/method.md, Implicit viscosity)."""
        previous = self.previous_dt[0]
        ratio = dt / previous if previous > 0.0 else 0.0
        for out, star, now in ((self.us, self.u_free, self.u_old), (self.vs, self.v_free, self.v_old)):
            np.subtract(star, now, out=out)
            out *= ratio

    def update_band_rotation(self, x, y, ahead=0.0):
        """Ω of each particle's band at x, y (``rigid.band_angular_velocity``), with the bodies placed ``ahead`` in
        time along their present motion: the bodies' Ωⁿ, lagged from the last projection, as the body-relative
        form's rotation term reads it."""
        F, B = self.fields, self.fields.bodies
        rigid.band_angular_velocity(x, y, F.box, self.roles.body_of, B.ref_x + ahead * B.u, B.ref_y + ahead * B.v,
                                    B.radius, B.semi_minor, B.angle + B.theta + ahead * B.omega, B.omega,
                                    self.band_omega)

    def explicit_force(self):
        """What ``ParticleFields.refresh`` needs to compute the explicit viscous force in its pass (None: implicit)."""
        if self.settings.implicit:
            return None
        P = self.fields.particles
        return self.band_omega, P.u, P.v, self.visc_x, self.visc_y

    def predict(self, px, py, dt: float) -> None:
        """Eq. (21) at the operator positions px, py; keeps the last Δt for the next warm start."""
        F, P, s = self.fields, self.fields.particles, self.settings
        if s.implicit:
            self._implicit(px, py, dt)
        else:
            integ.explicit_predictor(P.u, P.v, self.visc_x, self.visc_y, F.rho, F.gx_eff, F.gy_eff, P.phase,
                                     self.roles.wall_u, self.roles.wall_v, s.reynolds, dt, self.us, self.vs)
        self.previous_dt[0] = dt
        self.u_free[:] = self.us
        self.v_free[:] = self.vs

    def _assemble_coupling(self, px, py):
        """The stress and body-relative forms' coupling of the components (their 2×2 pair blocks); whether any."""
        F, P, s, R = self.fields, self.fields.particles, self.settings, self.roles
        C, K = F.pairs, self.coupling
        K.nnz = asm.coupling_row_pointers(C.first, C.count, C.neighbour, F.mu, s.mu_base, s.viscous_form, R.body_of,
                                         R.dirichlet, K.indptr)
        if not K.nnz:
            return False
        K.ensure(pv.grown_capacity(K.capacity, K.nnz))
        asm.assemble_coupling(px, py, F.box, C.first, C.count, C.neighbour, C.dwr, s.eta2, F.vol, F.mu, s.mu_base,
                             s.viscous_form, R.body_of, R.dirichlet, s.viscous_theta, P.u, P.v, K.indptr, K.indices,
                             K.xx, K.xy, K.yy, self.rhs_u, self.rhs_v)
        return True

    def _implicit(self, px, py, dt):
        """θ-method in the viscous term: (I − θ Δt/(Re ρ) L_μ) u* = (I + (1 − θ) Δt/(Re ρ) L_μ) uⁿ + Δt g
        (Eq. 21, implicit; θ = 1 backward Euler). In the stress form L_μ is the base viscosity's Laplacian on
        each component plus the excess viscosity's 2×2-block coupling of the components."""
        F, P, s, R = self.fields, self.fields.particles, self.settings, self.roles
        relative = s.viscous_form == op.VISCOUS_BODY_RELATIVE
        G = F.matrix(F.mu_base_field if s.stress_form else F.mu, px, py, body_relative=relative)
        C = F.pairs
        integ.viscous_system(G.data, G.indptr, G.indices, R.dirichlet, F.rho, F.vol, F.a_tr, s.reynolds, dt,
                             s.viscous_theta, P.u, P.v, F.gx_eff, F.gy_eff, P.u, P.v, px, py, R.wall_axis,
                             R.wall_plane, s.beta_max, self.rhs_u, self.rhs_v)
        if relative:
            asm.add_band_rotation(px, py, F.box, C.first, C.count, C.neighbour, C.dwr, s.eta2, F.vol, F.mu, s.mu_base,
                                 self.band_omega, R.body_of, R.dirichlet, self.rhs_u, self.rhs_v)
        coupled = (s.stress_form or relative) and self._assemble_coupling(px, py)
        self.us += P.u  # the warm start: uⁿ plus the increment ``_warm_start`` left in us, vs
        self.vs += P.v
        try:
            if coupled:
                K = self.coupling
                iterations, _ = self.coupled_solver.solve(G, (self.rhs_u, self.rhs_v), (self.us, self.vs),
                                                          (K.indptr, K.indices, K.xx, K.xy, K.yy))
            else:
                iterations, _ = self.solver.solve(G, (self.rhs_u, self.rhs_v), (self.us, self.vs))
        except SolverDidNotConverge as exc:
            raise SimulationUnstable(str(exc)) from None
        self.iterations = iterations
        if R.held.any():
            self._held_body_predictor(px, py, dt)

    def _held_body_predictor(self, px, py, dt):
        """A held body's unconstrained predictor, for its force diagnostic: with the viscous force that the θ-method
        exchanged with the fluid, at uⁿ + θ(u* − uⁿ), not at u* (which is θ = 1's alone; with θ < 1 the held body's
        force was not the reaction to the momentum the fluid received, and at θ = 0 not the explicit predictor's)."""
        F, P, s, R, B = self.fields, self.fields.particles, self.settings, self.roles, self.fields.bodies
        C = F.pairs
        wu, wv = self.us, self.vs
        theta = s.viscous_theta
        if theta != 1.0:
            wu, wv = self.rhs_u, self.rhs_v  # the system's right side, no longer needed after the solve
            for w, star, now in ((wu, self.us, P.u), (wv, self.vs, P.v)):
                np.subtract(star, now, out=w)
                w *= theta
                w += now
        pv.viscous_force(px, py, F.box, C.first, C.count, C.neighbour, C.dwr, s.eta2, F.vol, F.a_tr, F.mu, s.mu_base,
                         s.viscous_form, self.band_omega, R.body_of, wu, wv, R.wall_axis, R.wall_plane, s.beta_max,
                         self.visc_x, self.visc_y)
        for k in np.nonzero(R.held)[0]:
            idx = B.particles[B.start[k]:B.start[k + 1]]
            self.us[idx] = P.u[idx] + dt * (self.visc_x[idx] / (s.reynolds * F.rho[idx]) + F.gx_eff[idx])
            self.vs[idx] = P.v[idx] + dt * (self.visc_y[idx] / (s.reynolds * F.rho[idx]) + F.gy_eff[idx])

    def step_limit(self) -> float | None:
        """ρ_min h² Re/μ_max of Eq. (18), explicit only. In the stress and body-relative forms μ_max is the effective
        μ_b + (1 + 2/d)(μ_max − μ_b): the central pair form's diagonal is (d + 2)/d times the Laplacian form's for
        the same viscosity (the bodies' inner pairs are central in both)."""
        F, s = self.fields, self.settings
        if s.implicit:
            return None
        mu_max = float(F.mu.max())
        if s.viscous_form != op.VISCOUS_LAPLACIAN:
            mu_max = s.mu_base + (1.0 + 2.0 / op.DIM) * (mu_max - s.mu_base)
        return float(F.rho.min()) * s.h * s.h * s.reynolds / mu_max
