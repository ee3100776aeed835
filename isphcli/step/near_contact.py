"""Stage 6, near contact (docs/method.md, Near contact): the surface gaps of every body pair and body–wall pair,
the repulsion on the bodies' particles before the rigid projection, the lubrication resistance and the no-overlap
constraint on the projected body velocities, the repulsion's time-step limit, and the no-overlap check."""

from __future__ import annotations

import math

import numpy as np

from ..sph import contact
from .errors import SimulationUnstable
from .fields import ParticleFields
from .settings import CONTACT_LUBRICATION, CONTACT_NONE

KEEP_APART_SWEEPS = 20  # an impulse can undo an earlier pair's constraint: sweep until none corrects, at most this


class NearContact:
    """The gaps, contact forces and the running gap minima of the bodies."""

    SETUP = ("contact_wall_axis", "contact_wall_position")
    # the smallest gaps since the last sample window started, and the steps with a contact force
    STATE = ("body_gap_min", "wall_gap_min", "contact_steps")

    def __init__(self, fields: ParticleFields, walls):
        self.fields = fields
        self.settings = fields.settings
        self.walls = walls
        count = fields.bodies.count
        self.contact_wall_axis = np.array([w[0] for w in walls], np.int64)
        self.contact_wall_position = np.array([w[1] for w in walls], np.float64)
        self.pair_gaps, self.pair_geom, self.wall_gaps, self.wall_geom = contact.empty_geometry(count, len(walls))
        # the gaps after a step, for the no-overlap check alone
        self.end_pair_gaps, self.end_pair_geom, self.end_wall_gaps, self.end_wall_geom = contact.empty_geometry(
            count, len(walls))
        self.body_phi = np.zeros(count)
        self.contact_fx, self.contact_fy, self.contact_torque = np.zeros(count), np.zeros(count), np.zeros(count)
        self.body_gap_min = np.full(count, np.inf)
        self.wall_gap_min = np.full(count, np.inf)
        self.contact_steps = np.zeros(1, np.int64)

    def measure(self) -> None:
        """Surface gaps, normals and contact points at the bodies' present placement."""
        B = self.fields.bodies
        np.add(B.angle, B.theta, out=self.body_phi)
        contact.contact_geometry(B.ref_x, B.ref_y, B.radius, B.semi_minor, self.body_phi, self.fields.box,
                                 self.contact_wall_axis, self.contact_wall_position, self.pair_gaps, self.pair_geom,
                                 self.wall_gaps, self.wall_geom)

    def update_geometry(self) -> None:
        """``measure``, the gaps folded into the running minima."""
        B = self.fields.bodies
        if B.count == 0:
            return
        self.measure()
        contact.smallest_gaps(B.count, self.pair_gaps, self.wall_gaps, self.body_gap_min, self.wall_gap_min)

    def window_minima(self) -> tuple[np.ndarray, np.ndarray]:
        """The smallest body–body and body–wall gap of each body since the window started, the present gaps
        included (copies: the running minima are left as they are)."""
        body, wall = self.body_gap_min.copy(), self.wall_gap_min.copy()
        B = self.fields.bodies
        if B.count:
            self.measure()
            contact.smallest_gaps(B.count, self.pair_gaps, self.wall_gaps, body, wall)
        return body, wall

    def start_window(self) -> None:
        """The running gap minima start afresh (after a sample has read them)."""
        self.body_gap_min[:] = np.inf
        self.wall_gap_min[:] = np.inf

    def step_limit(self) -> float | None:
        """√(M/k) of the repulsion's stiffest spring, k = dF/dg at zero gap (2c/(ε_P ζ) between bodies, 4c/(ε_W ζ)
        against a wall, whose mirror gap is 2g), when some surface gap is within ζ + h of its range: the
        repulsion is integrated explicitly. The lubrication resistance is implicit and sets no limit."""
        s, B, F = self.settings, self.fields.bodies, self.fields
        if s.contact_model == CONTACT_NONE or B.count == 0:
            return None
        self.update_geometry()
        zeta = s.contact_range
        margin = zeta + s.h
        k = 0.0
        if self.pair_gaps.size and self.pair_gaps.min() < margin:
            k = max(k, 2.0 * s.particle_stiffness / zeta)
        if self.wall_gaps.size and 2.0 * self.wall_gaps.min() < margin:
            k = max(k, 4.0 * s.wall_stiffness / zeta)
        if k <= 0.0:
            return None
        return math.sqrt(float(F.body_mass[B.translating].min() if B.translating.any() else F.body_mass.min()) / k)

    def repel(self, dt, u, v) -> bool:
        """The repulsion's momentum on the bodies' particles before the rigid projection; whether it acted."""
        s, B, F = self.settings, self.fields.bodies, self.fields
        self.contact_fx[:] = 0.0
        self.contact_fy[:] = 0.0
        self.contact_torque[:] = 0.0
        if B.count == 0:
            return False
        self.update_geometry()  # for the gap diagnostics also without a contact model
        if s.contact_model == CONTACT_NONE:
            return False
        active = contact.repulsion(B.ref_x, B.ref_y, F.box, self.pair_gaps, self.pair_geom, self.wall_gaps,
                                   self.wall_geom, s.contact_range, s.particle_stiffness, s.wall_stiffness,
                                   self.contact_fx, self.contact_fy, self.contact_torque)
        if active:
            P = F.particles
            contact.apply_body_impulse(P.x, P.y, B.start, B.particles, B.ref_x, B.ref_y, F.box, F.body_mass,
                                       F.body_inertia, B.translating, B.free, self.contact_fx, self.contact_fy,
                                       self.contact_torque, dt, u, v)
        return active

    def constrain(self, dt, new_u, new_v, new_omega) -> bool:
        """The lubrication resistance (implicit) and the no-overlap constraint on the projected body velocities;
        whether either acted."""
        s, B, F = self.settings, self.fields.bodies, self.fields
        acted = False
        if s.contact_model == CONTACT_LUBRICATION:
            acted |= contact.lubrication(B.ref_x, B.ref_y, F.box, new_u, new_v, new_omega, F.body_mass,
                                         F.body_inertia, B.translating, B.free, self.pair_gaps, self.pair_geom,
                                         self.wall_gaps, self.wall_geom, s.lubrication_cutoff,
                                         s.lubrication_min_gap, s.mu_fluid / s.reynolds, dt, self.contact_fx,
                                         self.contact_fy, self.contact_torque)
        if s.no_overlap_gap > 0.0:
            acted |= contact.keep_apart(B.ref_x, B.ref_y, F.box, B.u, B.v, B.omega, new_u, new_v, new_omega,
                                        F.body_mass, F.body_inertia, B.translating, B.free, self.pair_gaps,
                                        self.pair_geom, self.wall_gaps, self.wall_geom, s.no_overlap_gap, dt,
                                        self.contact_fx, self.contact_fy, self.contact_torque, KEEP_APART_SWEEPS)
        return acted

    def check_no_overlap(self) -> None:
        """Bodies never interpenetrate while ``contact.no_overlap`` holds: a body that overlaps another or a wall
        after the step (a held body driven into one, or an approach the constraint could not stop) ends the run,
        naming the bodies and the overlap. The gaps are computed afresh and left out of the gap diagnostics."""
        s, B = self.settings, self.fields.bodies
        if s.no_overlap_gap <= 0.0 or B.count == 0:
            return
        np.add(B.angle, B.theta, out=self.body_phi)
        gaps, walls = self.end_pair_gaps, self.end_wall_gaps
        contact.contact_geometry(B.ref_x, B.ref_y, B.radius, B.semi_minor, self.body_phi, self.fields.box,
                                 self.contact_wall_axis, self.contact_wall_position, gaps, self.end_pair_geom,
                                 walls, self.end_wall_geom)
        touching = -1e-6 * s.dx  # surfaces that touch to round-off do not overlap
        if gaps.size and gaps.min() < touching:
            k = int(np.argmin(gaps))
            i, j = [(i, j) for i in range(B.count) for j in range(i + 1, B.count)][k]  # the order of the gaps
            raise SimulationUnstable(
                f"bodies {B.names[i]} and {B.names[j]} overlap by {-gaps[k]:.4g} (contact.no_overlap keeps "
                f"{s.no_overlap_gap:.4g} between surfaces; a held body cannot be stopped)")
        if walls.size and walls.min() < touching:
            b, w = np.unravel_index(int(np.argmin(walls)), walls.shape)
            axis, position = self.walls[w]
            raise SimulationUnstable(
                f"body {B.names[b]} overlaps the wall {'xy'[axis]} = {position:g} by {-walls[b, w]:.4g} "
                f"(contact.no_overlap keeps {s.no_overlap_gap:.4g}; a held body cannot be stopped)")
