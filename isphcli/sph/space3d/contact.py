"""Near contact of spheres with the six walls of a closed box (docs/method.md, Near contact; docs/space3d.md): the
surface gaps, the short-range repulsion of Glowinski et al. against a wall, the unresolved part of the
sphere–plane lubrication force and the no-overlap impulse, the 3-D forms of ``sph/contact.py``'s body–wall models.

The walls are the fluid box's faces, wall ``w`` normal to axis ``w // 2``, at 0 for even ``w`` and at the box's
side for odd ``w``; its normal n points into the fluid. A sphere's nearest point to a plane lies on the line
through its centre along n, so every contact force here passes through the centre: it has no torque, and a
sphere's 1/m_eff = 1/M + (r × n)·I⁻¹(r × n) is 1/M.

Every routine works on the spheres, never on their particles, except ``apply_body_force`` which turns a
sphere's force into its particles' velocity change u_k += Δt F/M.
"""

import math

import numpy as np
from numba import njit

from ..contact import _required_normal_speed, repulsion_magnitude

WALLS = 6
SPHERE_PLANE_PREFACTOR = 6.0 * math.pi  # F = 6π μ a² V / h, Cox & Brenner (1967)


@njit(cache=True)
def wall_normal(w):
    """The axis of wall ``w`` and the sign of its normal into the fluid: (axis, +1 at 0, −1 at the far side)."""
    return w // 2, 1.0 - 2.0 * (w % 2)


@njit(cache=True)
def wall_gaps(ref, radius, fluid_box, gaps):
    """Surface gap of each sphere to each wall, gaps[b, w] = distance of the centre to the plane − a."""
    for b in range(ref.shape[0]):
        for w in range(WALLS):
            axis, sign = wall_normal(w)
            distance = ref[b, axis] if sign > 0.0 else fluid_box[axis] - ref[b, axis]
            gaps[b, w] = distance - radius[b]


@njit(cache=True)
def smallest_wall_gaps(gaps, running):
    """Each sphere's smallest wall gap folded into the running minima ``running`` (reset to +inf at each sample)."""
    for b in range(gaps.shape[0]):
        for w in range(WALLS):
            if gaps[b, w] < running[b]:
                running[b] = gaps[b, w]


@njit(cache=True)
def repulsion(gaps, zeta, wall_stiffness, force):
    """Glowinski et al.'s repulsion against the walls (docs/method.md, Near contact): the sphere meets its mirror
    image at the gap 2g_w, F = (c/ε_W) ((ζ − 2g_w)/ζ)² along the wall normal for 2g_w < ζ, overwriting
    ``force`` (bodies × 3). Returns whether any force acts."""
    force[:] = 0.0
    active = False
    for b in range(gaps.shape[0]):
        for w in range(WALLS):
            f = repulsion_magnitude(2.0 * gaps[b, w], zeta, wall_stiffness)
            if f > 0.0:
                axis, sign = wall_normal(w)
                force[b, axis] += sign * f
                active = True
    return active


@njit(cache=True)
def lubrication_coefficient(gap, radius, cutoff, min_gap, mu):
    """Resistance c of the unresolved squeeze film between a sphere of radius a and a plane, F = −c V·n: the
    leading term of Brenner's (1961) exact resistance at small gaps, F = 6π μ a² V/h (Cox & Brenner 1967), less
    its value at the cutoff h_c that the particles resolve: c = 6π μ a² (1/h − 1/h_c) for h < h_c, with h held
    at ``min_gap`` below it."""
    if gap >= cutoff:
        return 0.0
    h = max(gap, min_gap)
    return SPHERE_PLANE_PREFACTOR * mu * radius * radius * (1.0 / h - 1.0 / cutoff)


@njit(cache=True)
def lubrication(gaps, radius, velocity, mass, free, cutoff, min_gap, mu, dt, force):
    """Implicit lubrication impulses on the projected sphere velocities, wall after wall: the normal velocity
    V·n becomes V·n/(1 + c Δt/M) (backward Euler in the resistance, stable for any c). Adds the force J/Δt to
    ``force``; returns whether any acted."""
    active = False
    for b in range(gaps.shape[0]):
        if not free[b]:
            continue
        for w in range(WALLS):
            c = lubrication_coefficient(gaps[b, w], radius[b], cutoff, min_gap, mu)
            if c > 0.0:
                axis, sign = wall_normal(w)
                normal_speed = sign * velocity[b, axis]
                impulse = -c * dt * normal_speed / (1.0 + c * dt / mass[b])
                if impulse != 0.0:
                    active = True
                velocity[b, axis] += sign * impulse / mass[b]
                force[b, axis] += sign * impulse / dt
    return active


@njit(cache=True)
def keep_apart(gaps, old_velocity, velocity, mass, free, floor_gap, dt, force, sweeps):
    """No overlap (docs/method.md, Near contact; ``sph/contact.py::keep_apart`` against a wall): where the
    midpoint position update would bring a sphere closer to a wall than ``floor_gap`` (or closer than it is,
    when already closer), an inelastic impulse along the wall normal raises the normal speed of the projected
    velocity to ``_required_normal_speed``; it only ever slows an approach and leaves the tangential motion
    alone. Repeated for up to ``sweeps`` sweeps while one still corrects (two facing walls). Adds the impulse/Δt
    to ``force``; returns whether any acted."""
    active = False
    for _sweep in range(sweeps):
        corrected = False
        for b in range(gaps.shape[0]):
            if not free[b]:
                continue
            for w in range(WALLS):
                axis, sign = wall_normal(w)
                w_old = sign * old_velocity[b, axis]
                w_new = sign * velocity[b, axis]
                w_req = _required_normal_speed(gaps[b, w], floor_gap, w_old, dt)
                if w_req - w_new > 1e-12 * (abs(w_old) + abs(w_req)):
                    velocity[b, axis] += sign * (w_req - w_new)
                    force[b, axis] += sign * (w_req - w_new) * mass[b] / dt
                    corrected = True
        if not corrected:
            break
        active = True
    return active


@njit(cache=True)
def apply_body_force(body_start, body_particles, mass, free, force, dt, u, v, w):
    """u_k += Δt F/M on the particles of each free sphere: the momentum of the near-contact force, before the
    rigid projection (Eqs. 9–10) turns it into the sphere's motion (no torque: the force passes through the
    centre)."""
    for b in range(body_start.shape[0] - 1):
        if not free[b]:
            continue
        du = dt * force[b, 0] / mass[b]
        dv = dt * force[b, 1] / mass[b]
        dw = dt * force[b, 2] / mass[b]
        if du == 0.0 and dv == 0.0 and dw == 0.0:
            continue
        for s in range(body_start[b], body_start[b + 1]):
            i = body_particles[s]
            u[i] += du
            v[i] += dv
            w[i] += dw


def empty_gaps(n_bodies: int) -> np.ndarray:
    """Preallocated output of ``wall_gaps``: bodies × 6."""
    return np.zeros((n_bodies, WALLS))
