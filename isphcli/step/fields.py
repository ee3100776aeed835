"""Stage 1, properties and colour: the neighbour list, the pair cache and the fields every later stage reads at
the step's operator positions: number density and colour (Eq. 6), the correction tensor (Eq. 17), viscosity and
density (Eqs. 7, 8, 23), the effective body force, and the particles' masses, set once (docs/method.md, Disc
geometry, Body mass, Fluid mass). ``ParticleRoles`` says which particle is what: wall, movable fluid, held."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..cases.builders import Setup
from ..config.models import BodyMass
from ..particles import FLUID, SOLID, WALL
from ..sph import integration as integ
from ..sph import operators as op
from ..sph import assembly as asm
from ..sph import pairs as pv
from ..sph import properties
from ..sph.kernels import lattice_number_density
from ..sph.neighbors import NeighborList
from .settings import StepSettings


def set_masses(mass, rest_density, psi, fluid, fluid_number_density, body_mass, members, body_size):
    """m_i = ρ_i⁰/ψ_i⁰ into ``mass`` (docs/method.md, Disc geometry), the fluid's ρ_f/ψ_L where
    ``fluid_number_density`` ψ_L is given (fluid_mass 'lattice'), and each body's masses by ``body_mass``: with
    'geometric' scaled to ρ_s times its shape's size (area in 2-D, volume in 3-D; ``body_size``), with 'uniform'
    ρ_s size/N each (docs/method.md, Body mass, Fluid mass). Returns each body's Σ 1/ψ_i⁰ over its size: the
    discrete body's volume against the shape's, hence its weight. Either dimension's."""
    mass[:] = rest_density / psi
    if fluid_number_density is not None:
        mass[fluid] = rest_density[fluid] / fluid_number_density
    ratio = (np.array([np.sum(1.0 / psi[idx]) for idx in members]) / body_size if members else np.zeros(0))
    if body_mass is BodyMass.geometric:
        for k, idx in enumerate(members):
            mass[idx] /= ratio[k]
    elif body_mass is BodyMass.uniform:
        for k, idx in enumerate(members):
            mass[idx] = rest_density[idx] * (body_size[k] / idx.shape[0])
    return ratio


class ParticleRoles:
    """What each particle is, from the set-up alone: walls and their prescribed velocity, the fluid that shifting
    moves, the Dirichlet rows of the implicit solves (walls and held bodies), each particle's body."""

    SETUP = ("is_wall", "movable", "wall_u", "wall_v", "dirichlet", "wall_axis", "wall_plane", "held", "all_bodies",
             "body_of")
    STATE = ()

    def __init__(self, setup: Setup):
        particles, bodies = setup.particles, setup.bodies
        self.is_wall = particles.phase == WALL
        self.movable = particles.phase == FLUID
        self.wall_u = np.where(self.is_wall, particles.u, 0.0)
        self.wall_v = np.where(self.is_wall, particles.v, 0.0)
        self.dirichlet = self.is_wall.copy()
        self.wall_axis = setup.wall_axis
        self.wall_plane = setup.wall_plane
        self.body_of = np.full(particles.count, -1, np.int64)
        for k in range(bodies.count):
            members = bodies.particles[bodies.start[k]:bodies.start[k + 1]]
            self.body_of[members] = k
            if not bodies.free[k]:
                self.dirichlet[members] = True
        self.held = ~bodies.free
        self.all_bodies = np.ones(bodies.count, np.bool_)


class ParticleFields:
    """The fields at the operator positions of the step (``refresh``), over one neighbour list and pair cache."""

    SETUP = ("colour", "material_density", "mu_base_field", "mass", "body_volume_ratio", "body_mass", "body_inertia")
    # ρ and μ of the last step's positions: the time-step limits of Eq. (18) read them before the step refreshes them
    STATE = ("rho", "mu")

    def __init__(self, settings: StepSettings, setup: Setup, roles: ParticleRoles):
        self.settings = settings
        self.roles = roles
        self.particles = setup.particles
        self.bodies = setup.bodies
        self.box = setup.box.as_tuple()
        n = self.particles.count
        self.count = n
        self.neighbours = NeighborList(n, setup.box, settings.support, settings.neighbour_skin)
        self.pairs = pv.PairCache(n)
        self.psi, self.chat, self.vol, self.a_tr = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
        self.a_inv = np.zeros((n, 3))
        self.singular = np.zeros(n, np.bool_)
        self.mu, self.rho = np.zeros(n), np.zeros(n)
        self.gx_eff, self.gy_eff = np.zeros(n), np.zeros(n)
        self.colour = (self.particles.phase == SOLID).astype(np.float64)
        self.material_density = self.particles.rest_density.copy()
        self.mu_base_field = np.full(n, settings.mu_base)
        self.mat_data = np.zeros(0)  # the values of the matrices over the pair cache (its indices and row pointers)
        self.mass = np.zeros(n)
        self._initialise_mass()

    def _initialise_mass(self):
        """m_i = ρ_i⁰/ψ_i⁰ (docs/method.md, Disc geometry); with body_mass 'geometric' each body's masses scaled
        to ρ_s A, with 'uniform' ρ_s A/N each; with fluid_mass 'lattice' the fluid's ρ_f/ψ_L (docs/method.md, Body
        mass, Fluid mass). Then the fields at the initial positions."""
        s, P, B = self.settings, self.particles, self.bodies
        self.neighbours.build(P.x, P.y, support_count=self.pairs.count)
        pv.number_density_and_colour(P.x, P.y, self.box, self.neighbours.start, self.neighbours.index, s.h,
                                     self.colour, self.psi, self.chat)
        fluid_density = lattice_number_density(s.dx, s.h) if s.lattice_fluid_mass else None
        members = [B.particles[B.start[k]:B.start[k + 1]] for k in range(B.count)]
        self.body_volume_ratio = set_masses(self.mass, P.rest_density, self.psi, P.phase == FLUID, fluid_density,
                                            s.body_mass, members, B.area)
        self.body_mass = np.array([np.sum(self.mass[idx]) for idx in members])
        self.body_inertia = np.array([np.sum(self.mass[idx] * (P.offset_x[idx] ** 2 + P.offset_y[idx] ** 2))
                                      for idx in members])
        self.refresh(P.x, P.y, counted=True)

    def refresh(self, x, y, viscous_force=None, counted=False):
        """ψ, ĉ, V, a_i⁻¹, μ, ρ at x, y (the neighbour list valid there), filling the pair cache that the step's
        later passes at these positions use (``counted``: the neighbour list was just built at these positions and
        counted the support's pairs). ``viscous_force``: (band Ω, u, v, out_x, out_y), the explicit viscous force
        in the same pass as a_i."""
        s, C, nl = self.settings, self.pairs, self.neighbours
        C.fill(x, y, self.box, nl.start, nl.index, s.h, self.colour, self.psi, self.chat, counted)
        np.divide(1.0, self.psi, out=self.vol)
        properties.blend_viscosity(self.chat, s.mu_solid, s.mu_fluid, s.scheme, self.mu)
        if viscous_force is not None:
            band_omega, u, v, force_x, force_y = viscous_force
            pv.correction_tensor_and_viscous_force(x, y, self.box, C.first, C.count, C.neighbour, C.dwr, s.eta2,
                                                   self.vol, s.by_moment, self.a_inv, self.a_tr, self.singular,
                                                   self.mu, s.mu_base, s.viscous_form, band_omega, self.roles.body_of,
                                                   u, v, self.roles.wall_axis, self.roles.wall_plane, s.beta_max,
                                                   force_x, force_y)
        else:
            pv.correction_tensor(x, y, self.box, C.first, C.count, C.neighbour, C.dwr, s.eta2, self.vol,
                                 s.by_moment, self.a_inv, self.a_tr, self.singular)
        properties.density(self.mass, self.psi, self.particles.rest_density, self.chat, s.rho_solid, s.rho_fluid,
                           s.scheme, s.blend_density, self.rho)

    def body_force(self):
        """The body force per unit mass of each particle at this step's colour (the reduced or full form)."""
        s = self.settings
        if s.blend_density:
            properties.blend_density(self.chat, s.rho_solid, s.rho_fluid, s.scheme, self.material_density)
        integ.effective_gravity(self.material_density, s.gx, s.gy, s.rho_fluid, s.reduce_x, s.reduce_y,
                                self.gx_eff, self.gy_eff)

    def matrix(self, kappa, x, y, body_relative=False):
        """The graph Laplacian of κ over the pair cache, at the positions x, y of the last ``refresh``;
        ``body_relative``: of the body-relative form's pair viscosities instead (κ = μ)."""
        s, C = self.settings, self.pairs
        nnz = C.nnz
        capacity = pv.grown_capacity(self.mat_data.shape[0], nnz)
        if capacity != self.mat_data.shape[0]:
            self.mat_data = np.zeros(capacity)
        if body_relative:
            form, kappa_base = op.VISCOUS_BODY_RELATIVE, s.mu_base
        else:
            form, kappa_base = op.VISCOUS_LAPLACIAN, 0.0
        asm.assemble_laplacian_matrix(x, y, self.box, C.first, C.count, C.neighbour, C.dwr, s.eta2, self.vol, kappa,
                                      form, kappa_base, self.roles.body_of, self.mat_data)
        return sp.csr_matrix((self.mat_data[:nnz], C.neighbour[:nnz], C.indptr), shape=(self.count, self.count))
