"""One 3-D ISPH time step: the 2-D ``StepSolver``'s stages (``StageSequence.STAGES``) in their 3-D dimension,
run by ``advance`` in the same order (Eqs. 18 to 26): shifting at rⁿ (Eq. 20) and the predicted positions
(Eq. 19), the fields there (Eqs. 6, 17, 7, 8, 23), the viscous predictor (Eq. 21), the pressure projection
(Eqs. 22 to 25), the rigid update (Eqs. 9 to 12) with near contact against the walls, the positions (Eq. 26) and the
checks. The only allocations in a step are the sparse-matrix wrappers, the Krylov solvers' vectors and a few
per-body temporaries (docs/space3d.md, The 3-D time step)."""

from __future__ import annotations


import numpy as np

from ...cases.space3d import Setup3
from ...config.models import Contact, Numerics
from ...particles import FLUID, WALL
from ...solvers.base import Scratch
from ...sph.space3d import integration as integ3
from ..sequence import StageSequence
from ..solver import limit_blas_threads, map_large_arrays
from ..timer import PhaseTimer
from .checks import check_stability
from .fields import ParticleFields3, ParticleRoles3
from .near_contact import NearContact3
from .projection import PressureProjection3
from .rigid_update import RigidUpdate3
from .settings import StepSettings3, default_numerics
from .shifting import PredictedPositions3
from .state import from_setup
from .viscous import ViscousPredictor3


class StepSolver3(StageSequence):
    """The stages of one 3-D step, composed in the order of ``STAGES``: a closed box (``cases.space3d.Setup3``)
    with free spheres, ρ_f = μ_f = 1, lengths in the sphere's diameter; ``contact`` the config's near-contact
    section (None: no contact model and no no-overlap constraint)."""

    def __init__(self, setup: Setup3, reynolds: float, density_ratio: float = 1.0, gravity=(0.0, 0.0, -1.0),
                 reduced_gravity: bool = True, numerics: Numerics | None = None, contact: Contact | None = None):
        limit_blas_threads()
        map_large_arrays()
        numerics = default_numerics() if numerics is None else numerics
        self.numerics = numerics
        self.settings = settings = StepSettings3.build(setup, numerics, reynolds, density_ratio, gravity,
                                                       reduced_gravity, contact)
        self.setup = setup
        self.particles, self.bodies = from_setup(setup, density_ratio)
        self.box = setup.box.as_tuple()
        self.n = self.particles.count
        # the fluid box widened by Δx/2, beyond which a particle has left through a wall (2-D's tolerance)
        self.fluid_lo = np.full(3, -0.5 * setup.dx)
        self.fluid_hi = np.asarray(setup.fluid_box, np.float64) + 0.5 * setup.dx
        scratch = Scratch()  # the viscous and pressure solves run one after the other: one set of work vectors
        self.roles = ParticleRoles3(setup, self.particles, self.bodies)
        self.fields = ParticleFields3(settings, setup, self.particles, self.bodies, self.roles)
        self.positions = PredictedPositions3(self.fields, self.roles)
        self.viscous = ViscousPredictor3(self.fields, self.roles, numerics, scratch)
        self.projection = PressureProjection3(self.fields, numerics, scratch)
        self.rigid = RigidUpdate3(self.fields, self.roles, self.positions)
        self.contact = NearContact3(self.fields, setup.fluid_box)
        self.nl = self.fields.neighbours
        self.pairs = self.fields.pairs
        self.timer = PhaseTimer()

    # -- time step --------------------------------------------------------------------------------
    def max_speed(self) -> float:
        """|u|_max over the particles (the speed limit of ``StageSequence.time_step``)."""
        P = self.particles
        return integ3.max_speed(P.u, P.v, P.w)

    def predict(self, dt: float):
        """The step up to the viscous predictor (Eqs. 20, 19, 6, 17, 7, 8, 23, 21): u* in ``viscous.us``, ``vs``,
        ``ws``. Returns the positions where the step's operators are evaluated."""
        s, T, P, F = self.settings, self.timer, self.particles, self.fields
        self.viscous.begin(dt)
        T.start("neighbours")
        F.neighbours.update(P.x, P.y, P.z)
        T.start("shifting")
        self.positions.shift(dt)
        self.positions.predict(dt)
        X = self.positions
        px, py, pz = (X.xs, X.ys, X.zs) if s.use_predicted else (P.x, P.y, P.z)
        T.start("neighbours")
        counted = F.neighbours.update(px, py, pz, support_count=F.pairs.count)
        T.start("properties")
        F.refresh(px, py, pz, counted=counted)
        F.body_force()
        T.start("predictor")
        self.viscous.predict(px, py, pz, dt)
        return px, py, pz

    def advance(self, dt: float) -> None:
        """One step of Δt = ``dt`` from rⁿ, uⁿ, pⁿ to rⁿ⁺¹, uⁿ⁺¹, pⁿ⁺¹, in the 2-D ``StepSolver.advance``'s order."""
        P, B, T, V = self.particles, self.bodies, self.timer, self.viscous
        px, py, pz = self.predict(dt)
        if B.count:
            ref = self.rigid.reference_points(dt)
            self.rigid.impose_held(px, py, pz, ref, V.us, V.vs, V.ws)
        self.projection.project(px, py, pz, V.us, V.vs, V.ws, V.u_free, V.v_free, V.w_free, dt, T)
        T.start("rigid")
        if B.count:
            self.rigid.force_and_torque(px, py, pz, ref, V.u_old, V.v_old, V.w_old, dt)
            touching = self.contact.repel(dt, P.u, P.v, P.w)
            self.rigid.project(px, py, pz, ref, self.projection.rho_star)
            touching |= self.contact.constrain(dt, self.rigid.new_velocity)
            if touching:
                self.contact.contact_steps[0] += 1
        T.start("positions")
        X = self.positions
        integ3.final_positions(P.x, P.y, P.z, V.u_old, V.v_old, V.w_old, P.u, P.v, P.w, X.shift_x, X.shift_y,
                               X.shift_z, P.phase, dt, self.box)
        if B.count:
            self.rigid.move_bodies(dt)
        T.start("checks")
        check_stability(self.fields, self.fluid_lo, self.fluid_hi)
        self.contact.check_no_overlap()
        T.stop()

    # -- diagnostics ------------------------------------------------------------------------------
    def reported_pressure(self) -> np.ndarray:
        """Total pressure: with the reduced gravity form the hydrostatic part ρ_f g·(r − r_top) is added back,
        r_top the fluid box's face that g points away from (2-D's ``StepSolver.reported_pressure``)."""
        s, P = self.settings, self.particles
        out = P.p.copy()
        if s.reduced_gravity:
            for g, r, top in ((s.gx, P.x, self.setup.fluid_box[0]), (s.gy, P.y, self.setup.fluid_box[1]),
                              (s.gz, P.z, self.setup.fluid_box[2])):
                if g != 0.0:
                    out += s.rho_fluid * g * (r - (top if g < 0 else 0.0))
        return out

    def kinetic_energy(self) -> float:
        P = self.particles
        moving = P.phase != WALL
        return float(0.5 * np.sum(self.fields.mass[moving] * (P.u[moving] ** 2 + P.v[moving] ** 2
                                                                 + P.w[moving] ** 2)))

    def fluid_speed_max(self) -> float:
        P = self.particles
        fluid = P.phase == FLUID
        return float(np.sqrt(np.max(P.u[fluid] ** 2 + P.v[fluid] ** 2 + P.w[fluid] ** 2))) if fluid.any() else 0.0
