"""Stage 2 in 3-D, shifting and the predicted positions: the shifting displacement at rⁿ on the fluid (Eq. 20)
and r* (Eq. 19), the bodies placed rigidly along their present motion (2-D's ``step/shifting.py``)."""

from __future__ import annotations

import numpy as np

from ...sph.space3d import integration as integ3
from ...sph.space3d import rigid as rigid3
from ...sph.space3d import shifting as shifting3
from .fields import ParticleFields3, ParticleRoles3


def place_bodies(fields: ParticleFields3, ref, q, x, y, z) -> None:
    """Each body's particles at its reference point and orientation, rigidly from their body-frame offsets."""
    B, P = fields.bodies, fields.particles
    if B.count:
        rigid3.place_rigid(B.start, B.particles, P.offset_x, P.offset_y, P.offset_z, ref, q, x, y, z)


class PredictedPositions3:
    """δr_s of Eq. (20) (``shift_x``, ``shift_y``, ``shift_z``, reused by Eq. 26) and r* of Eq. (19) (``xs``,
    ``ys``, ``zs``); ``ref_star``, ``q_star`` the bodies' reference points and orientations there."""

    SETUP = ()
    STATE = ()

    def __init__(self, fields: ParticleFields3, roles: ParticleRoles3):
        self.fields = fields
        self.roles = roles
        n, count = fields.count, fields.bodies.count
        self.shift_x, self.shift_y, self.shift_z = np.zeros(n), np.zeros(n), np.zeros(n)
        self.xs, self.ys, self.zs = np.zeros(n), np.zeros(n), np.zeros(n)
        self.ref_star = np.zeros((count, 3))
        self.q_star = np.zeros((count, 4))

    def shift(self, dt: float) -> None:
        """Eq. (20) at rⁿ (the neighbour list valid there), on the fluid alone (``roles.movable``)."""
        F, P, s = self.fields, self.fields.particles, self.fields.settings
        nl = F.neighbours
        speed_max = integ3.max_speed(P.u, P.v, P.w)
        if s.shift_coefficient > 0.0 and speed_max > 0.0:
            shifting3.shifting_displacement(P.x, P.y, P.z, F.box, nl.start, nl.index, s.support, self.roles.movable,
                                            s.shift_coefficient, speed_max, dt, self.shift_x, self.shift_y,
                                            self.shift_z)
        else:
            self.shift_x[:] = 0.0
            self.shift_y[:] = 0.0
            self.shift_z[:] = 0.0

    def predict(self, dt: float) -> None:
        """Eq. (19): r* = rⁿ + Δt uⁿ + δr_s, the bodies moved rigidly by Δt along Uⁿ, Ωⁿ."""
        F, P, B = self.fields, self.fields.particles, self.fields.bodies
        integ3.predict_positions(P.x, P.y, P.z, P.u, P.v, P.w, self.shift_x, self.shift_y, self.shift_z, P.phase, dt,
                                 F.box, self.xs, self.ys, self.zs)
        if B.count:
            np.multiply(B.velocity, dt, out=self.ref_star)
            self.ref_star += B.ref
            self.q_star[:] = B.q
            rigid3.integrate_orientation(self.q_star, B.omega, dt)
            place_bodies(F, self.ref_star, self.q_star, self.xs, self.ys, self.zs)
