"""The checks after each step: a run that goes unstable stops with a clear error (non-finite values, particles
leaving the fluid domain through a wall, a body or particle running away)."""

from __future__ import annotations

import math

from ..sph import integration as integ
from .errors import SimulationUnstable
from .fields import ParticleFields


def check_stability(fields: ParticleFields, fluid_bounds, box) -> None:
    """Raise ``SimulationUnstable`` naming what went wrong, if anything did."""
    P, B, s = fields.particles, fields.bodies, fields.settings
    if not (integ.all_finite(P.u) and integ.all_finite(P.v) and integ.all_finite(P.x) and integ.all_finite(P.y)):
        raise SimulationUnstable("non-finite velocity or position (NaN/inf)")
    x0, x1, y0, y1 = fluid_bounds
    tol = 0.5 * s.dx
    escaped = integ.count_escaped(P.x, P.y, P.phase, x0 - tol, x1 + tol, y0 - tol, y1 + tol, box.periodic_x,
                                  box.periodic_y)
    if escaped:
        raise SimulationUnstable(f"{escaped} particles left the fluid domain through a wall")
    for k in range(B.count):
        speed = math.hypot(B.u[k], B.v[k])
        surface = abs(B.omega[k]) * B.radius[k]
        if max(speed, surface) > s.max_speed:
            raise SimulationUnstable(
                f"body {B.names[k]} runs away: speed {speed:.4g}, surface speed |Ω|R {surface:.4g} exceed "
                f"numerics.max_speed = {s.max_speed:g}")
    umax = integ.max_speed(P.u, P.v)
    if umax > s.max_speed:
        raise SimulationUnstable(f"a particle's speed {umax:.4g} exceeds numerics.max_speed = {s.max_speed:g}")
