"""Stage 5 in 3-D, the rigid update: the held bodies' prescribed velocity imposed before the projection, each
body's hydrodynamic force and torque vector (the diagnostic of Eqs. 9, 10), the rigid projection with the 3×3
inertia tensor (Eqs. 9 to 12) and the bodies' positions and quaternion orientations (Eq. 26), by
``sph/space3d/rigid.py``. 2-D's ``step/rigid_update.py``; a closed box only (no periodic wrap of the reference
points)."""

from __future__ import annotations

import numpy as np

from ...sph.space3d import rigid as rigid3
from .fields import ParticleFields3, ParticleRoles3
from .shifting import PredictedPositions3, place_bodies


class RigidUpdate3:
    """The bodies' force and torque of the step and their velocities Uⁿ⁺¹, Ωⁿ⁺¹ (``new_velocity``,
    ``new_omega``) before the bodies are moved."""

    SETUP = ()
    STATE = ()

    def __init__(self, fields: ParticleFields3, roles: ParticleRoles3, positions: PredictedPositions3):
        self.fields = fields
        self.roles = roles
        self.positions = positions
        count = fields.bodies.count
        self.body_force, self.body_torque = np.zeros((count, 3)), np.zeros((count, 3))
        self.new_velocity, self.new_omega = np.zeros((count, 3)), np.zeros((count, 3))
        self.omega_mean = np.zeros((count, 3))

    def reference_points(self, dt: float) -> np.ndarray:
        """The bodies' reference points at the operator positions: moved by Δt along Uⁿ at r*, else rⁿ's."""
        if self.fields.settings.use_predicted:
            return self.positions.ref_star
        return self.fields.bodies.ref

    def impose_held(self, px, py, pz, ref, us, vs, ws) -> None:
        """Held bodies enter the pressure solve with their prescribed velocity, like walls."""
        B = self.fields.bodies
        if self.roles.held.any():
            rigid3.set_rigid_velocities(px, py, pz, B.start, B.particles, ref, B.prescribed_velocity,
                                        B.prescribed_omega, self.roles.held, us, vs, ws)

    def force_and_torque(self, px, py, pz, ref, u_old, v_old, w_old, dt: float) -> None:
        """Each body's hydrodynamic force and torque (about X) from its particles' momentum change over the step,
        before the rigid projection (the diagnostic of Eqs. 9, 10)."""
        F, B, P = self.fields, self.fields.bodies, self.fields.particles
        rigid3.body_force_and_torque(px, py, pz, F.mass, P.u, P.v, P.w, u_old, v_old, w_old, dt, B.start, B.particles,
                                     ref, self.body_force, self.body_torque)

    def project(self, px, py, pz, ref, rho_star) -> None:
        """Eqs. (9), (10), (12): the rigid motion of each free body from its particles' momentum, weighted by
        1/ψ_i (the paper's) or the mass ρ_i/ψ_i (``projection_weights``)."""
        F, B, P = self.fields, self.fields.bodies, self.fields.particles
        weights = rho_star * F.vol if F.settings.mass_weights else F.vol
        rigid3.rigid_projection(px, py, pz, P.u, P.v, P.w, weights, B.start, B.particles, ref, B.free,
                                B.prescribed_velocity, B.prescribed_omega, self.new_velocity, self.new_omega)

    def move_bodies(self, dt: float) -> None:
        """Eq. (26) for the bodies: X trapezoidal in Uⁿ, Uⁿ⁺¹, the orientation turned by the exact rotation at
        the mean rate (ωⁿ + ωⁿ⁺¹)/2 (2-D's trapezoidal angle), the particles placed rigidly and given the rigid
        velocities of Eq. (11)."""
        F, B, P = self.fields, self.fields.bodies, self.fields.particles
        B.ref += 0.5 * dt * (B.velocity + self.new_velocity)
        np.add(B.omega, self.new_omega, out=self.omega_mean)
        self.omega_mean *= 0.5
        rigid3.integrate_orientation(B.q, self.omega_mean, dt)
        B.velocity[:] = self.new_velocity
        B.omega[:] = self.new_omega
        place_bodies(F, B.ref, B.q, P.x, P.y, P.z)
        rigid3.set_rigid_velocities(P.x, P.y, P.z, B.start, B.particles, B.ref, B.velocity, B.omega,
                                    self.roles.all_bodies, P.u, P.v, P.w)
