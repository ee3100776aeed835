"""Stage 1 in 3-D, properties and colour: the 2-D ``step/fields.py`` over ``NeighborList3`` and ``PairCache3``.
Number density and colour (Eq. 6), the 3×3 correction tensor (Eq. 17), viscosity and density (Eqs. 7, 8, 23), the
effective body force and the masses, set once. The blends are the 2-D ``sph.properties`` kernels, which carry no
dimension."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ...cases.space3d import Setup3
from ...particles import FLUID, SOLID, WALL
from ...sph import properties
from ...sph.pairs import grown_capacity
from ...sph.space3d import assembly as asm3
from ...sph.space3d import integration as integ3
from ...sph.space3d import pairs as pv3
from ...sph.space3d.kernels import lattice_number_density
from ...sph.space3d.neighbors import NeighborList3
from ..fields import set_masses
from .settings import StepSettings3
from .state import Bodies3, ParticleSet3


class ParticleRoles3:
    """What each particle is, from the set-up alone (2-D's ``ParticleRoles``): walls, the fluid that shifting
    moves, the Dirichlet rows of the implicit solve (walls and held bodies), each particle's body and wall."""

    SETUP = ("is_wall", "movable", "dirichlet", "wall_axis", "wall_plane", "held", "all_bodies", "body_of")
    STATE = ()

    def __init__(self, setup: Setup3, particles: ParticleSet3, bodies: Bodies3):
        self.is_wall = particles.phase == WALL
        self.movable = particles.phase == FLUID
        self.dirichlet = self.is_wall.copy()
        # constant: the set-up's own arrays rather than copies
        self.wall_axis = setup.wall_axis
        self.wall_plane = setup.wall_plane
        self.body_of = particles.body.astype(np.int64)
        for k in range(bodies.count):
            if not bodies.free[k]:
                self.dirichlet[bodies.particles[bodies.start[k]:bodies.start[k + 1]]] = True
        self.held = ~bodies.free
        self.all_bodies = np.ones(bodies.count, np.bool_)


class ParticleFields3:
    """The fields at the operator positions of the step (``refresh``), over one neighbour list and pair cache."""

    SETUP = ("colour", "material_density", "mass", "body_volume_ratio", "body_mass", "body_inertia")
    # ρ and μ of the last step's positions: the time-step limits of Eq. (18) read them before the step refreshes them
    STATE = ("rho", "mu")

    def __init__(self, settings: StepSettings3, setup: Setup3, particles: ParticleSet3, bodies: Bodies3,
                 roles: ParticleRoles3):
        self.settings = settings
        self.roles = roles
        self.particles = particles
        self.bodies = bodies
        self.box = setup.box.as_tuple()
        n = particles.count
        self.count = n
        self.neighbours = NeighborList3(n, setup.box, settings.support, settings.neighbour_skin)
        self.pairs = pv3.PairCache3(n)
        self.psi, self.chat, self.vol, self.a_tr = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
        self.a_inv = np.zeros((n, 6))
        self.singular = np.zeros(n, np.bool_)
        self.mu, self.rho = np.zeros(n), np.zeros(n)
        self.gx_eff, self.gy_eff, self.gz_eff = np.zeros(n), np.zeros(n), np.zeros(n)
        self.colour = (particles.phase == SOLID).astype(np.float64)
        self.material_density = particles.rest_density.copy()
        self.mat_data = np.zeros(0)  # the values of the matrices over the pair cache (its indices and row pointers)
        self.mass = np.zeros(n)
        self._initialise_mass()

    def _initialise_mass(self):
        """m_i = ρ_i⁰/ψ_i⁰ (docs/method.md, Disc geometry), and with body_mass 'geometric' each body's masses scaled
        to ρ_s V, V its fill's volume πd³/6, with 'uniform' ρ_s V/N each; with fluid_mass 'lattice' the fluid's
        ρ_f/ψ_L: 2-D's ``ParticleFields._initialise_mass`` with the volume for the area. Then the fields at the
        initial positions."""
        s, P, B = self.settings, self.particles, self.bodies
        self.neighbours.build(P.x, P.y, P.z, support_count=self.pairs.count)
        self.pairs.fill(P.x, P.y, P.z, self.box, self.neighbours.start, self.neighbours.index, s.h, self.colour,
                        self.psi, self.chat, counted=True)
        fluid_density = lattice_number_density(s.dx, s.h) if s.lattice_fluid_mass else None
        members = [B.particles[B.start[k]:B.start[k + 1]] for k in range(B.count)]
        self.body_volume_ratio = set_masses(self.mass, P.rest_density, self.psi, P.phase == FLUID, fluid_density,
                                            s.body_mass, members, B.volume)
        self.body_mass = np.array([np.sum(self.mass[idx]) for idx in members])
        self.body_inertia = np.zeros((B.count, 3, 3))
        for k, idx in enumerate(members):
            d = np.stack([P.offset_x[idx], P.offset_y[idx], P.offset_z[idx]])
            m = self.mass[idx]
            self.body_inertia[k] = np.sum(m * np.sum(d * d, axis=0)) * np.eye(3) - (m * d) @ d.T
        self.refresh(P.x, P.y, P.z, counted=True)

    def refresh(self, x, y, z, counted=False):
        """ψ, ĉ, V, a_i⁻¹, μ, ρ at x, y, z (the neighbour list valid there), filling the pair cache that the step's
        later passes at these positions use (``counted``: the list was just built there and counted the support)."""
        s, C, nl = self.settings, self.pairs, self.neighbours
        C.fill(x, y, z, self.box, nl.start, nl.index, s.h, self.colour, self.psi, self.chat, counted)
        np.divide(1.0, self.psi, out=self.vol)
        properties.blend_viscosity(self.chat, s.mu_solid, s.mu_fluid, s.scheme, self.mu)
        pv3.correction_tensor(x, y, z, self.box, C.first, C.count, C.neighbour, C.dwr, s.eta2, self.vol, s.by_moment,
                              self.a_inv, self.a_tr, self.singular)
        properties.density(self.mass, self.psi, self.particles.rest_density, self.chat, s.rho_solid, s.rho_fluid,
                           s.scheme, s.blend_density, self.rho)

    def body_force(self):
        """The body force per unit mass of each particle at this step's colour (the reduced or full form)."""
        s = self.settings
        if s.blend_density:
            properties.blend_density(self.chat, s.rho_solid, s.rho_fluid, s.scheme, self.material_density)
        integ3.effective_gravity(self.material_density, s.gx, s.gy, s.gz, s.rho_fluid, s.reduced_gravity,
                                 self.gx_eff, self.gy_eff, self.gz_eff)

    def matrix(self, kappa, x, y, z):
        """The graph Laplacian of κ over the pair cache (``space3d.assembly.assemble_laplacian_matrix``), at the
        positions of the last ``refresh``: values in ``mat_data``, indices and row pointers the cache's."""
        s, C = self.settings, self.pairs
        nnz = C.nnz
        capacity = grown_capacity(self.mat_data.shape[0], nnz)
        if capacity != self.mat_data.shape[0]:
            self.mat_data = np.zeros(capacity)
        asm3.assemble_laplacian_matrix(x, y, z, self.box, C.first, C.count, C.neighbour, C.dwr, s.eta2, self.vol,
                                       kappa, self.mat_data)
        return sp.csr_matrix((self.mat_data[:nnz], C.neighbour[:nnz], C.indptr), shape=(self.count, self.count))
