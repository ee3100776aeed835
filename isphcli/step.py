"""One ISPH time step in the paper's order (Eqs. 18 to 26), over preallocated structure-of-arrays data:
the momentum equation (Eq. 2) by a viscous predictor and a pressure projection that enforces Eq. (1).

``StepSolver`` owns every work array; ``advance(dt)`` performs: shifting (Eq. 20) at rⁿ, predicted
positions (Eq. 19), number density and colour (Eq. 6), correction tensor (Eq. 17), properties
(Eqs. 7, 8, 23), viscous predictor (Eq. 21, explicit or implicit), number-density update (Eqs. 22, 23),
pressure Poisson equation (Eq. 24), velocity correction (Eq. 25), rigid projection (Eqs. 9, 10, 11, 12) and the
trapezoidal position update (Eq. 26). The only allocations in a step are the sparse-matrix wrappers
and the Krylov solver's vectors; particle and pair arrays are reused.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections import defaultdict
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .cases.builders import Setup
from .config.models import (BodyForceLimit, BodyMass, CaseConfig, ContactModel, FluidMass, GravityForm,
                            LaplacianNormalisation, OperatorPositions, PressureProjection, ProjectionWeights, Scheme,
                            ViscousForm, ViscousIntegration)
from .particles import FLUID, SOLID, WALL
from .sph import assembly as asm
from .sph import operators as op
from .sph import pairs as pv
from .sph import contact, properties, rigid, shifting
from .sph import integration as integ
from .sph.kernels import QUINTIC_SUPPORT, lattice_number_density
from .sph.linear import CoupledStiffBlockCG, Scratch, SolverDidNotConverge, StiffBlockPairCG, SymmetricSolver
from .sph.neighbors import NeighborList


class SimulationUnstable(RuntimeError):
    pass


class PhaseTimer:
    def __init__(self):
        self.totals = defaultdict(float)
        self._t = None
        self._name = None

    def start(self, name):
        now = time.perf_counter()
        if self._name is not None:
            self.totals[self._name] += now - self._t
        self._name = name
        self._t = now

    def stop(self):
        self.start(None)
        self._name = None


def limit_blas_threads() -> None:
    """Keep BLAS single-threaded: the step's parallelism is numba's (see isphcli/__init__.py)."""
    from threadpoolctl import threadpool_limits

    threadpool_limits(1, user_api="blas")


CONTACT_NONE, CONTACT_REPULSION, CONTACT_LUBRICATION = 0, 1, 2
KEEP_APART_SWEEPS = 20  # an impulse can undo an earlier pair's constraint: sweep until none corrects, at most this
VISCOUS_FORMS = {ViscousForm.laplacian: op.VISCOUS_LAPLACIAN, ViscousForm.stress: op.VISCOUS_STRESS,
                 ViscousForm.body_relative: op.VISCOUS_BODY_RELATIVE}
CONTACT_MODELS = {ContactModel.none: CONTACT_NONE, ContactModel.repulsion: CONTACT_REPULSION,
                  ContactModel.lubrication: CONTACT_LUBRICATION}


def _step_acceleration(config: CaseConfig, gx: float, gy: float, reduced: bool) -> float:
    """|g| of the body-force limit √(h/|g|) in Eq. (18). 'full': the paper's |g|. 'acting': the largest body
    force per unit mass a particle feels, (1 − ρ_f/ρ_i⁰) g along the axes of the reduced form (zero on the
    fluid, |1 − 1/λ_ρ| g on a body; a blended density lies between) and g along a periodic axis."""
    if config.numerics.body_force_limit is BodyForceLimit.full:
        return math.hypot(gx, gy)
    factor = abs(1.0 - 1.0 / config.physics.density_ratio) if config.bodies else 0.0
    fx = factor if reduced and not config.domain.periodic_x else 1.0
    fy = factor if reduced and not config.domain.periodic_y else 1.0
    return math.hypot(fx * gx, fy * gy)


@dataclass(frozen=True)
class StepSettings:
    """The numerical and physical settings of a step, built once from the config (all dimensionless)."""

    h: float
    dx: float
    support: float  # the quintic kernel's reach 3h
    eta2: float  # η² of the Laplacian factor (Eq. 15)
    reynolds: float
    viscous_theta: float
    incremental_pressure: bool
    divergence_relaxation: float  # τ of numerics.divergence_relaxation; 0: Eq. (24) as written
    gx: float
    gy: float
    reduced_gravity: bool
    reduce_x: bool  # the reduced gravity form applies along x (a walled axis)
    reduce_y: bool
    rho_fluid: float
    rho_solid: float
    mu_fluid: float
    mu_solid: float
    scheme: int
    blend_density: bool
    cfl: float
    dt_max: float | None
    shift_coefficient: float
    implicit: bool
    use_predicted: bool
    mass_weights: bool
    body_mass: BodyMass
    lattice_fluid_mass: bool
    stress_form: bool
    viscous_form: int  # operators.VISCOUS_LAPLACIAN, VISCOUS_STRESS or VISCOUS_BODY_RELATIVE
    mu_base: float  # the stress form's base viscosity; its excess over it acts through the central pair form
    g_step: float  # acceleration of the body-force limit of Eq. (18)
    contact_model: int  # CONTACT_NONE, CONTACT_REPULSION or CONTACT_LUBRICATION
    contact_range: float
    particle_stiffness: float
    wall_stiffness: float
    lubrication_cutoff: float
    lubrication_min_gap: float
    no_overlap_gap: float  # the gap keep_apart keeps; 0: off
    beta_max: float
    max_speed: float
    by_moment: bool

    @classmethod
    def from_config(cls, config: CaseConfig) -> "StepSettings":
        num = config.numerics
        phys = config.physics
        contact = config.contact
        gx, gy = map(float, phys.gravity)
        reduced = phys.gravity_form is GravityForm.reduced
        return cls(
            h=num.h, dx=num.dx, support=QUINTIC_SUPPORT * num.h, eta2=op.eta_squared(num.h), reynolds=phys.reynolds,
            viscous_theta=float(num.viscous_theta),
            incremental_pressure=num.pressure_projection is PressureProjection.incremental,
            divergence_relaxation=num.divergence_relaxation or 0.0,
            gx=gx, gy=gy, reduced_gravity=reduced,
            reduce_x=reduced and not config.domain.periodic_x, reduce_y=reduced and not config.domain.periodic_y,
            rho_fluid=1.0, rho_solid=phys.density_ratio, mu_fluid=1.0, mu_solid=num.viscosity_ratio,
            scheme=properties.WHM if num.scheme is Scheme.WHM else properties.WAM, blend_density=num.blend_density,
            cfl=num.cfl, dt_max=num.dt_max, shift_coefficient=num.shifting,
            implicit=num.viscous is ViscousIntegration.implicit,
            use_predicted=num.operator_positions is OperatorPositions.predicted,
            mass_weights=num.projection_weights is ProjectionWeights.mass,
            body_mass=num.body_mass,
            lattice_fluid_mass=num.fluid_mass is FluidMass.lattice,
            stress_form=num.viscous_form is ViscousForm.stress, viscous_form=VISCOUS_FORMS[num.viscous_form],
            mu_base=min(1.0, num.viscosity_ratio),
            g_step=_step_acceleration(config, gx, gy, reduced),
            contact_model=CONTACT_MODELS[contact.model], contact_range=contact.range or 1.5 * num.dx,
            particle_stiffness=contact.particle_stiffness,
            wall_stiffness=(contact.wall_stiffness if contact.wall_stiffness is not None
                            else 2.0 * contact.particle_stiffness),
            lubrication_cutoff=contact.lubrication_cutoff or num.dx,
            lubrication_min_gap=contact.lubrication_min_gap or 0.01 * num.dx,
            no_overlap_gap=(contact.no_overlap_gap or 0.01 * num.dx) if contact.no_overlap else 0.0,
            beta_max=num.wall_extrapolation_limit, max_speed=num.max_speed,
            by_moment=num.laplacian_normalisation is LaplacianNormalisation.second_moment)


class StepSolver:
    # What a restart needs (``restart_state``): the particles, the bodies and the neighbour list as a whole, the
    # linear solvers' own state (``*_solver.checkpoint_state``), and the arrays below, which a step or the choice
    # of the next time step reads before it writes them: the pressure warm start, the ρ and μ of the last
    # step's positions (the time-step limits of Eq. 18), the running gap minima, the contact-step count, and the last
    # step's predictor input and output with its Δt (the viscous warm start).
    # Every other array is either rebuilt identically from the config at construction (SETUP_ARRAYS) or
    # overwritten in each step before it is read; tests/output/test_restart_state.py keeps the lists complete
    # and tests/studies/test_restart.py shows that they suffice for a bitwise restart.
    STATE_OWNERS = ("p", "bodies", "nl")
    STATE_ARRAYS = ("p_previous", "rho", "mu", "body_gap_min", "wall_gap_min", "contact_steps", "u_free", "v_free",
                    "u_old", "v_old", "previous_dt")
    SETUP_ARRAYS = ("colour", "material_density", "is_wall", "movable", "wall_u", "wall_v", "dirichlet", "wall_axis",
                    "wall_plane", "held", "all_bodies", "contact_wall_axis", "contact_wall_position",
                    "mu_base_field", "body_of", "mass", "body_volume_ratio", "body_mass", "body_inertia")

    def restart_state(self) -> dict[str, np.ndarray]:
        """The arrays of a restart, named ``owner.attribute`` (``solver.p_previous``, ``p.x``, ``nl.index``, …)."""
        out = {f"solver.{name}": getattr(self, name) for name in self.STATE_ARRAYS}
        for owner_name in self.STATE_OWNERS:
            owner = getattr(self, owner_name)
            items = ((f.name, getattr(owner, f.name)) for f in dataclasses.fields(owner)) \
                if dataclasses.is_dataclass(owner) else vars(owner).items()
            out.update({f"{owner_name}.{k}": v for k, v in items if isinstance(v, np.ndarray)})
        return out

    def __init__(self, config: CaseConfig, setup: Setup):
        limit_blas_threads()
        self.config = config
        num = config.numerics
        self.p = setup.particles
        self.bodies = setup.bodies
        self.box = setup.box.as_tuple()
        self.box_obj = setup.box
        self.walls = setup.walls
        self.fluid_bounds = setup.fluid_bounds
        n = self.p.count
        self.n = n
        self.s = StepSettings.from_config(config)

        self.nl = NeighborList(n, setup.box, self.s.support, num.neighbor_skin * self.s.h)
        f = lambda: np.zeros(n)  # noqa: E731
        self.xs, self.ys = f(), f()
        self.u_old, self.v_old, self.us, self.vs = f(), f(), f(), f()
        self.u_free, self.v_free = f(), f()
        self.psi, self.chat, self.vol, self.a_tr = f(), f(), f(), f()
        self.a_inv = np.zeros((n, 3))
        self.singular = np.zeros(n, np.bool_)
        self.mu, self.rho, self.rho_star, self.psi_star, self.kappa = f(), f(), f(), f(), f()
        self.visc_x, self.visc_y = f(), f()
        self.mu_base_field = np.full(n, self.s.mu_base)
        self.band_omega = np.zeros(n)  # the body-relative form's Ω of each particle's band (``update_band_rotation``)
        self.div, self.rhs, self.gpx, self.gpy = f(), f(), f(), f()
        # only the options that use them hold these (8 bytes per particle each)
        self.div_rhs = f() if self.s.divergence_relaxation > 0.0 else np.zeros(0)
        self.shift_x, self.shift_y = f(), f()
        self.gx_eff, self.gy_eff = f(), f()
        self.rhs_u, self.rhs_v = f(), f()
        self.colour = (self.p.phase == SOLID).astype(np.float64)
        self.material_density = self.p.rest_density.copy()
        self.is_wall = self.p.phase == WALL
        self.movable = self.p.phase == FLUID
        self.wall_u = np.where(self.is_wall, self.p.u, 0.0)
        self.wall_v = np.where(self.is_wall, self.p.v, 0.0)
        self.dirichlet = self.is_wall.copy()
        self.wall_axis = setup.wall_axis
        self.wall_plane = setup.wall_plane
        self.p_previous = np.zeros(n)
        self.p_increment = np.zeros(n if self.s.incremental_pressure else 0)
        self.previous_dt = np.zeros(1)  # the last step's Δt, for the viscous warm start
        b = self.bodies
        self.body_of = np.full(n, -1, np.int64)
        for k in range(b.count):
            self.body_of[b.particles[b.start[k]:b.start[k + 1]]] = k
        for k in range(b.count):
            if not b.free[k]:
                self.dirichlet[b.particles[b.start[k]:b.start[k + 1]]] = True
        self.body_fx = np.zeros(b.count)
        self.body_fy = np.zeros(b.count)
        self.body_torque = np.zeros(b.count)
        self.new_u = np.zeros(b.count)
        self.new_v = np.zeros(b.count)
        self.new_omega = np.zeros(b.count)
        self.held = ~b.free
        self.all_bodies = np.ones(b.count, np.bool_)
        self.contact_wall_axis = np.array([w[0] for w in self.walls], np.int64)
        self.contact_wall_position = np.array([w[1] for w in self.walls], np.float64)
        self.pair_gaps, self.pair_geom, self.wall_gaps, self.wall_geom = contact.empty_geometry(
            b.count, len(self.walls))
        # the gaps after a step, for the no-overlap check alone
        self.end_pair_gaps, self.end_pair_geom, self.end_wall_gaps, self.end_wall_geom = contact.empty_geometry(
            b.count, len(self.walls))
        self.body_phi = np.zeros(b.count)
        self.contact_fx = np.zeros(b.count)
        self.contact_fy = np.zeros(b.count)
        self.contact_torque = np.zeros(b.count)
        # the smallest gaps since the last sample (reset by the sampler) and the steps with a contact force
        self.body_gap_min = np.full(b.count, np.inf)
        self.wall_gap_min = np.full(b.count, np.inf)
        self.contact_steps = np.zeros(1, np.int64)
        self.pairs = pv.PairCache(n)
        self.coupling = asm.CouplingMatrix(n)
        self.mat_data = np.zeros(0)  # the values of the matrices over the pair cache (its indices and row pointers)

        scratch = Scratch()  # the viscous and pressure solves run one after the other: one set of work vectors
        self.pressure_solver = SymmetricSolver(num.pressure_solver.value, num.pressure_tolerance,
                                               num.pressure_max_iterations, singular=True, name="pressure",
                                               scratch=scratch)
        # measured on the SDD at D/Δx = 10: the diagonal preconditioner needs 14–15 iterations at
        # λ_μ = 100 and 1000 against 8 for AMG, but no set-up and a cheaper iteration (15–30 ms against 52)
        if num.viscous_preconditioner == "stiff_block":
            self.viscous_solver = StiffBlockPairCG(num.viscous_tolerance, num.viscous_max_iterations,
                                                   name="implicit viscous", scratch=scratch)
        else:
            self.viscous_solver = SymmetricSolver(
                "diagonal_cg" if num.viscous_preconditioner == "diagonal" else "cg", num.viscous_tolerance,
                num.viscous_max_iterations, singular=False, name="implicit viscous", scratch=scratch)
        self.coupled_solver = CoupledStiffBlockCG(num.viscous_tolerance, num.viscous_max_iterations,
                                                  name="implicit viscous (coupled)",
                                                  stiff=num.viscous_preconditioner == "stiff_block", scratch=scratch)
        self.timer = PhaseTimer()
        self.pressure_iterations = 0
        self.pressure_residual = 0.0
        self.viscous_iterations = 0
        self.singular_count = 0
        self.mass = np.zeros(n)
        self._initialise_mass()
        self.body_mass = np.array([np.sum(self.mass[b.particles[b.start[k]:b.start[k + 1]]]) for k in range(b.count)])
        self.body_inertia = np.array([np.sum(self.mass[idx] * (self.p.offset_x[idx] ** 2 + self.p.offset_y[idx] ** 2))
                                      for idx in (b.particles[b.start[k]:b.start[k + 1]] for k in range(b.count))])

    # -- set-up ---------------------------------------------------------------------------------
    def _initialise_mass(self):
        """m_i = ρ_i⁰/ψ_i⁰ (docs/method.md, Disc geometry); with body_mass 'geometric' each body's masses scaled
        to ρ_s A, with 'uniform' ρ_s A/N each; with fluid_mass 'lattice' the fluid's ρ_f/ψ_L (docs/method.md, Body
        mass, Fluid mass)."""
        self.nl.build(self.p.x, self.p.y, support_count=self.pairs.count)
        pv.number_density_and_colour(self.p.x, self.p.y, self.box, self.nl.start, self.nl.index, self.s.h,
                                     self.colour, self.psi, self.chat)
        self.mass[:] = self.p.rest_density / self.psi
        if self.s.lattice_fluid_mass:
            fluid = self.p.phase == FLUID
            self.mass[fluid] = self.p.rest_density[fluid] / lattice_number_density(self.s.dx, self.s.h)
        B = self.bodies
        # Σ 1/ψ_i⁰ of each body against its shape's area A: the discrete body's volume, hence its weight
        self.body_volume_ratio = np.array([np.sum(1.0 / self.psi[B.particles[B.start[b]:B.start[b + 1]]])
                                           for b in range(B.count)]) / B.area if B.count else np.zeros(0)
        if self.s.body_mass is BodyMass.geometric:
            for b in range(B.count):
                self.mass[B.particles[B.start[b]:B.start[b + 1]]] /= self.body_volume_ratio[b]
        elif self.s.body_mass is BodyMass.uniform:
            for b in range(B.count):
                idx = B.particles[B.start[b]:B.start[b + 1]]
                self.mass[idx] = self.p.rest_density[idx] * (B.area[b] / idx.shape[0])
        self.refresh_fields(self.p.x, self.p.y, counted=True)

    def refresh_fields(self, x, y, with_viscous_force=False, counted=False):
        """ψ, ĉ, V, a_i⁻¹, μ, ρ at the given positions (neighbour list must be valid there); optionally
        the explicit viscous force of the current velocities in the same pass as a_i. Fills the pair cache
        that the step's later passes at these positions use (``counted``: the neighbour list was just built
        at these positions and counted the support's pairs)."""
        C = self.pairs
        C.fill(x, y, self.box, self.nl.start, self.nl.index, self.s.h, self.colour, self.psi, self.chat, counted)
        np.divide(1.0, self.psi, out=self.vol)
        properties.blend_viscosity(self.chat, self.s.mu_solid, self.s.mu_fluid, self.s.scheme, self.mu)
        if with_viscous_force:
            pv.correction_tensor_and_viscous_force(x, y, self.box, C.first, C.count, C.neighbour, C.dwr, self.s.eta2,
                                                   self.vol, self.s.by_moment, self.a_inv, self.a_tr, self.singular,
                                                   self.mu, self.s.mu_base, self.s.viscous_form, self.band_omega,
                                                   self.body_of, self.p.u, self.p.v,
                                                   self.wall_axis, self.wall_plane, self.s.beta_max, self.visc_x,
                                                   self.visc_y)
        else:
            pv.correction_tensor(x, y, self.box, C.first, C.count, C.neighbour, C.dwr, self.s.eta2, self.vol,
                                 self.s.by_moment, self.a_inv, self.a_tr, self.singular)
        properties.density(self.mass, self.psi,
                           self.p.rest_density, self.chat, self.s.rho_solid, self.s.rho_fluid, self.s.scheme,
                           self.s.blend_density, self.rho)

    # -- time step --------------------------------------------------------------------------------
    def time_step(self) -> float:
        """Δt = ξ min(h/|u|_max, ρ_min h² Re/μ_max, √(h/|g|)) (Eq. 18); the viscous limit is dropped
        in implicit mode (where nothing else limits the step, the fluid's own viscous limit with μ_f stands in). In
        the stress form μ_max is the effective μ_b + (1 + 2/d)(μ_max − μ_b): the central
        pair form's diagonal is (d + 2)/d times the Laplacian form's for the same viscosity."""
        limits = []
        umax = integ.max_speed(self.p.u, self.p.v)
        if umax > 0:
            limits.append(self.s.h / umax)
        if self.s.g_step > 0:
            limits.append(math.sqrt(self.s.h / self.s.g_step))
        contact_limit = self._contact_step_limit()
        if contact_limit is not None:
            limits.append(contact_limit)
        if not self.s.implicit:
            rho_min = float(self.rho.min())
            mu_max = float(self.mu.max())
            if self.s.viscous_form != op.VISCOUS_LAPLACIAN:  # the bodies' inner pairs are central in both
                mu_max = self.s.mu_base + (1.0 + 2.0 / op.DIM) * (mu_max - self.s.mu_base)
            limits.append(rho_min * self.s.h * self.s.h * self.s.reynolds / mu_max)
        elif not limits:
            # nothing moves and nothing drives (a fluid at rest without body force): the implicit step is
            # limited by the fluid's own diffusion time, not by the body's penalty viscosity
            limits.append(float(self.rho.min()) * self.s.h * self.s.h * self.s.reynolds / self.s.mu_fluid)
        dt = self.s.cfl * min(limits)
        if self.s.dt_max is not None:
            dt = min(dt, self.s.dt_max)
        return dt

    def _build_matrix(self, kappa, x, y, body_relative=False):
        """The graph Laplacian of κ over the pair cache, at the positions x, y of the last ``refresh_fields``;
        ``body_relative``: of the body-relative form's pair viscosities instead (κ = μ)."""
        C = self.pairs
        nnz = C.nnz
        capacity = pv.grown_capacity(self.mat_data.shape[0], nnz)
        if capacity != self.mat_data.shape[0]:
            self.mat_data = np.zeros(capacity)
        if body_relative:
            asm.assemble_laplacian_matrix(x, y, self.box, C.first, C.count, C.neighbour, C.dwr, self.s.eta2, self.vol,
                                          kappa, op.VISCOUS_BODY_RELATIVE, self.s.mu_base, self.body_of, self.mat_data)
        else:
            asm.assemble_laplacian_matrix(x, y, self.box, C.first, C.count, C.neighbour, C.dwr, self.s.eta2, self.vol,
                                          kappa, op.VISCOUS_LAPLACIAN, 0.0, self.body_of, self.mat_data)
        return sp.csr_matrix((self.mat_data[:nnz], C.neighbour[:nnz], C.indptr), shape=(self.n, self.n))

    def _place_bodies(self, ref_x, ref_y, theta, x, y):
        b = self.bodies
        if b.count:
            rigid.place_rigid(b.start, b.particles, self.p.offset_x, self.p.offset_y, ref_x, ref_y, theta,
                              self.box, x, y)

    def predict(self, dt: float):
        """The step up to the viscous predictor (Eqs. 19, 20, 6, 17, 7, 8, 23, 21): shifting at rⁿ, the predicted
        positions r*, the fields there and u* in ``us``, ``vs``; the particles' rⁿ, uⁿ are left as they are.
        Returns the positions where the step's operators are evaluated. Split from ``advance`` so that the two
        predictors can be compared from one state (tests/validation/test_implicit_viscosity.py)."""
        P = self.p
        B = self.bodies
        T = self.timer
        x, y, u, v = P.x, P.y, P.u, P.v
        if self.s.implicit:
            self._viscous_warm_start(dt)
        self.u_old[:] = u
        self.v_old[:] = v

        # Eq. (20) at rⁿ
        T.start("neighbours")
        self.nl.update(x, y)
        T.start("shifting")
        umax = integ.max_speed(u, v)
        if self.s.shift_coefficient > 0.0 and umax > 0.0:
            shifting.shifting_displacement(x, y, self.box, self.nl.start, self.nl.index, self.s.support, self.movable,
                                           self.s.shift_coefficient, umax, dt, self.shift_x, self.shift_y)
        else:
            self.shift_x[:] = 0.0
            self.shift_y[:] = 0.0

        # Eq. (19): predicted positions
        integ.predict_positions(x, y, u, v, self.shift_x, self.shift_y, P.phase, dt, self.box, self.xs, self.ys)
        if B.count:
            self._place_bodies(B.ref_x + dt * B.u, B.ref_y + dt * B.v, B.theta + dt * B.omega, self.xs, self.ys)
        px, py = (self.xs, self.ys) if self.s.use_predicted else (x, y)
        if self.s.viscous_form == op.VISCOUS_BODY_RELATIVE:
            self.update_band_rotation(px, py, dt if self.s.use_predicted else 0.0)

        T.start("neighbours")
        counted = self.nl.update(px, py, support_count=self.pairs.count)

        T.start("properties")
        self.refresh_fields(px, py, with_viscous_force=not self.s.implicit, counted=counted)
        if self.s.blend_density:
            properties.blend_density(self.chat, self.s.rho_solid, self.s.rho_fluid, self.s.scheme,
                                     self.material_density)
        integ.effective_gravity(self.material_density, self.s.gx, self.s.gy, self.s.rho_fluid, self.s.reduce_x,
                                self.s.reduce_y, self.gx_eff, self.gy_eff)
        if self.s.incremental_pressure:
            C = self.pairs
            pv.gradient(px, py, self.box, C.first, C.count, C.neighbour, C.dwr, self.vol, self.a_inv, P.p,
                        self.gpx, self.gpy)
            integ.add_pressure_acceleration(self.gpx, self.gpy, self.rho, P.phase, self.gx_eff, self.gy_eff)

        # Eq. (21): viscous predictor
        T.start("predictor")
        if self.s.implicit:
            self._implicit_predictor(px, py, dt)
        else:
            integ.explicit_predictor(u, v, self.visc_x, self.visc_y, self.rho, self.gx_eff, self.gy_eff, P.phase,
                                self.wall_u, self.wall_v, self.s.reynolds, dt, self.us, self.vs)
        return px, py

    def advance(self, dt: float) -> None:
        P = self.p
        B = self.bodies
        T = self.timer
        x, y, u, v = P.x, P.y, P.u, P.v
        px, py = self.predict(dt)
        self.previous_dt[0] = dt
        # held bodies enter the pressure solve with their prescribed velocity, like walls
        self.u_free[:] = self.us
        self.v_free[:] = self.vs
        if B.count:
            ref_x = B.ref_x + dt * B.u if self.s.use_predicted else B.ref_x
            ref_y = B.ref_y + dt * B.v if self.s.use_predicted else B.ref_y
            rigid.set_rigid_velocities(px, py, B.start, B.particles, ref_x, ref_y, self.box, B.prescribed_u,
                                       B.prescribed_v, B.prescribed_omega, self.held, self.us, self.vs)

        # Eqs. (22)–(23)
        T.start("pressure_assembly")
        C = self.pairs
        relaxed = self.s.divergence_relaxation > dt
        if relaxed:  # ∇·uⁿ too, for the relaxed right side (``_divergence_to_remove``), in the same pass
            pv.divergence_of_two(px, py, self.box, C.first, C.count, C.neighbour, C.dwr, self.vol, self.a_inv, self.us,
                                 self.vs, self.u_old, self.v_old, self.div, self.div_rhs)
        else:
            pv.divergence(px, py, self.box, C.first, C.count, C.neighbour, C.dwr, self.vol, self.a_inv, self.us,
                          self.vs, self.div)
        integ.update_number_density(self.psi, self.div, dt, self.psi_star)
        properties.density(self.mass, self.psi_star, P.rest_density, self.chat, self.s.rho_solid, self.s.rho_fluid,
                           self.s.scheme, self.s.blend_density, self.rho_star)
        np.divide(1.0, self.rho_star, out=self.kappa)
        G = self._build_matrix(self.kappa, px, py)
        integ.pressure_rhs(self._divergence_to_remove(dt) if relaxed else self.div, self.vol, self.a_tr, dt, self.rhs)

        # Eq. (24)
        T.start("pressure_solve")
        # warm start from the linear extrapolation 2pⁿ − pⁿ⁻¹ of the last two pressures; the increment's is
        # pⁿ − pⁿ⁻¹, the last increment
        incremental = self.s.incremental_pressure
        unknown = self.p_increment if incremental else P.p
        if incremental:
            np.subtract(P.p, self.p_previous, out=unknown)
            self.p_previous[:] = P.p
        else:
            np.multiply(P.p, 2.0, out=self.gpx)
            self.gpx -= self.p_previous
            self.p_previous[:] = P.p
            P.p[:] = self.gpx
        # the hierarchy's set-up is the step's memory peak; W'/r is not needed during it and costs less to recompute
        # than to hold (docs/method.md, Memory)
        setting_up = self.pressure_solver.sets_up_for(G)
        if setting_up:
            C.release_kernel_gradients()
        try:
            self.pressure_iterations, self.pressure_residual = self.pressure_solver.solve(G, self.rhs, unknown)
        except SolverDidNotConverge as exc:
            raise SimulationUnstable(str(exc)) from None
        finally:
            if setting_up:
                C.restore_kernel_gradients(px, py, self.box, self.s.h)
        if incremental:
            P.p += unknown

        # Eq. (25)
        T.start("correction")
        pv.gradient(px, py, self.box, C.first, C.count, C.neighbour, C.dwr, self.vol, self.a_inv, unknown,
                    self.gpx, self.gpy)
        integ.correct_velocity(self.u_free, self.v_free, self.gpx, self.gpy, self.rho_star, P.phase, dt, u, v)

        # Eqs. (9)–(12) and the body diagnostics
        T.start("rigid")
        if B.count:
            rigid.body_force_and_torque(px, py, self.mass, u, v, self.u_old, self.v_old, dt, B.start, B.particles,
                                        ref_x, ref_y, self.box, self.body_fx, self.body_fy, self.body_torque)
            touching = self._apply_contact(dt, u, v)
            weights = self.rho_star * self.vol if self.s.mass_weights else self.vol
            rigid.rigid_projection(px, py, u, v, weights, B.start, B.particles, ref_x, ref_y, self.box, B.free,
                                   B.translating,
                                   B.prescribed_u, B.prescribed_v, B.prescribed_omega,
                                   self.new_u, self.new_v, self.new_omega)
            if self.s.contact_model == CONTACT_LUBRICATION:
                touching |= self._apply_lubrication(dt)
            if self.s.no_overlap_gap > 0.0:
                touching |= self._keep_apart(dt)
            if touching:
                self.contact_steps[0] += 1

        # Eq. (26)
        T.start("positions")
        integ.final_positions(x, y, self.u_old, self.v_old, u, v, self.shift_x, self.shift_y, P.phase, dt, self.box)
        if B.count:
            B.ref_x += 0.5 * dt * (B.u + self.new_u)
            B.ref_y += 0.5 * dt * (B.v + self.new_v)
            B.theta += 0.5 * dt * (B.omega + self.new_omega)
            B.u[:] = self.new_u
            B.v[:] = self.new_v
            B.omega[:] = self.new_omega
            box = self.box_obj
            if box.periodic_x:
                B.ref_x[:] = box.lo_x + (B.ref_x - box.lo_x) % box.len_x
            if box.periodic_y:
                B.ref_y[:] = box.lo_y + (B.ref_y - box.lo_y) % box.len_y
            self._place_bodies(B.ref_x, B.ref_y, B.theta, x, y)
            rigid.set_rigid_velocities(x, y, B.start, B.particles, B.ref_x, B.ref_y, self.box, B.u, B.v, B.omega,
                                       self.all_bodies, u, v)
        T.start("checks")
        self._check(dt)
        if self.s.no_overlap_gap > 0.0 and B.count:
            self.check_no_overlap()
        T.stop()

    def _divergence_to_remove(self, dt):
        """With a relaxation time τ > Δt, the right side of Eq. (24): ∇·u* − (1 − Δt/τ) ∇·uⁿ, the step's own change
        in full and the divergence uⁿ already has at the rate 1/τ (docs/method.md, Divergence relaxation), from
        ``div`` and the ∇·uⁿ that ``divergence_of_two`` left in ``div_rhs``."""
        tau = self.s.divergence_relaxation
        np.multiply(self.div_rhs, dt / tau - 1.0, out=self.div_rhs)
        self.div_rhs += self.div
        return self.div_rhs

    def _implicit_predictor(self, px, py, dt):
        """θ-method in the viscous term: (I − θ Δt/(Re ρ) L_μ) u* = (I + (1 − θ) Δt/(Re ρ) L_μ) uⁿ + Δt g
        (Eq. 21, implicit; θ = 1 backward Euler). In the stress form L_μ is the base viscosity's Laplacian on
        each component plus the excess viscosity's 2×2-block coupling of the components."""
        P = self.p
        relative = self.s.viscous_form == op.VISCOUS_BODY_RELATIVE
        G = self._build_matrix(self.mu_base_field if self.s.stress_form else self.mu, px, py, body_relative=relative)
        C = self.pairs
        integ.viscous_system(G.data, G.indptr, G.indices, self.dirichlet, self.rho, self.vol, self.a_tr,
                             self.s.reynolds, dt, self.s.viscous_theta, P.u, P.v, self.gx_eff, self.gy_eff, P.u, P.v,
                             px, py, self.wall_axis, self.wall_plane, self.s.beta_max, self.rhs_u, self.rhs_v)
        if relative:
            asm.add_band_rotation(px, py, self.box, C.first, C.count, C.neighbour, C.dwr, self.s.eta2, self.vol,
                                  self.mu, self.s.mu_base, self.band_omega, self.body_of, self.dirichlet, self.rhs_u,
                                  self.rhs_v)
        coupled = False
        if self.s.stress_form or relative:
            C, K = self.pairs, self.coupling
            K.nnz = asm.coupling_row_pointers(C.first, C.count, C.neighbour, self.mu, self.s.mu_base,
                                              self.s.viscous_form, self.body_of, self.dirichlet, K.indptr)
            if K.nnz:
                coupled = True
                K.ensure(pv.grown_capacity(K.capacity, K.nnz))
                asm.assemble_coupling(px, py, self.box, C.first, C.count, C.neighbour, C.dwr, self.s.eta2, self.vol,
                                      self.mu, self.s.mu_base, self.s.viscous_form, self.body_of, self.dirichlet,
                                      self.s.viscous_theta, P.u, P.v, K.indptr, K.indices,
                                      K.xx, K.xy, K.yy, self.rhs_u, self.rhs_v)
        self.us += P.u  # the warm start: uⁿ plus the increment ``_viscous_warm_start`` left in us, vs
        self.vs += P.v
        try:
            if coupled:
                iterations, _ = self.coupled_solver.solve_pair(G, (K.indptr, K.indices, K.xx, K.xy, K.yy),
                                                               self.rhs_u, self.rhs_v, self.us, self.vs)
            else:
                iterations, _ = self.viscous_solver.solve_pair(G, self.rhs_u, self.rhs_v, self.us, self.vs)
        except SolverDidNotConverge as exc:
            raise SimulationUnstable(str(exc)) from None
        self.viscous_iterations = iterations
        if self.held.any():
            # the force diagnostic of a held body needs its unconstrained predictor, with the viscous force that
            # the θ-method exchanged with the fluid: at uⁿ + θ(u* − uⁿ), not at u* (which is θ = 1's alone; with
            # θ < 1 the held body's force was not the reaction to the momentum the fluid received, and at θ = 0
            # it was not the explicit predictor's)
            C = self.pairs
            wu, wv = self.us, self.vs
            theta = self.s.viscous_theta
            if theta != 1.0:
                wu, wv = self.rhs_u, self.rhs_v  # the system's right side, no longer needed after the solve
                for w, star, now in ((wu, self.us, P.u), (wv, self.vs, P.v)):
                    np.subtract(star, now, out=w)
                    w *= theta
                    w += now
            pv.viscous_force(px, py, self.box, C.first, C.count, C.neighbour, C.dwr, self.s.eta2, self.vol, self.a_tr,
                             self.mu, self.s.mu_base, self.s.viscous_form, self.band_omega, self.body_of, wu, wv,
                             self.wall_axis,
                             self.wall_plane, self.s.beta_max, self.visc_x, self.visc_y)
            B = self.bodies
            for k in np.nonzero(self.held)[0]:
                idx = B.particles[B.start[k]:B.start[k + 1]]
                self.us[idx] = P.u[idx] + dt * (self.visc_x[idx] / (self.s.reynolds * self.rho[idx]) + self.gx_eff[idx])
                self.vs[idx] = P.v[idx] + dt * (self.visc_y[idx] / (self.s.reynolds * self.rho[idx]) + self.gy_eff[idx])

    def update_band_rotation(self, x, y, ahead=0.0):
        """Ω of each particle's band at x, y (``rigid.band_angular_velocity``), with the bodies placed ``ahead`` in
        time along their present motion: the bodies' Ωⁿ, lagged from the last projection, as the body-relative
        form's rotation term reads it."""
        B = self.bodies
        rigid.band_angular_velocity(x, y, self.box, self.body_of, B.ref_x + ahead * B.u, B.ref_y + ahead * B.v,
                                    B.radius, B.semi_minor, B.angle + B.theta + ahead * B.omega, B.omega,
                                    self.band_omega)

    def _viscous_warm_start(self, dt):
        """Leave in us, vs the last step's predictor increment u*ⁿ⁻¹ − uⁿ⁻¹ scaled by Δtⁿ/Δtⁿ⁻¹ (zero before the
        first step): the viscous solve then starts from uⁿ plus it, an O(Δt²) guess of u*ⁿ where uⁿ alone is
        O(Δt) off. Measured on the SDD at D/Δx = 10 (λ_μ = 100, 40 steps): 10.0 iterations per step against
        12.8 from uⁿ, u* the same to the solve's tolerance (docs/method.md, Implicit viscosity)."""
        previous = self.previous_dt[0]
        ratio = dt / previous if previous > 0.0 else 0.0
        for out, star, now in ((self.us, self.u_free, self.u_old), (self.vs, self.v_free, self.v_old)):
            np.subtract(star, now, out=out)
            out *= ratio

    # -- near contact (docs/method.md, Near contact) ----------------------------------------------
    def update_contact_geometry(self) -> None:
        """Surface gaps, normals and contact points of every body pair and body–wall pair at the bodies'
        present placement; folds the gaps into the running minima of the diagnostics."""
        B = self.bodies
        if B.count == 0:
            return
        np.add(B.angle, B.theta, out=self.body_phi)
        contact.contact_geometry(B.ref_x, B.ref_y, B.radius, B.semi_minor, self.body_phi, self.box,
                                 self.contact_wall_axis, self.contact_wall_position, self.pair_gaps, self.pair_geom,
                                 self.wall_gaps, self.wall_geom)
        contact.smallest_gaps(B.count, self.pair_gaps, self.wall_gaps, self.body_gap_min, self.wall_gap_min)

    def _contact_step_limit(self) -> float | None:
        """√(M/k) of the repulsion's stiffest spring, k = dF/dg at zero gap (2c/(ε_P ζ) between bodies, 4c/(ε_W ζ)
        against a wall, whose mirror gap is 2g), when some surface gap is within ζ + h of its range: the
        repulsion is integrated explicitly. The lubrication resistance is implicit and sets no limit."""
        B = self.bodies
        if self.s.contact_model == CONTACT_NONE or B.count == 0:
            return None
        self.update_contact_geometry()
        zeta = self.s.contact_range
        margin = zeta + self.s.h
        k = 0.0
        if self.pair_gaps.size and self.pair_gaps.min() < margin:
            k = max(k, 2.0 * self.s.particle_stiffness / zeta)
        if self.wall_gaps.size and 2.0 * self.wall_gaps.min() < margin:
            k = max(k, 4.0 * self.s.wall_stiffness / zeta)
        if k <= 0.0:
            return None
        return math.sqrt(float(self.body_mass[B.translating].min() if B.translating.any()
                               else self.body_mass.min()) / k)

    def _apply_contact(self, dt, u, v):
        """The repulsion's momentum on the bodies' particles before the rigid projection
        (docs/method.md, Near contact)."""
        B = self.bodies
        self.contact_fx[:] = 0.0
        self.contact_fy[:] = 0.0
        self.contact_torque[:] = 0.0
        if B.count == 0:
            return False
        self.update_contact_geometry()  # for the gap diagnostics also without a contact model
        if self.s.contact_model == CONTACT_NONE:
            return False
        active = contact.repulsion(B.ref_x, B.ref_y, self.box, self.pair_gaps, self.pair_geom, self.wall_gaps,
                                   self.wall_geom, self.s.contact_range, self.s.particle_stiffness,
                                   self.s.wall_stiffness, self.contact_fx, self.contact_fy, self.contact_torque)
        if active:
            contact.apply_body_impulse(self.p.x, self.p.y, B.start, B.particles, B.ref_x, B.ref_y, self.box,
                                       self.body_mass, self.body_inertia, B.translating, B.free, self.contact_fx,
                                       self.contact_fy, self.contact_torque, dt, u, v)
        return active

    def _apply_lubrication(self, dt):
        """The unresolved lubrication force, implicitly, on the projected body velocities."""
        B = self.bodies
        return contact.lubrication(B.ref_x, B.ref_y, self.box, self.new_u, self.new_v, self.new_omega,
                                   self.body_mass, self.body_inertia, B.translating, B.free, self.pair_gaps,
                                   self.pair_geom, self.wall_gaps, self.wall_geom, self.s.lubrication_cutoff,
                                   self.s.lubrication_min_gap, self.s.mu_fluid / self.s.reynolds, dt,
                                   self.contact_fx, self.contact_fy, self.contact_torque)

    def _keep_apart(self, dt):
        """No overlap: the approach that would bring surfaces closer than the smallest gap is stopped."""
        B = self.bodies
        return contact.keep_apart(B.ref_x, B.ref_y, self.box, B.u, B.v, B.omega, self.new_u, self.new_v,
                                  self.new_omega, self.body_mass, self.body_inertia, B.translating, B.free,
                                  self.pair_gaps, self.pair_geom, self.wall_gaps, self.wall_geom,
                                  self.s.no_overlap_gap, dt, self.contact_fx, self.contact_fy, self.contact_torque,
                                  KEEP_APART_SWEEPS)

    def check_no_overlap(self) -> None:
        """Bodies never interpenetrate while ``contact.no_overlap`` holds: a body that overlaps another or a wall
        after the step (a held body driven into one, or an approach the constraint could not stop) ends the run,
        naming the bodies and the overlap. The gaps are computed afresh and left out of the gap diagnostics."""
        B = self.bodies
        np.add(B.angle, B.theta, out=self.body_phi)
        gaps, walls = self.end_pair_gaps, self.end_wall_gaps
        contact.contact_geometry(B.ref_x, B.ref_y, B.radius, B.semi_minor, self.body_phi, self.box,
                                 self.contact_wall_axis, self.contact_wall_position, gaps, self.end_pair_geom,
                                 walls, self.end_wall_geom)
        touching = -1e-6 * self.s.dx  # surfaces that touch to round-off do not overlap
        if gaps.size and gaps.min() < touching:
            k = int(np.argmin(gaps))
            i, j = [(i, j) for i in range(B.count) for j in range(i + 1, B.count)][k]  # the order of the gaps
            raise SimulationUnstable(
                f"bodies {B.names[i]} and {B.names[j]} overlap by {-gaps[k]:.4g} (contact.no_overlap keeps "
                f"{self.s.no_overlap_gap:.4g} between surfaces; a held body cannot be stopped)")
        if walls.size and walls.min() < touching:
            b, w = np.unravel_index(int(np.argmin(walls)), walls.shape)
            axis, position = self.walls[w]
            raise SimulationUnstable(
                f"body {B.names[b]} overlaps the wall {'xy'[axis]} = {position:g} by {-walls[b, w]:.4g} "
                f"(contact.no_overlap keeps {self.s.no_overlap_gap:.4g}; a held body cannot be stopped)")

    def _check(self, dt):
        P = self.p
        if not (integ.all_finite(P.u) and integ.all_finite(P.v) and integ.all_finite(P.x) and integ.all_finite(P.y)):
            raise SimulationUnstable("non-finite velocity or position (NaN/inf)")
        x0, x1, y0, y1 = self.fluid_bounds
        tol = 0.5 * self.s.dx
        n = integ.count_escaped(P.x, P.y, P.phase, x0 - tol, x1 + tol, y0 - tol, y1 + tol,
                           self.box_obj.periodic_x, self.box_obj.periodic_y)
        if n:
            raise SimulationUnstable(f"{n} particles left the fluid domain through a wall")
        B = self.bodies
        for k in range(B.count):
            speed = math.hypot(B.u[k], B.v[k])
            surface = abs(B.omega[k]) * B.radius[k]
            if max(speed, surface) > self.s.max_speed:
                raise SimulationUnstable(
                    f"body {B.names[k]} runs away: speed {speed:.4g}, surface speed |Ω|R {surface:.4g} exceed "
                    f"numerics.max_speed = {self.s.max_speed:g}")
        umax = integ.max_speed(P.u, P.v)
        if umax > self.s.max_speed:
            raise SimulationUnstable(f"a particle's speed {umax:.4g} exceeds numerics.max_speed = {self.s.max_speed:g}")

    # -- diagnostics ------------------------------------------------------------------------------
    def reported_pressure(self) -> np.ndarray:
        """Total pressure: with the reduced gravity form the hydrostatic part ρ_f g·(r − r_top) is added back."""
        P = self.p
        x0, x1, y0, y1 = self.fluid_bounds
        out = P.p.copy()
        if self.s.reduce_x and self.s.gx != 0.0:
            out += self.s.rho_fluid * self.s.gx * (P.x - (x1 if self.s.gx < 0 else x0))
        if self.s.reduce_y and self.s.gy != 0.0:
            out += self.s.rho_fluid * self.s.gy * (P.y - (y1 if self.s.gy < 0 else y0))
        return out

    def kinetic_energy(self) -> float:
        P = self.p
        m = P.phase != WALL
        return float(0.5 * np.sum(self.mass[m] * (P.u[m] ** 2 + P.v[m] ** 2)))

    def max_divergence(self) -> float:
        return self.divergence_max_mean()[0]

    def divergence_max_mean(self) -> tuple[float, float]:
        """The largest and the mean |∇·u| over the fluid particles, from one divergence pass."""
        P = self.p
        self.nl.update(P.x, P.y)
        pv.divergence_at(P.x, P.y, self.box, self.nl.start, self.nl.index, self.s.h, self.vol, self.a_inv, P.u, P.v,
                         self.div)
        m = P.phase == FLUID
        if not m.any():
            return 0.0, 0.0
        d = np.abs(self.div[m])
        return float(np.max(d)), float(np.mean(d))
