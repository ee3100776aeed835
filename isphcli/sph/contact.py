"""Near contact between bodies and against walls (docs/method.md, Near contact): the surface gap of convex
bodies (discs and ellipses), the short-range repulsion of Glowinski et al. (docs/method.md, Near contact) and
the unresolved part of the lubrication force between two cylinders or a cylinder and a plane wall.

A body's shape is its semi-axes (a ≥ b; a disc has a = b) and the absolute angle φ of its major axis. The
gap is measured between the surfaces, so that one routine serves discs and ellipses; for two discs it is
d − R_i − R_j exactly, for a body and a wall the support function of the shape along the wall normal, and for
two bodies of which one is not round the closest points of the two boundary curves, found by a coarse
search over the curve parameters refined on shrinking grids (a convex pair has one closest pair of points).

Where a force alone would let surfaces meet, ``keep_apart`` stops the approach at a smallest gap by an inelastic
impulse on the projected body velocities.

Every routine here works on the bodies, never on their particles, except ``apply_body_impulse`` which turns a
body's force and torque into the particles' velocity change u_k += Δt (F/M + (τ/I) ẑ × (r_k − X)).
"""

import math

import numpy as np
from numba import njit

from .neighbors import minimum_image

COARSE_SAMPLES = 96  # boundary samples per body in the coarse closest-point search
REFINE_LEVELS = 7  # each level shrinks the parameter window tenfold: 2π/96 · 10⁻⁷ rad at the end
REFINE_POINTS = 21  # grid points per parameter and level
LUBRICATION_PREFACTOR = 3.0 * math.sqrt(2.0) * math.pi  # F = 3√2 π μ V (R*/h)^{3/2}, docs/method.md


@njit(cache=True)
def _point(cx, cy, a, b, c, s, t):
    """Point of parameter t on the ellipse of centre (cx, cy), semi-axes a, b, major axis (c, s) = (cos φ, sin φ)."""
    ex = a * math.cos(t)
    ey = b * math.sin(t)
    return cx + c * ex - s * ey, cy + s * ex + c * ey


@njit(cache=True)
def _inside(px, py, cx, cy, a, b, c, s):
    rx = px - cx
    ry = py - cy
    bx = c * rx + s * ry
    by = -s * rx + c * ry
    return (bx / a) ** 2 + (by / b) ** 2 < 1.0


@njit(cache=True)
def curvature_radius(a, b, t):
    """Radius of curvature of the ellipse (a cos t, b sin t): (a² sin² t + b² cos² t)^{3/2} / (ab)."""
    st = math.sin(t)
    ct = math.cos(t)
    return (a * a * st * st + b * b * ct * ct) ** 1.5 / (a * b)


@njit(cache=True)
def _distance2(xi, yi, ai, bi, ci, si, xj, yj, aj, bj, cj, sj, t, u):
    px, py = _point(xi, yi, ai, bi, ci, si, t)
    qx, qy = _point(xj, yj, aj, bj, cj, sj, u)
    return (px - qx) ** 2 + (py - qy) ** 2


@njit(cache=True)
def pair_gap(xi, yi, ai, bi, phi_i, xj, yj, aj, bj, phi_j):
    """Surface gap between bodies i and j (j already moved to its periodic image nearest i). Returns (gap, nx, ny,
    px, py, rho_i, rho_j): the unit normal n from j towards i, the contact point p midway between the closest
    points and the radii of curvature of the two surfaces there. A negative gap is an overlap: exact for two
    discs, for other shapes the deepest boundary sample of i inside j (to the coarse sampling)."""
    dx = xi - xj
    dy = yi - yj
    d = math.hypot(dx, dy)
    if ai == bi and aj == bj:
        if d == 0.0:
            return -(ai + aj), 0.0, 1.0, xi, yi, ai, aj
        nx = dx / d
        ny = dy / d
        gap = d - ai - aj
        reach = aj + 0.5 * gap
        return gap, nx, ny, xj + nx * reach, yj + ny * reach, ai, aj
    ci, si = math.cos(phi_i), math.sin(phi_i)
    cj, sj = math.cos(phi_j), math.sin(phi_j)
    k = COARSE_SAMPLES
    step = 2.0 * math.pi / k
    best = math.inf
    bt = 0.0
    bu = 0.0
    depth = 0.0
    for m in range(k):
        t = m * step
        px, py = _point(xi, yi, ai, bi, ci, si, t)
        inside = _inside(px, py, xj, yj, aj, bj, cj, sj)
        nearest = math.inf
        for q in range(k):
            u = q * step
            qx, qy = _point(xj, yj, aj, bj, cj, sj, u)
            r2 = (px - qx) ** 2 + (py - qy) ** 2
            if r2 < best:
                best = r2
                bt = t
                bu = u
            if r2 < nearest:
                nearest = r2
        if inside and nearest > depth * depth:
            depth = math.sqrt(nearest)
    if depth > 0.0:
        nx = dx / d if d > 0.0 else 0.0
        ny = dy / d if d > 0.0 else 1.0
        px, py = _point(xi, yi, ai, bi, ci, si, bt)
        return -depth, nx, ny, px, py, curvature_radius(ai, bi, bt), curvature_radius(aj, bj, bu)
    window = step
    for _level in range(REFINE_LEVELS):
        t0 = bt
        u0 = bu
        h = 2.0 * window / (REFINE_POINTS - 1)
        for m in range(REFINE_POINTS):
            t = t0 - window + m * h
            for q in range(REFINE_POINTS):
                u = u0 - window + q * h
                r2 = _distance2(xi, yi, ai, bi, ci, si, xj, yj, aj, bj, cj, sj, t, u)
                if r2 < best:
                    best = r2
                    bt = t
                    bu = u
        window *= 0.1
    px, py = _point(xi, yi, ai, bi, ci, si, bt)
    qx, qy = _point(xj, yj, aj, bj, cj, sj, bu)
    gap = math.sqrt(best)
    if gap > 0.0:
        nx = (px - qx) / gap
        ny = (py - qy) / gap
    else:
        nx = dx / d
        ny = dy / d
    return gap, nx, ny, 0.5 * (px + qx), 0.5 * (py + qy), curvature_radius(ai, bi, bt), curvature_radius(aj, bj, bu)


@njit(cache=True)
def wall_gap(xc, yc, a, b, phi, axis, position):
    """Surface gap between a body and the plane wall ``axis`` (0: x = position, 1: y = position). Returns (gap, nx,
    ny, px, py, rho): the wall normal n towards the body, the body's nearest surface point p (its support point
    along −n, at distance e(n) = √(a²(n·m)² + b²(n·m⊥)²) from the centre) and the radius of curvature there."""
    c, s = math.cos(phi), math.sin(phi)
    centre = xc if axis == 0 else yc
    sign = 1.0 if centre >= position else -1.0
    nx = sign if axis == 0 else 0.0
    ny = sign if axis == 1 else 0.0
    dm = -(nx * c + ny * s)  # −n along the major axis m = (c, s)
    dp = -(-nx * s + ny * c)  # and along m⊥ = (−s, c)
    e = math.sqrt(a * a * dm * dm + b * b * dp * dp)
    lx = a * a * dm / e
    ly = b * b * dp / e
    px = xc + c * lx - s * ly
    py = yc + s * lx + c * ly
    t = math.atan2(b * dp / e, a * dm / e)
    return abs(centre - position) - e, nx, ny, px, py, curvature_radius(a, b, t)


@njit(cache=True)
def contact_geometry(ref_x, ref_y, semi_a, semi_b, phi, box, wall_axis, wall_pos,
                     pair_gaps, pair_geom, wall_gaps, wall_geom):
    """Gaps of every body pair (i < j, in the order i = 0.. , j = i+1..) and of every body against every wall.
    ``pair_geom[k]`` / ``wall_geom[b, w]`` hold (nx, ny, px, py, R*) with R* the effective radius of curvature
    ρ_iρ_j/(ρ_i + ρ_j) of the pair (ρ_i against a plane wall)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    n = ref_x.shape[0]
    k = 0
    for i in range(n):
        for j in range(i + 1, n):
            xj = ref_x[i] - minimum_image(ref_x[i] - ref_x[j], len_x, per_x)
            yj = ref_y[i] - minimum_image(ref_y[i] - ref_y[j], len_y, per_y)
            g, nx, ny, px, py, ri, rj = pair_gap(ref_x[i], ref_y[i], semi_a[i], semi_b[i], phi[i], xj, yj,
                                                 semi_a[j], semi_b[j], phi[j])
            pair_gaps[k] = g
            pair_geom[k, 0] = nx
            pair_geom[k, 1] = ny
            pair_geom[k, 2] = px
            pair_geom[k, 3] = py
            pair_geom[k, 4] = ri * rj / (ri + rj)
            k += 1
        for w in range(wall_axis.shape[0]):
            g, nx, ny, px, py, r = wall_gap(ref_x[i], ref_y[i], semi_a[i], semi_b[i], phi[i], wall_axis[w],
                                            wall_pos[w])
            wall_gaps[i, w] = g
            wall_geom[i, w, 0] = nx
            wall_geom[i, w, 1] = ny
            wall_geom[i, w, 2] = px
            wall_geom[i, w, 3] = py
            wall_geom[i, w, 4] = r


@njit(cache=True)
def repulsion_magnitude(gap, zeta, stiffness):
    """Glowinski et al.'s repulsion (docs/method.md, Near contact) in terms of the surface gap g = d − R_i − R_j:
    F = (c/ε) ((ζ − g)/ζ)² for g < ζ, else 0."""
    if gap >= zeta or stiffness <= 0.0:
        return 0.0
    r = (zeta - gap) / zeta
    return stiffness * r * r


@njit(cache=True)
def repulsion(ref_x, ref_y, box, pair_gaps, pair_geom, wall_gaps, wall_geom, zeta, particle_stiffness,
              wall_stiffness, fx, fy, torque):
    """Repulsion forces and their torques about each body's centre, overwriting fx, fy, torque. Between bodies
    F_i = −F_j = F(g_ij) n_ij at the contact point; against a wall the mirror image of the body, at gap 2g_w,
    with the wall coefficient (docs/method.md, Near contact). Returns whether any force acts."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    n = ref_x.shape[0]
    fx[:] = 0.0
    fy[:] = 0.0
    torque[:] = 0.0
    active = False
    k = 0
    for i in range(n):
        for j in range(i + 1, n):
            f = repulsion_magnitude(pair_gaps[k], zeta, particle_stiffness)
            if f > 0.0:
                active = True
                nx, ny, px, py = pair_geom[k, 0], pair_geom[k, 1], pair_geom[k, 2], pair_geom[k, 3]
                fx[i] += f * nx
                fy[i] += f * ny
                fx[j] -= f * nx
                fy[j] -= f * ny
                torque[i] += (px - ref_x[i]) * f * ny - (py - ref_y[i]) * f * nx
                rx = minimum_image(px - ref_x[j], len_x, per_x)
                ry = minimum_image(py - ref_y[j], len_y, per_y)
                torque[j] -= rx * f * ny - ry * f * nx
            k += 1
        for w in range(wall_gaps.shape[1]):
            f = repulsion_magnitude(2.0 * wall_gaps[i, w], zeta, wall_stiffness)
            if f > 0.0:
                active = True
                nx, ny, px, py = wall_geom[i, w, 0], wall_geom[i, w, 1], wall_geom[i, w, 2], wall_geom[i, w, 3]
                fx[i] += f * nx
                fy[i] += f * ny
                torque[i] += (px - ref_x[i]) * f * ny - (py - ref_y[i]) * f * nx
    return active


@njit(cache=True)
def lubrication_coefficient(gap, r_eff, cutoff, min_gap, mu):
    """Resistance c of the unresolved squeeze film, F = −c (V_i − V_j)·n: the two-cylinder (or cylinder–wall, R* = R)
    lubrication force per unit length F = 3√2 π μ V (R*/h)^{3/2} (docs/method.md, Near contact), less its value at
    the cutoff h_c that the particles resolve: c = 3√2 π μ R*^{3/2} (h^{-3/2} − h_c^{-3/2}) for h < h_c, with h
    held at ``min_gap`` below it."""
    if gap >= cutoff:
        return 0.0
    h = max(gap, min_gap)
    return LUBRICATION_PREFACTOR * mu * r_eff ** 1.5 * (h ** -1.5 - cutoff ** -1.5)


@njit(cache=True)
def _inverse_mass(mass, inertia, translating, rotating, rx, ry, nx, ny):
    """n·(Δ velocity of the contact point) per unit impulse along n, for a body touched at r = (rx, ry)."""
    w = 0.0
    if translating:
        w += 1.0 / mass
    if rotating:
        arm = rx * ny - ry * nx
        w += arm * arm / inertia
    return w


@njit(cache=True)
def _point_velocity(u, v, omega, b, rx, ry):
    """Velocity of the point r = (rx, ry) from body b's centre: (u − ω r_y, v + ω r_x)."""
    return u[b] - omega[b] * ry, v[b] + omega[b] * rx


@njit(cache=True)
def _wall_normal_speed(u, v, omega, b, rx, ry, nx, ny):
    """n·(velocity of body b's contact point r = (rx, ry)) against a wall, whose normal velocity is zero."""
    vx, vy = _point_velocity(u, v, omega, b, rx, ry)
    return vx * nx + vy * ny


@njit(cache=True)
def _pair_arms(k, i, j, ref_x, ref_y, pair_geom, len_x, len_y, per_x, per_y):
    """Normal n of pair k and the arms from the centres of bodies i and j to its contact point:
    (nx, ny, rix, riy, rjx, rjy)."""
    rjx = minimum_image(pair_geom[k, 2] - ref_x[j], len_x, per_x)
    rjy = minimum_image(pair_geom[k, 3] - ref_y[j], len_y, per_y)
    return pair_geom[k, 0], pair_geom[k, 1], pair_geom[k, 2] - ref_x[i], pair_geom[k, 3] - ref_y[i], rjx, rjy


@njit(cache=True)
def lubrication(ref_x, ref_y, box, body_u, body_v, body_omega, mass, inertia, translating, rotating,
                pair_gaps, pair_geom, wall_gaps, wall_geom, cutoff, min_gap, mu, dt, fx, fy, torque):
    """Implicit lubrication impulses on the projected body velocities: per pair (and body–wall), the normal
    relative velocity w of the contact points becomes w/(1 + c Δt Σ 1/m_eff) (backward Euler in the
    resistance, stable for any c), pair after pair. Adds each body's lubrication force J/Δt and torque to
    fx, fy, torque. Returns whether any acted."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    n = ref_x.shape[0]
    active = False
    k = 0
    for i in range(n):
        for j in range(i + 1, n):
            c = lubrication_coefficient(pair_gaps[k], pair_geom[k, 4], cutoff, min_gap, mu)
            if c > 0.0 and (translating[i] or rotating[i] or translating[j] or rotating[j]):
                nx, ny, rix, riy, rjx, rjy = _pair_arms(k, i, j, ref_x, ref_y, pair_geom, len_x, len_y, per_x, per_y)
                wi = _inverse_mass(mass[i], inertia[i], translating[i], rotating[i], rix, riy, nx, ny)
                wj = _inverse_mass(mass[j], inertia[j], translating[j], rotating[j], rjx, rjy, nx, ny)
                w = _pair_normal_speed(body_u, body_v, body_omega, i, j, rix, riy, rjx, rjy, nx, ny)
                impulse = -c * dt * w / (1.0 + c * dt * (wi + wj))
                if impulse != 0.0:
                    active = True
                _add_impulse(i, impulse, nx, ny, rix, riy, mass, inertia, translating, rotating, body_u, body_v,
                             body_omega, dt, fx, fy, torque)
                _add_impulse(j, -impulse, nx, ny, rjx, rjy, mass, inertia, translating, rotating, body_u, body_v,
                             body_omega, dt, fx, fy, torque)
            k += 1
        for w_ in range(wall_gaps.shape[1]):
            c = lubrication_coefficient(wall_gaps[i, w_], wall_geom[i, w_, 4], cutoff, min_gap, mu)
            if c > 0.0 and (translating[i] or rotating[i]):
                nx, ny = wall_geom[i, w_, 0], wall_geom[i, w_, 1]
                rix = wall_geom[i, w_, 2] - ref_x[i]
                riy = wall_geom[i, w_, 3] - ref_y[i]
                wi = _inverse_mass(mass[i], inertia[i], translating[i], rotating[i], rix, riy, nx, ny)
                w = _wall_normal_speed(body_u, body_v, body_omega, i, rix, riy, nx, ny)
                impulse = -c * dt * w / (1.0 + c * dt * wi)
                if impulse != 0.0:
                    active = True
                _add_impulse(i, impulse, nx, ny, rix, riy, mass, inertia, translating, rotating, body_u, body_v,
                             body_omega, dt, fx, fy, torque)
    return active


@njit(cache=True)
def _required_normal_speed(gap, floor_gap, w_old, dt):
    """Smallest normal speed w⁺ of the projected velocities that keeps the gap ≥ min(g, g_min) after this step's
    position update, g⁺ = g + Δt (wⁿ + w⁺)/2, and after the next one if that one stops the approach, g⁺ + Δt w⁺/2:
    the second bound lets the next step stop at the floor without a bounce."""
    room = min(gap, floor_gap) - gap - 0.5 * dt * w_old
    return max(2.0 * room, room) / dt


@njit(cache=True)
def _pair_normal_speed(u, v, omega, i, j, rix, riy, rjx, rjy, nx, ny):
    """n·(velocity of i's contact point − j's): positive when the surfaces separate."""
    vix, viy = _point_velocity(u, v, omega, i, rix, riy)
    vjx, vjy = _point_velocity(u, v, omega, j, rjx, rjy)
    return (vix - vjx) * nx + (viy - vjy) * ny


@njit(cache=True)
def keep_apart(ref_x, ref_y, box, old_u, old_v, old_omega, body_u, body_v, body_omega, mass, inertia, translating,
               rotating, pair_gaps, pair_geom, wall_gaps, wall_geom, floor_gap, dt, fx, fy, torque, sweeps):
    """No overlap (docs/method.md, Near contact): where the midpoint position update would bring two surfaces,
    or a surface and a wall, closer than ``floor_gap`` (or closer than they are, when already closer), an
    inelastic impulse along their normal raises the normal speed of the contact points of the projected body
    velocities to ``_required_normal_speed``, equal and opposite on a pair; it only ever slows an approach and
    leaves the tangential motion alone. The constraints are met pair after pair, repeated for up to ``sweeps``
    sweeps while one still corrects. Adds each impulse/Δt to fx, fy, torque; returns whether any acted."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    n = ref_x.shape[0]
    active = False
    for _sweep in range(sweeps):
        corrected = False
        k = 0
        for i in range(n):
            for j in range(i + 1, n):
                if translating[i] or rotating[i] or translating[j] or rotating[j]:
                    nx, ny, rix, riy, rjx, rjy = _pair_arms(k, i, j, ref_x, ref_y, pair_geom, len_x, len_y, per_x,
                                                            per_y)
                    w_old = _pair_normal_speed(old_u, old_v, old_omega, i, j, rix, riy, rjx, rjy, nx, ny)
                    w_new = _pair_normal_speed(body_u, body_v, body_omega, i, j, rix, riy, rjx, rjy, nx, ny)
                    w_req = _required_normal_speed(pair_gaps[k], floor_gap, w_old, dt)
                    weight = (_inverse_mass(mass[i], inertia[i], translating[i], rotating[i], rix, riy, nx, ny)
                              + _inverse_mass(mass[j], inertia[j], translating[j], rotating[j], rjx, rjy, nx, ny))
                    if w_req - w_new > 1e-12 * (abs(w_old) + abs(w_req)) and weight > 0.0:
                        impulse = (w_req - w_new) / weight
                        _add_impulse(i, impulse, nx, ny, rix, riy, mass, inertia, translating, rotating, body_u,
                                     body_v, body_omega, dt, fx, fy, torque)
                        _add_impulse(j, -impulse, nx, ny, rjx, rjy, mass, inertia, translating, rotating, body_u,
                                     body_v, body_omega, dt, fx, fy, torque)
                        corrected = True
                k += 1
            for w_ in range(wall_gaps.shape[1]):
                if translating[i] or rotating[i]:
                    nx, ny = wall_geom[i, w_, 0], wall_geom[i, w_, 1]
                    rix = wall_geom[i, w_, 2] - ref_x[i]
                    riy = wall_geom[i, w_, 3] - ref_y[i]
                    w_old = _wall_normal_speed(old_u, old_v, old_omega, i, rix, riy, nx, ny)
                    w_new = _wall_normal_speed(body_u, body_v, body_omega, i, rix, riy, nx, ny)
                    w_req = _required_normal_speed(wall_gaps[i, w_], floor_gap, w_old, dt)
                    weight = _inverse_mass(mass[i], inertia[i], translating[i], rotating[i], rix, riy, nx, ny)
                    if w_req - w_new > 1e-12 * (abs(w_old) + abs(w_req)) and weight > 0.0:
                        _add_impulse(i, (w_req - w_new) / weight, nx, ny, rix, riy, mass, inertia, translating,
                                     rotating, body_u, body_v, body_omega, dt, fx, fy, torque)
                        corrected = True
        if not corrected:
            break
        active = True
    return active


@njit(cache=True)
def _add_impulse(b, impulse, nx, ny, rx, ry, mass, inertia, translating, rotating, body_u, body_v, body_omega, dt,
                 fx, fy, torque):
    jx = impulse * nx
    jy = impulse * ny
    arm = rx * jy - ry * jx
    if translating[b]:
        body_u[b] += jx / mass[b]
        body_v[b] += jy / mass[b]
    if rotating[b]:
        body_omega[b] += arm / inertia[b]
    fx[b] += jx / dt
    fy[b] += jy / dt
    torque[b] += arm / dt


@njit(cache=True)
def apply_body_impulse(x, y, body_start, body_particles, ref_x, ref_y, box, mass, inertia, translating, rotating,
                       fx, fy, torque, dt, u, v):
    """u_k += Δt (F/M + (τ/I) ẑ × (r_k − X)) on the particles of each body: the momentum and angular momentum
    of the near-contact force, before the rigid projection (Eqs. 9–10) turns them into the body's motion."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for b in range(body_start.shape[0] - 1):
        du = dt * fx[b] / mass[b] if translating[b] else 0.0
        dv = dt * fy[b] / mass[b] if translating[b] else 0.0
        dw = dt * torque[b] / inertia[b] if rotating[b] else 0.0
        if du == 0.0 and dv == 0.0 and dw == 0.0:
            continue
        for s in range(body_start[b], body_start[b + 1]):
            i = body_particles[s]
            rx = minimum_image(x[i] - ref_x[b], len_x, per_x)
            ry = minimum_image(y[i] - ref_y[b], len_y, per_y)
            u[i] += du - dw * ry
            v[i] += dv + dw * rx


@njit(cache=True)
def smallest_gaps(n_bodies, pair_gaps, wall_gaps, body_gap, body_wall_gap):
    """Each body's smallest gap to another body and to a wall, folded into the running minima ``body_gap`` and
    ``body_wall_gap`` (reset to +inf at each sample by the caller)."""
    k = 0
    for i in range(n_bodies):
        for j in range(i + 1, n_bodies):
            g = pair_gaps[k]
            if g < body_gap[i]:
                body_gap[i] = g
            if g < body_gap[j]:
                body_gap[j] = g
            k += 1
        for w in range(wall_gaps.shape[1]):
            if wall_gaps[i, w] < body_wall_gap[i]:
                body_wall_gap[i] = wall_gaps[i, w]


def empty_geometry(n_bodies: int, n_walls: int):
    """Preallocated outputs of ``contact_geometry``: (pair_gaps, pair_geom, wall_gaps, wall_geom)."""
    pairs = n_bodies * (n_bodies - 1) // 2
    return (np.zeros(pairs), np.zeros((pairs, 5)), np.zeros((n_bodies, n_walls)), np.zeros((n_bodies, n_walls, 5)))
