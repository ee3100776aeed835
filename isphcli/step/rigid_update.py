"""Stage 5, the rigid update: the held bodies' prescribed velocity imposed before the projection, the hydrodynamic
force and torque on each body (Eqs. 9, 10), the rigid projection of the bodies' particle velocities (Eqs. 11, 12)
and the trapezoidal update of the bodies' positions and angles (Eq. 26)."""

from __future__ import annotations

import numpy as np

from ..sph import rigid
from .fields import ParticleFields, ParticleRoles
from .shifting import place_bodies


class RigidUpdate:
    """The bodies' force and torque of the step and their velocities Uⁿ⁺¹, Ωⁿ⁺¹ (``new_u``, ``new_v``, ``new_omega``)
    before the bodies are moved."""

    SETUP = ()
    STATE = ()

    def __init__(self, fields: ParticleFields, roles: ParticleRoles, box):
        self.fields = fields
        self.roles = roles
        self.box_geometry = box  # the domain, for the periodic wrap of the reference points
        count = fields.bodies.count
        self.body_fx, self.body_fy, self.body_torque = np.zeros(count), np.zeros(count), np.zeros(count)
        self.new_u, self.new_v, self.new_omega = np.zeros(count), np.zeros(count), np.zeros(count)

    def reference_points(self, dt: float):
        """The bodies' reference points at the operator positions: moved by Δt along Uⁿ at r*, else rⁿ's."""
        B = self.fields.bodies
        if self.fields.settings.use_predicted:
            return B.ref_x + dt * B.u, B.ref_y + dt * B.v
        return B.ref_x, B.ref_y

    def impose_held(self, px, py, ref_x, ref_y, us, vs) -> None:
        """Held bodies enter the pressure solve with their prescribed velocity, like walls."""
        F, B = self.fields, self.fields.bodies
        rigid.set_rigid_velocities(px, py, B.start, B.particles, ref_x, ref_y, F.box, B.prescribed_u,
                                   B.prescribed_v, B.prescribed_omega, self.roles.held, us, vs)

    def force_and_torque(self, px, py, ref_x, ref_y, u_old, v_old, dt: float) -> None:
        """Eqs. (9), (10): each body's hydrodynamic force and torque from its particles' momentum change."""
        F, B, P = self.fields, self.fields.bodies, self.fields.particles
        rigid.body_force_and_torque(px, py, F.mass, P.u, P.v, u_old, v_old, dt, B.start, B.particles, ref_x, ref_y,
                                    F.box, self.body_fx, self.body_fy, self.body_torque)

    def project(self, px, py, ref_x, ref_y, rho_star) -> None:
        """Eqs. (11), (12): the rigid motion of each free body from its particles' momentum."""
        F, B, P = self.fields, self.fields.bodies, self.fields.particles
        weights = rho_star * F.vol if F.settings.mass_weights else F.vol
        rigid.rigid_projection(px, py, P.u, P.v, weights, B.start, B.particles, ref_x, ref_y, F.box, B.free,
                               B.translating, B.prescribed_u, B.prescribed_v, B.prescribed_omega,
                               self.new_u, self.new_v, self.new_omega)

    def move_bodies(self, dt: float) -> None:
        """Eq. (26) for the bodies: trapezoidal in Uⁿ, Uⁿ⁺¹ (and Ω), the particles placed rigidly, their velocities
        the rigid motion's."""
        F, B, P = self.fields, self.fields.bodies, self.fields.particles
        B.ref_x += 0.5 * dt * (B.u + self.new_u)
        B.ref_y += 0.5 * dt * (B.v + self.new_v)
        B.theta += 0.5 * dt * (B.omega + self.new_omega)
        box = self.box_geometry
        if box.periodic_x:
            B.ref_x[:] = box.lo_x + (B.ref_x - box.lo_x) % box.len_x
        if box.periodic_y:
            B.ref_y[:] = box.lo_y + (B.ref_y - box.lo_y) % box.len_y
        place_bodies(F, B.ref_x, B.ref_y, B.theta, P.x, P.y)
        self.set_body_velocities()

    def set_body_velocities(self) -> None:
        """Uⁿ⁺¹, Ωⁿ⁺¹ as the bodies' velocities and their particles' rigid velocities, where the bodies stand
        (``move_bodies`` after moving them; alone with numerics.particle_motion 'frozen')."""
        F, B, P = self.fields, self.fields.bodies, self.fields.particles
        B.u[:] = self.new_u
        B.v[:] = self.new_v
        B.omega[:] = self.new_omega
        rigid.set_rigid_velocities(P.x, P.y, B.start, B.particles, B.ref_x, B.ref_y, F.box, B.u, B.v, B.omega,
                                   self.roles.all_bodies, P.u, P.v)
