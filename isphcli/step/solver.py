"""One ISPH time step as the paper's sequence of stages (Eqs. 18 to 26), over preallocated structure-of-arrays
data: the momentum equation (Eq. 2) by a viscous predictor and a pressure projection that enforces Eq. (1).

``advance(dt)`` runs, in order: shifting at rⁿ (Eq. 20) and the predicted positions (Eq. 19), the fields there
(Eqs. 6, 17, 7, 8, 23), the viscous predictor (Eq. 21), the pressure projection (Eqs. 22 to 25), the rigid update
with near contact (Eqs. 9 to 12), the positions (Eq. 26) and the checks. Each stage owns its buffers and declares
its restart state (``STATE``) and what it rebuilds from the config (``SETUP``); the step's restart state is their
union. The only allocations in a step are the sparse-matrix wrappers and the Krylov solver's vectors.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..cases.builders import Setup
from ..config.models import CaseConfig
from ..particles import FLUID, WALL
from ..sph import integration as integ
from ..sph import pairs as pv
from ..sph import operators as op
from ..solvers.base import Scratch
from .checks import check_stability
from .fields import ParticleFields, ParticleRoles
from .near_contact import NearContact
from .projection import PressureProjection
from .rigid_update import RigidUpdate
from .sequence import StageSequence
from .settings import StepSettings
from .shifting import PredictedPositions
from .timer import PhaseTimer
from .viscous import ViscousPredictor


def limit_blas_threads() -> None:
    """Keep BLAS single-threaded: the step's parallelism is numba's (see isphcli/__init__.py)."""
    from threadpoolctl import threadpool_limits

    threadpool_limits(1, user_api="blas")


_GLIBC_M_MMAP_THRESHOLD = -3  # mallopt's parameter number in glibc's malloc.h
_OWN_MAPPING_ABOVE = 1 << 17  # bytes: glibc's initial threshold, kept fixed


def map_large_arrays() -> None:
    """Serve each allocation above 128 KiB (an array of 16,384 float64) from a memory mapping of its own, so that
    freeing it returns its memory to the system. glibc's malloc otherwise raises this threshold each time such a
    mapping is freed, up to 32 MiB, and serves the arrays below it from its heap, where a freed transient (the AMG
    set-up's, some the size of the matrix) stays resident until the heap's top is free: without this, the 3-D step's
    peak resident memory per added particle (ten Cate, d/Δx = 4 to 5) was 4,003 B instead of 3,758
    (docs/space3d.md, Memory of the step).
    Nothing is done where the C library has no ``mallopt`` (not glibc)."""
    import ctypes

    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    mallopt(_GLIBC_M_MMAP_THRESHOLD, _OWN_MAPPING_ABOVE)


@dataclass(frozen=True)
class StepSnapshot:
    """What a sample records of the step, copied: the bodies' hydrodynamic and contact forces, the smallest gaps
    since the sample window started, the solvers' statistics, the kinetic energy and the divergence."""

    body_fx: np.ndarray
    body_fy: np.ndarray
    body_torque: np.ndarray
    contact_fx: np.ndarray
    contact_fy: np.ndarray
    contact_torque: np.ndarray
    body_gap: np.ndarray
    body_wall_gap: np.ndarray
    pressure_iterations: int
    pressure_residual: float
    viscous_iterations: int
    kinetic_energy: float
    max_divergence: float
    mean_divergence: float
    contact_steps: int


class StepSolver(StageSequence):
    """The stages of one step, composed in order (``StageSequence.STAGES``)."""

    def __init__(self, config: CaseConfig, setup: Setup):
        limit_blas_threads()
        map_large_arrays()
        self.config = config
        self.settings = settings = StepSettings.from_config(config)
        self.particles = setup.particles
        self.bodies = setup.bodies
        self.box = setup.box.as_tuple()
        self.fluid_bounds = setup.fluid_bounds
        self.n = self.particles.count
        self.box_geometry = setup.box
        scratch = Scratch()  # the viscous and pressure solves run one after the other: one set of work vectors
        self.roles = ParticleRoles(setup)
        self.fields = ParticleFields(settings, setup, self.roles)
        self.positions = PredictedPositions(self.fields, self.roles)
        self.viscous = ViscousPredictor(self.fields, self.roles, config.numerics, scratch)
        self.projection = PressureProjection(self.fields, config.numerics, scratch)
        self.rigid = RigidUpdate(self.fields, self.roles, setup.box)
        self.contact = NearContact(self.fields, setup.walls)
        self.nl = self.fields.neighbours
        self.pairs = self.fields.pairs
        self.timer = PhaseTimer()

    # -- time step --------------------------------------------------------------------------------
    def max_speed(self) -> float:
        """|u|_max over the particles (the speed limit of ``time_step``)."""
        return integ.max_speed(self.particles.u, self.particles.v)

    def predict(self, dt: float):
        """The step up to the viscous predictor (Eqs. 20, 19, 6, 17, 7, 8, 23, 21): u* in ``viscous.us``, ``vs``;
        the particles' rⁿ, uⁿ are left as they are. Returns the positions where the step's operators are evaluated.
        Split from ``advance`` so that the two predictors can be compared from one state."""
        s, T, P, F = self.settings, self.timer, self.particles, self.fields
        self.viscous.begin(dt)
        T.start("neighbours")
        F.neighbours.update(P.x, P.y)
        T.start("shifting")
        self.positions.shift(dt)
        self.positions.predict(dt)
        px, py = (self.positions.xs, self.positions.ys) if s.use_predicted else (P.x, P.y)
        if s.viscous_form == op.VISCOUS_BODY_RELATIVE:
            self.viscous.update_band_rotation(px, py, dt if s.use_predicted else 0.0)
        T.start("neighbours")
        counted = F.neighbours.update(px, py, support_count=F.pairs.count)
        T.start("properties")
        F.refresh(px, py, viscous_force=self.viscous.explicit_force(), counted=counted)
        F.body_force()
        if s.incremental_pressure:
            self.projection.add_old_pressure_gradient(px, py)
        T.start("predictor")
        self.viscous.predict(px, py, dt)
        return px, py

    def advance(self, dt: float) -> None:
        """One step of Δt = ``dt`` from rⁿ, uⁿ, pⁿ to rⁿ⁺¹, uⁿ⁺¹, pⁿ⁺¹."""
        P, B, T, V = self.particles, self.bodies, self.timer, self.viscous
        px, py = self.predict(dt)
        if B.count:
            ref_x, ref_y = self.rigid.reference_points(dt)
            self.rigid.impose_held(px, py, ref_x, ref_y, V.us, V.vs)
        self.projection.project(px, py, V.us, V.vs, V.u_old, V.v_old, V.u_free, V.v_free, dt, T)
        T.start("rigid")
        if B.count:
            self.rigid.force_and_torque(px, py, ref_x, ref_y, V.u_old, V.v_old, dt)
            touching = self.contact.repel(dt, P.u, P.v)
            self.rigid.project(px, py, ref_x, ref_y, self.projection.rho_star)
            touching |= self.contact.constrain(dt, self.rigid.new_u, self.rigid.new_v, self.rigid.new_omega)
            if touching:
                self.contact.contact_steps[0] += 1
        T.start("positions")
        if self.settings.frozen:
            if B.count:
                self.rigid.set_body_velocities()
        else:
            integ.final_positions(P.x, P.y, V.u_old, V.v_old, P.u, P.v, self.positions.shift_x,
                                  self.positions.shift_y, P.phase, dt, self.box)
            if B.count:
                self.rigid.move_bodies(dt)
        T.start("checks")
        check_stability(self.fields, self.fluid_bounds, self.box_geometry)
        self.contact.check_no_overlap()
        T.stop()

    # -- diagnostics ------------------------------------------------------------------------------
    def reported_pressure(self) -> np.ndarray:
        """Total pressure: with the reduced gravity form the hydrostatic part ρ_f g·(r − r_top) is added back."""
        s, P = self.settings, self.particles
        x0, x1, y0, y1 = self.fluid_bounds
        out = P.p.copy()
        if s.reduce_x and s.gx != 0.0:
            out += s.rho_fluid * s.gx * (P.x - (x1 if s.gx < 0 else x0))
        if s.reduce_y and s.gy != 0.0:
            out += s.rho_fluid * s.gy * (P.y - (y1 if s.gy < 0 else y0))
        return out

    def kinetic_energy(self) -> float:
        P = self.particles
        moving = P.phase != WALL
        return float(0.5 * np.sum(self.fields.mass[moving] * (P.u[moving] ** 2 + P.v[moving] ** 2)))

    def divergence_max_mean(self) -> tuple[float, float]:
        """The largest and the mean |∇·u| over the fluid particles at rⁿ⁺¹, from one divergence pass. The
        neighbour list is brought up to date at rⁿ⁺¹, as the next step's first stage does at the same positions,
        and the step's own pair cache is filled there: the next step fills it afresh at its operator positions
        before reading it, so the step's results do not depend on whether a sample was taken, and no second cache
        is held."""
        P, F, R = self.particles, self.fields, self.projection
        nl, C = F.neighbours, F.pairs
        nl.update(P.x, P.y)
        # ψ and ĉ at rⁿ⁺¹ go to the projection's work arrays, which its next assembly writes before reading
        C.fill(P.x, P.y, self.box, nl.start, nl.index, self.settings.h, F.colour, R.psi_star, R.kappa)
        div = R.div  # work array of the projection, rewritten before its next read
        pv.divergence(P.x, P.y, self.box, C.first, C.count, C.neighbour, C.dwr, F.vol, F.a_inv, P.u, P.v, div)
        fluid = P.phase == FLUID
        if not fluid.any():
            return 0.0, 0.0
        magnitude = np.abs(div[fluid])
        return float(np.max(magnitude)), float(np.mean(magnitude))

    def snapshot(self) -> StepSnapshot:
        """The diagnostics of the last step, copied; the gap minima include the present gaps. Leaves the step's
        state as it was (the running gap minima too: ``contact.start_window`` starts a new window)."""
        C, R = self.contact, self.rigid
        body_gap, wall_gap = C.window_minima()
        peak, mean = self.divergence_max_mean()
        return StepSnapshot(
            body_fx=R.body_fx.copy(), body_fy=R.body_fy.copy(), body_torque=R.body_torque.copy(),
            contact_fx=C.contact_fx.copy(), contact_fy=C.contact_fy.copy(), contact_torque=C.contact_torque.copy(),
            body_gap=np.where(np.isfinite(body_gap), body_gap, np.nan),
            body_wall_gap=np.where(np.isfinite(wall_gap), wall_gap, np.nan),
            pressure_iterations=int(self.projection.iterations), pressure_residual=float(self.projection.residual),
            viscous_iterations=int(self.viscous.iterations), kinetic_energy=self.kinetic_energy(),
            max_divergence=peak, mean_divergence=mean, contact_steps=int(C.contact_steps[0]))
