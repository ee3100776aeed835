"""Stage 2, shifting and the predicted positions: the shifting displacement at rⁿ (Eq. 20) and r* (Eq. 19), the
bodies placed rigidly along their present motion."""

from __future__ import annotations

import numpy as np

from ..sph import integration as integ
from ..sph import rigid, shifting
from .fields import ParticleFields, ParticleRoles


def place_bodies(fields: ParticleFields, ref_x, ref_y, theta, x, y) -> None:
    """Each body's particles at its reference point and angle (rigidly, from their body-frame offsets)."""
    B, P = fields.bodies, fields.particles
    if B.count:
        rigid.place_rigid(B.start, B.particles, P.offset_x, P.offset_y, ref_x, ref_y, theta, fields.box, x, y)


class PredictedPositions:
    """δr_s of Eq. (20) (``shift_x``, ``shift_y``, reused by Eq. 26) and r* of Eq. (19) (``xs``, ``ys``)."""

    SETUP = ()
    STATE = ()

    def __init__(self, fields: ParticleFields, roles: ParticleRoles):
        self.fields = fields
        self.roles = roles
        n = fields.count
        self.shift_x, self.shift_y = np.zeros(n), np.zeros(n)
        self.xs, self.ys = np.zeros(n), np.zeros(n)

    def shift(self, dt: float) -> None:
        """Eq. (20) at rⁿ (the neighbour list valid there)."""
        F, P, s = self.fields, self.fields.particles, self.fields.settings
        nl = F.neighbours
        speed_max = integ.max_speed(P.u, P.v)
        if s.shift_coefficient > 0.0 and speed_max > 0.0:
            shifting.shifting_displacement(P.x, P.y, F.box, nl.start, nl.index, s.support, self.roles.movable,
                                           s.shift_coefficient, speed_max, dt, self.shift_x, self.shift_y)
        else:
            self.shift_x[:] = 0.0
            self.shift_y[:] = 0.0

    def predict(self, dt: float) -> None:
        """Eq. (19): r* = rⁿ + Δt uⁿ + δr_s, the bodies moved rigidly by Δt along Uⁿ, Ωⁿ."""
        F, P, B = self.fields, self.fields.particles, self.fields.bodies
        integ.predict_positions(P.x, P.y, P.u, P.v, self.shift_x, self.shift_y, P.phase, dt, F.box, self.xs, self.ys)
        if B.count:
            place_bodies(F, B.ref_x + dt * B.u, B.ref_y + dt * B.v, B.theta + dt * B.omega, self.xs, self.ys)
