"""Stage 3 in 3-D, the viscous predictor (Eq. 21) in the Laplacian form, explicit or implicit (θ-method), and the
viscous limit of the time step (Eq. 18): 2-D's ``step/viscous.py`` without the stress and body-relative forms,
whose implicit matrices (the excess viscosity's coupling blocks, the band rotation's right side) do not exist in
3-D (docs/space3d.md, The 3-D time step)."""

from __future__ import annotations

import numpy as np

from ...solvers.base import Scratch, SolverDidNotConverge
from ...solvers.factory import build_viscous_solver
from ...sph.operators import VISCOUS_LAPLACIAN
from ...sph.space3d import assembly as asm3
from ...sph.space3d import integration as integ3
from ...sph.space3d import pairs as pv3
from ..errors import SimulationUnstable
from .fields import ParticleFields3, ParticleRoles3


class ViscousPredictor3:
    """u* in ``us``, ``vs``, ``ws`` (Eq. 21); ``u_free``, ``v_free``, ``w_free`` keep it before the held bodies'
    velocities are imposed."""

    SETUP = ()
    # the last step's predictor input uⁿ⁻¹ (``u_old``) and output u*ⁿ⁻¹ (``u_free``) with its Δt: the warm start
    STATE = ("u_free", "v_free", "w_free", "u_old", "v_old", "w_old", "previous_dt")

    def __init__(self, fields: ParticleFields3, roles: ParticleRoles3, numerics, scratch: Scratch):
        self.fields = fields
        self.roles = roles
        self.settings = fields.settings
        n = fields.count
        self.u_old, self.v_old, self.w_old = np.zeros(n), np.zeros(n), np.zeros(n)
        self.us, self.vs, self.ws = np.zeros(n), np.zeros(n), np.zeros(n)
        self.u_free, self.v_free, self.w_free = np.zeros(n), np.zeros(n), np.zeros(n)
        self.visc_x, self.visc_y, self.visc_z = np.zeros(n), np.zeros(n), np.zeros(n)
        self.rhs_u, self.rhs_v, self.rhs_w = np.zeros(n), np.zeros(n), np.zeros(n)
        # the viscous pass's band Ω, read by the body-relative form alone: zero in the Laplacian form
        self.band_omega = np.zeros((n, 3))
        self.previous_dt = np.zeros(1)
        self.iterations = 0
        self.solver = build_viscous_solver(numerics, scratch, coupled=False)  # None where explicit
        self.coupled_solver = None

    def begin(self, dt: float) -> None:
        """Before the step moves anything: the warm start of the implicit solve, then uⁿ kept in ``u_old``."""
        P = self.fields.particles
        if self.settings.implicit:
            self._warm_start(dt)
        self.u_old[:] = P.u
        self.v_old[:] = P.v
        self.w_old[:] = P.w

    def _warm_start(self, dt):
        """Leave in us, vs, ws the last step's increment u*ⁿ⁻¹ − uⁿ⁻¹ scaled by Δtⁿ/Δtⁿ⁻¹ (zero before the first
        step), the O(Δt²) guess of 2-D's ``ViscousPredictor._warm_start``."""
        previous = self.previous_dt[0]
        ratio = dt / previous if previous > 0.0 else 0.0
        for out, star, now in ((self.us, self.u_free, self.u_old), (self.vs, self.v_free, self.v_old),
                               (self.ws, self.w_free, self.w_old)):
            np.subtract(star, now, out=out)
            out *= ratio

    def explicit_force(self, px, py, pz) -> None:
        """The viscous force of Eqs. (14), (15) at the operator positions into ``visc_x``, ``visc_y``, ``visc_z``
        (a pass of its own: 3-D has no fused correction-tensor-and-force pass)."""
        F, P, s, R = self.fields, self.fields.particles, self.settings, self.roles
        C = F.pairs
        pv3.viscous_force(px, py, pz, F.box, C.first, C.count, C.neighbour, C.dwr, s.eta2, F.vol, F.a_tr, F.mu,
                          s.mu_fluid, VISCOUS_LAPLACIAN, self.band_omega, R.body_of, P.u, P.v, P.w, R.wall_axis,
                          R.wall_plane, s.beta_max, self.visc_x, self.visc_y, self.visc_z)

    def predict(self, px, py, pz, dt: float) -> None:
        """Eq. (21) at the operator positions; keeps the last Δt for the next warm start."""
        F, P, s = self.fields, self.fields.particles, self.settings
        if s.implicit:
            self._implicit(px, py, pz, dt)
        else:
            self.explicit_force(px, py, pz)
            integ3.explicit_predictor(P.u, P.v, P.w, self.visc_x, self.visc_y, self.visc_z, F.rho, F.gx_eff,
                                      F.gy_eff, F.gz_eff, P.phase, s.reynolds, dt, self.us, self.vs, self.ws)
        self.previous_dt[0] = dt
        self.u_free[:] = self.us
        self.v_free[:] = self.vs
        self.w_free[:] = self.ws

    def _implicit(self, px, py, pz, dt):
        """θ-method in the viscous term, (I − θ Δt/(Re ρ) L_μ) u* = (I + (1 − θ) Δt/(Re ρ) L_μ) uⁿ + Δt g (Eq. 21),
        by ``space3d.assembly.viscous_system``: walls (and held bodies) as Dirichlet rows, the fluid's wall
        neighbours extrapolated. The solver of the config's numerics solves each component in turn."""
        F, P, s, R = self.fields, self.fields.particles, self.settings, self.roles
        G = F.matrix(F.mu, px, py, pz)
        asm3.viscous_system(G.data, G.indptr, G.indices, R.dirichlet, F.rho, F.vol, F.a_tr, s.reynolds, dt,
                            s.viscous_theta, P.u, P.v, P.w, F.gx_eff, F.gy_eff, F.gz_eff, px, py, pz, R.wall_axis,
                            R.wall_plane, s.beta_max, self.rhs_u, self.rhs_v, self.rhs_w)
        self.us += P.u  # the warm start: uⁿ plus the increment ``_warm_start`` left in us, vs, ws
        self.vs += P.v
        self.ws += P.w
        iterations = 0
        try:
            for rhs, unknown in ((self.rhs_u, self.us), (self.rhs_v, self.vs), (self.rhs_w, self.ws)):
                iterations += self.solver.solve(G, (rhs,), (unknown,)).iterations
        except SolverDidNotConverge as exc:
            raise SimulationUnstable(str(exc)) from None
        self.iterations = iterations

    def step_limit(self) -> float | None:
        """ρ_min h² Re/μ_max of Eq. (18), explicit only."""
        F, s = self.fields, self.settings
        if s.implicit:
            return None
        return float(F.rho.min()) * s.h * s.h * s.reynolds / float(F.mu.max())
