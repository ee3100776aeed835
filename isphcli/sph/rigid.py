"""Rigid bodies: the projection of a body's particle velocities to rigid motion (Eqs. 9, 10, 11, 12), their rigid
placement, the force diagnostic and the band's angular velocity of the body-relative viscous form. Near contact
between bodies is in ``sph/contact.py``.

A body's particles are ``body_particles[body_start[b]:body_start[b+1]]``. Each body carries a reference
point (its centroid, ``ref_x, ref_y``) and an angle; particle offsets from the reference in the body frame
are fixed at set-up, so a body stays exactly rigid however long it runs.
"""

import math

from numba import njit, prange

from .neighbors import minimum_image, wrap


@njit(cache=True)
def rigid_projection(x, y, u, v, weights, body_start, body_particles, ref_x, ref_y, box, free, translating,
                     prescribed_u, prescribed_v, prescribed_omega, out_u, out_v, out_omega):
    """Rigid motion of equal weighted momentum for each free body (Eqs. 9, 10, 11, 12):

    (12) M = Σ w_i, r_c = Σ w_i r_i / M, I = Σ w_i |r_i − r_c|²; (9) U = Σ w_i u_i / M;
    (10) Ω = Σ w_i [(x_i − x_c) v_i − (y_i − y_c) u_i] / I.
    Returns, through ``out_*``, the velocity of each body's reference point and Ω; held bodies get
    their prescribed motion. A body that is free but not ``translating`` (motion 'rotating') keeps its
    prescribed velocity U_p, and Eq. (10) is taken about its reference point X with the velocities relative
    to it: Ω = Σ w_i (r_i − X) × (u_i − U_p) / Σ w_i |r_i − X|². ``set_rigid_velocities`` then applies
    Eq. (11) to the particles.
    """
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for b in range(body_start.shape[0] - 1):
        if not free[b]:
            out_u[b] = prescribed_u[b]
            out_v[b] = prescribed_v[b]
            out_omega[b] = prescribed_omega[b]
            continue
        s0 = body_start[b]
        s1 = body_start[b + 1]
        if not translating[b]:
            inertia = 0.0
            ang = 0.0
            for s in range(s0, s1):
                i = body_particles[s]
                w = weights[i]
                rx = minimum_image(x[i] - ref_x[b], len_x, per_x)
                ry = minimum_image(y[i] - ref_y[b], len_y, per_y)
                inertia += w * (rx * rx + ry * ry)
                ang += w * (rx * (v[i] - prescribed_v[b]) - ry * (u[i] - prescribed_u[b]))
            out_u[b] = prescribed_u[b]
            out_v[b] = prescribed_v[b]
            out_omega[b] = ang / inertia if inertia > 0.0 else 0.0
            continue
        m = 0.0
        mx = 0.0
        my = 0.0
        mu_ = 0.0
        mv = 0.0
        for s in range(s0, s1):
            i = body_particles[s]
            w = weights[i]
            rx = minimum_image(x[i] - ref_x[b], len_x, per_x)
            ry = minimum_image(y[i] - ref_y[b], len_y, per_y)
            m += w
            mx += w * rx
            my += w * ry
            mu_ += w * u[i]
            mv += w * v[i]
        cx = mx / m
        cy = my / m
        U = mu_ / m
        V = mv / m
        inertia = 0.0
        ang = 0.0
        for s in range(s0, s1):
            i = body_particles[s]
            w = weights[i]
            rx = minimum_image(x[i] - ref_x[b], len_x, per_x) - cx
            ry = minimum_image(y[i] - ref_y[b], len_y, per_y) - cy
            inertia += w * (rx * rx + ry * ry)
            ang += w * (rx * v[i] - ry * u[i])
        W = ang / inertia if inertia > 0.0 else 0.0
        # the reference point lies at −(cx, cy) from the weighted centre r_c
        out_u[b] = U + W * cy
        out_v[b] = V - W * cx
        out_omega[b] = W


@njit(cache=True)
def set_rigid_velocities(x, y, body_start, body_particles, ref_x, ref_y, box, body_u, body_v, body_omega, which,
                         u, v):
    """u_i = U + Ω ẑ × (r_i − X) on the particles of the bodies selected by ``which`` (Eq. 11)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for b in range(body_start.shape[0] - 1):
        if not which[b]:
            continue
        for s in range(body_start[b], body_start[b + 1]):
            i = body_particles[s]
            rx = minimum_image(x[i] - ref_x[b], len_x, per_x)
            ry = minimum_image(y[i] - ref_y[b], len_y, per_y)
            u[i] = body_u[b] - body_omega[b] * ry
            v[i] = body_v[b] + body_omega[b] * rx


@njit(cache=True)
def body_force_and_torque(x, y, mass, u_new, v_new, u_old, v_old, dt, body_start, body_particles, ref_x, ref_y,
                          box, fx, fy, torque):
    """Net force on each body, Σ_S m_i (ũ_i − u_iⁿ)/Δt with ũ the unprojected velocity, and its torque about
    the reference point X, Σ_S m_i (r_i − X) × (ũ_i − u_iⁿ)/Δt (counter-clockwise positive): the body force
    plus the pressure and viscous forces of the fluid (before the rigid projection)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for b in range(body_start.shape[0] - 1):
        sx = 0.0
        sy = 0.0
        st = 0.0
        for s in range(body_start[b], body_start[b + 1]):
            i = body_particles[s]
            ax = mass[i] * (u_new[i] - u_old[i])
            ay = mass[i] * (v_new[i] - v_old[i])
            sx += ax
            sy += ay
            rx = minimum_image(x[i] - ref_x[b], len_x, per_x)
            ry = minimum_image(y[i] - ref_y[b], len_y, per_y)
            st += rx * ay - ry * ax
        fx[b] = sx / dt
        fy[b] = sy / dt
        torque[b] = st / dt


@njit(cache=True)
def place_rigid(body_start, body_particles, offset_x, offset_y, ref_x, ref_y, theta, box, x, y):
    """r_i = X_b + R(θ_b) d_i for every body particle, wrapped into a periodic box."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for b in range(body_start.shape[0] - 1):
        c = math.cos(theta[b])
        s_ = math.sin(theta[b])
        for s in range(body_start[b], body_start[b + 1]):
            i = body_particles[s]
            px = ref_x[b] + c * offset_x[i] - s_ * offset_y[i]
            py = ref_y[b] + s_ * offset_x[i] + c * offset_y[i]
            x[i] = wrap(px, lo_x, len_x, per_x)
            y[i] = wrap(py, lo_y, len_y, per_y)


@njit(cache=True, parallel=True)
def band_angular_velocity(x, y, box, body_of, ref_x, ref_y, semi_major, semi_minor, phi, omega, out):
    """Ω of the body each particle's band belongs to, for the body-relative viscous form (``operators.viscous_pair``):
    a body particle's own body, any other particle's nearest body, by the distance along the ray from the body's
    centre to its outline, |r − X|(1 − 1/ρ) with ρ = |R(−φ)(r − X)| in the semi-axes' units (|r − X| − R for a
    disc). Zero without bodies."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    count = ref_x.shape[0]
    for i in prange(x.shape[0]):
        b = body_of[i]
        if b < 0 and count > 0:
            best = math.inf
            for k in range(count):
                rx = minimum_image(x[i] - ref_x[k], len_x, per_x)
                ry = minimum_image(y[i] - ref_y[k], len_y, per_y)
                c = math.cos(phi[k])
                s_ = math.sin(phi[k])
                xi = (c * rx + s_ * ry) / semi_major[k]
                eta = (-s_ * rx + c * ry) / semi_minor[k]
                rho = math.sqrt(xi * xi + eta * eta)
                distance = math.hypot(rx, ry) * (1.0 - 1.0 / rho) if rho > 0.0 else -semi_minor[k]
                if distance < best:
                    best = distance
                    b = k
        out[i] = omega[b] if b >= 0 else 0.0
