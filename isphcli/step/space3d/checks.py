"""The checks after each 3-D step (2-D's ``step/checks.py``): a run that goes unstable stops with a clear error
(non-finite values, particles leaving the closed box through a wall, a body or particle running away). A solve
that does not converge raises in its stage (``ViscousPredictor3``, ``PressureProjection3``)."""

from __future__ import annotations

import math

import numpy as np

from ...sph import integration as integ
from ...sph.space3d import integration as integ3
from ..errors import SimulationUnstable
from .fields import ParticleFields3


def check_stability(fields: ParticleFields3, fluid_lo: np.ndarray, fluid_hi: np.ndarray) -> None:
    """Raise ``SimulationUnstable`` naming what went wrong, if anything did. ``fluid_lo``, ``fluid_hi``: the
    fluid box's corners widened by Δx/2, as 2-D widens its fluid bounds."""
    P, B, s = fields.particles, fields.bodies, fields.settings
    for a in (P.u, P.v, P.w, P.x, P.y, P.z):
        if not integ.all_finite(a):
            raise SimulationUnstable("non-finite velocity or position (NaN/inf)")
    escaped = integ3.count_escaped(P.x, P.y, P.z, P.phase, fluid_lo, fluid_hi)
    if escaped:
        raise SimulationUnstable(f"{escaped} particles left the fluid domain through a wall")
    for k in range(B.count):
        speed = math.sqrt(float(np.dot(B.velocity[k], B.velocity[k])))
        surface = math.sqrt(float(np.dot(B.omega[k], B.omega[k]))) * B.radius[k]
        if max(speed, surface) > s.max_speed:
            raise SimulationUnstable(
                f"body {B.names[k]} runs away: speed {speed:.4g}, surface speed |Ω|R {surface:.4g} exceed "
                f"numerics.max_speed = {s.max_speed:g}")
    umax = integ3.max_speed(P.u, P.v, P.w)
    if umax > s.max_speed:
        raise SimulationUnstable(f"a particle's speed {umax:.4g} exceeds numerics.max_speed = {s.max_speed:g}")
