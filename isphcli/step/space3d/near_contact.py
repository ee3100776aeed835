"""Stage 6 in 3-D, near contact of the sphere with the six walls of the box (docs/space3d.md, Near contact): the
surface gaps, the repulsion on the sphere's particles before the rigid projection, the lubrication resistance
and the no-overlap constraint on the projected sphere velocity, the repulsion's time-step limit and the overlap
check, by ``sph/space3d/contact.py``: 2-D's ``step/near_contact.py`` for spheres against plane walls (the 3-D
case takes one sphere, so there are no body–body pairs)."""

from __future__ import annotations

import math

import numpy as np

from ...sph.space3d import contact as contact3
from ..errors import SimulationUnstable
from ..near_contact import KEEP_APART_SWEEPS
from ..settings import CONTACT_LUBRICATION, CONTACT_NONE


class NearContact3:
    """The wall gaps, the contact force and the running gap minima of the spheres."""

    SETUP = ("fluid_box",)
    # the smallest wall gaps since the last sample window started, and the steps with a contact force
    STATE = ("wall_gap_min", "contact_steps")

    def __init__(self, fields, fluid_box=None):
        self.fields = fields
        self.settings = fields.settings
        # the walls' planes: the fluid box's faces, at 0 and at its side along each axis
        self.fluid_box = None if fluid_box is None else np.asarray(fluid_box, np.float64)
        count = fields.bodies.count
        self.wall_gaps = contact3.empty_gaps(count)
        self.end_wall_gaps = contact3.empty_gaps(count)  # the gaps after a step, for the overlap check alone
        self.contact_force = np.zeros((count, 3))
        self.wall_gap_min = np.full(count, np.inf)
        self.contact_steps = np.zeros(1, np.int64)

    def _active(self) -> bool:
        return self.fluid_box is not None and self.fields.bodies.count > 0

    def measure(self) -> None:
        """The spheres' wall gaps at their present placement."""
        B = self.fields.bodies
        contact3.wall_gaps(B.ref, B.radius, self.fluid_box, self.wall_gaps)

    def update_geometry(self) -> None:
        """``measure``, the gaps folded into the running minima."""
        if not self._active():
            return
        self.measure()
        contact3.smallest_wall_gaps(self.wall_gaps, self.wall_gap_min)

    def window_minima(self) -> np.ndarray:
        """The smallest wall gap of each sphere since the window started, the present gaps included (a copy: the
        running minima are left as they are)."""
        running = self.wall_gap_min.copy()
        if self._active():
            self.measure()
            contact3.smallest_wall_gaps(self.wall_gaps, running)
        return running

    def start_window(self) -> None:
        """The running gap minima start afresh (after a sample has read them)."""
        self.wall_gap_min[:] = np.inf

    def step_limit(self) -> float | None:
        """√(M/k) of the repulsion's spring against a wall, k = dF/dg at zero gap = 4c/(ε_W ζ) (the mirror gap is
        2g), when some wall gap's mirror gap is within ζ + h of the range (2-D's ``NearContact.step_limit``). The
        lubrication resistance is implicit and sets no limit."""
        s, B, F = self.settings, self.fields.bodies, self.fields
        if s.contact_model == CONTACT_NONE or not self._active():
            return None
        self.update_geometry()
        if s.wall_stiffness <= 0.0 or 2.0 * self.wall_gaps.min() >= s.contact_range + s.h:
            return None
        k = 4.0 * s.wall_stiffness / s.contact_range
        return math.sqrt(float(F.body_mass[B.free].min() if B.free.any() else F.body_mass.min()) / k)

    def repel(self, dt, u, v, w) -> bool:
        """The repulsion's momentum on the spheres' particles before the rigid projection; whether it acted."""
        s, B, F = self.settings, self.fields.bodies, self.fields
        self.contact_force[:] = 0.0
        if not self._active():
            return False
        self.update_geometry()  # for the gap diagnostics also without a contact model
        if s.contact_model == CONTACT_NONE:
            return False
        active = contact3.repulsion(self.wall_gaps, s.contact_range, s.wall_stiffness, self.contact_force)
        if active:
            contact3.apply_body_force(B.start, B.particles, F.body_mass, B.free, self.contact_force, dt, u, v, w)
        return active

    def constrain(self, dt, new_velocity) -> bool:
        """The lubrication resistance (implicit) and the no-overlap constraint on the projected sphere velocities
        ``new_velocity`` (bodies × 3, changed in place); whether either acted."""
        s, B, F = self.settings, self.fields.bodies, self.fields
        if not self._active():
            return False
        acted = False
        if s.contact_model == CONTACT_LUBRICATION:
            acted |= contact3.lubrication(self.wall_gaps, B.radius, new_velocity, F.body_mass, B.free,
                                          s.lubrication_cutoff, s.lubrication_min_gap, s.mu_fluid / s.reynolds, dt,
                                          self.contact_force)
        if s.no_overlap_gap > 0.0:
            acted |= contact3.keep_apart(self.wall_gaps, B.velocity, new_velocity, F.body_mass, B.free,
                                         s.no_overlap_gap, dt, self.contact_force, KEEP_APART_SWEEPS)
        return acted

    def check_no_overlap(self) -> None:
        """A sphere whose surface has crossed a wall plane after the step ends the run, naming the wall: with
        ``contact.no_overlap`` one the constraint could not stop (beyond 10⁻⁶ Δx, round-off), without it any
        crossing, since the result past that point, inside the wall particles, is not the method's. The gaps are
        computed afresh and left out of the gap diagnostics."""
        s, B = self.settings, self.fields.bodies
        if not self._active():
            return
        gaps = self.end_wall_gaps
        contact3.wall_gaps(B.ref, B.radius, self.fluid_box, gaps)
        touching = -1e-6 * s.dx if s.no_overlap_gap > 0.0 else 0.0
        k, wall = np.unravel_index(int(np.argmin(gaps)), gaps.shape)
        if gaps[k, wall] < touching:
            axis = wall // 2
            side = "low" if wall % 2 == 0 else "high"
            why = (f"contact.no_overlap keeps {s.no_overlap_gap:.4g}; the constraint could not stop it"
                   if s.no_overlap_gap > 0.0 else
                   "contact.no_overlap is false, so nothing keeps the sphere out of the wall (docs/space3d.md)")
            raise SimulationUnstable(
                f"body {B.names[k]} overlaps the {side} wall normal to axis {'xyz'[axis]} by {-gaps[k, wall]:.4g} "
                f"({why})")
