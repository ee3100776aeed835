"""Rigid bodies in three dimensions: the projection of a body's particle velocities to rigid motion (Eqs. 9, 10,
11, 12 with the inertia tensor), the body's orientation as a unit quaternion, rigid placement from body-frame
offsets and the force and torque diagnostic. The counterparts of ``sph/rigid.py``; the 3-D step calls
them (``step/space3d/rigid_update.py``).

A body's particles are ``body_particles[body_start[b]:body_start[b+1]]`` (the CSR of ``sph/rigid.py``).
Particle arrays are SoA float64 (x, y, z, u, v, w, the projection's weights); body arrays are rows of one body:
``ref[b]`` its reference point X (its centroid at set-up), ``velocity[b]``, ``omega[b]`` (3 each), ``q[b]`` its
orientation (q0, q1, q2, q3) = (cos ½φ, sin ½φ n̂), Hamilton's convention, rotating body-frame offsets into the
world frame. Particle offsets from X in the body frame are fixed at set-up, so a body stays exactly rigid
however long it runs.

Closed boxes only: no periodic minimum image is taken (``sph/rigid.py`` takes one; a 3-D periodic box would
need it in every function here that forms r_i − X), except in ``band_angular_velocity``, which takes the box as
its 2-D counterpart does.
"""

import math

from numba import njit, prange

from .neighbors import minimum_image

# below these fractions the inertia tensor counts as of rank 2 (collinear particles) or 0 (one particle)
_RANK2_DET = 1e-12
_RANK0_MINORS = 1e-24


@njit(cache=True)
def solve_inertia(a, b, c, d, e, f, lx, ly, lz):
    """ω = I⁻¹ L for the symmetric I = [[a, d, e], [d, b, f], [e, f, c]], by its adjugate (Eq. 10 in 3-D).

    An inertia tensor is positive semi-definite of rank 3, 2 (all particles on one line: no rotation about
    that line is defined) or 0 (one particle). Rank 2 takes the pseudo-inverse, I⁺ = (tr I · P − I)/c₂ with
    P = (tr I · I − I²)/c₂ the projector off the null line and c₂ the sum of the principal 2×2 minors (the
    Cayley–Hamilton identity in the eigenbasis diag(λ₁, λ₂, 0)): the ω of least norm. Rank 0 gives ω = 0.
    """
    m11 = b * c - f * f
    m12 = e * f - d * c
    m13 = d * f - b * e
    m22 = a * c - e * e
    m23 = d * e - a * f
    m33 = a * b - d * d
    det = a * m11 + d * m12 + e * m13
    c2 = m11 + m22 + m33
    tr = a + b + c
    if tr <= 0.0 or c2 <= _RANK0_MINORS * tr * tr:
        return 0.0, 0.0, 0.0
    if det > _RANK2_DET * c2 * math.sqrt(c2):
        return ((m11 * lx + m12 * ly + m13 * lz) / det,
                (m12 * lx + m22 * ly + m23 * lz) / det,
                (m13 * lx + m23 * ly + m33 * lz) / det)
    # I L and I² L, then I⁺ L = (tr (tr I L − I² L)/c₂ − I L)/c₂
    il_x = a * lx + d * ly + e * lz
    il_y = d * lx + b * ly + f * lz
    il_z = e * lx + f * ly + c * lz
    iil_x = a * il_x + d * il_y + e * il_z
    iil_y = d * il_x + b * il_y + f * il_z
    iil_z = e * il_x + f * il_y + c * il_z
    return ((tr * (tr * il_x - iil_x) / c2 - il_x) / c2,
            (tr * (tr * il_y - iil_y) / c2 - il_y) / c2,
            (tr * (tr * il_z - iil_z) / c2 - il_z) / c2)


@njit(cache=True)
def rigid_projection(x, y, z, u, v, w, weights, body_start, body_particles, ref, free, prescribed_velocity,
                     prescribed_omega, out_velocity, out_omega):
    """Rigid motion of equal weighted linear and angular momentum for each free body (Eqs. 9, 10, 12 in 3-D):

    (12) M = Σ w_i, r_c = Σ w_i r_i / M, I = Σ w_i (|r_i'|² 𝟙 − r_i' ⊗ r_i'), r_i' = r_i − r_c;
    (9) U = Σ w_i u_i / M; (10) L = Σ w_i r_i' × u_i, ω = I⁻¹ L (``solve_inertia``).
    Returns, through ``out_velocity`` and ``out_omega``, the velocity of each body's reference point X,
    U + ω × (X − r_c), and ω; held bodies (``free`` false) get their prescribed motion. ``set_rigid_velocities``
    then applies Eq. (11).
    """
    for b in range(body_start.shape[0] - 1):
        if not free[b]:
            for k in range(3):
                out_velocity[b, k] = prescribed_velocity[b, k]
                out_omega[b, k] = prescribed_omega[b, k]
            continue
        s0 = body_start[b]
        s1 = body_start[b + 1]
        # positions relative to X, which lies inside the body, keep the sums free of the box's offset
        m = 0.0
        mx = 0.0
        my = 0.0
        mz = 0.0
        mu_ = 0.0
        mv = 0.0
        mw = 0.0
        for s in range(s0, s1):
            i = body_particles[s]
            wi = weights[i]
            m += wi
            mx += wi * (x[i] - ref[b, 0])
            my += wi * (y[i] - ref[b, 1])
            mz += wi * (z[i] - ref[b, 2])
            mu_ += wi * u[i]
            mv += wi * v[i]
            mw += wi * w[i]
        cx = mx / m
        cy = my / m
        cz = mz / m
        U = mu_ / m
        V = mv / m
        W = mw / m
        ixx = 0.0
        iyy = 0.0
        izz = 0.0
        ixy = 0.0
        ixz = 0.0
        iyz = 0.0
        lx = 0.0
        ly = 0.0
        lz = 0.0
        for s in range(s0, s1):
            i = body_particles[s]
            wi = weights[i]
            rx = x[i] - ref[b, 0] - cx
            ry = y[i] - ref[b, 1] - cy
            rz = z[i] - ref[b, 2] - cz
            ixx += wi * (ry * ry + rz * rz)
            iyy += wi * (rx * rx + rz * rz)
            izz += wi * (rx * rx + ry * ry)
            ixy -= wi * rx * ry
            ixz -= wi * rx * rz
            iyz -= wi * ry * rz
            # about r_c, Σ w r' × u = Σ w r' × (u − U): the mean velocity adds nothing
            lx += wi * (ry * w[i] - rz * v[i])
            ly += wi * (rz * u[i] - rx * w[i])
            lz += wi * (rx * v[i] - ry * u[i])
        ox, oy, oz = solve_inertia(ixx, iyy, izz, ixy, ixz, iyz, lx, ly, lz)
        # X lies at −c from r_c: U_X = U + ω × (−c)
        out_velocity[b, 0] = U - (oy * cz - oz * cy)
        out_velocity[b, 1] = V - (oz * cx - ox * cz)
        out_velocity[b, 2] = W - (ox * cy - oy * cx)
        out_omega[b, 0] = ox
        out_omega[b, 1] = oy
        out_omega[b, 2] = oz


@njit(cache=True)
def set_rigid_velocities(x, y, z, body_start, body_particles, ref, velocity, omega, which, u, v, w):
    """u_i = U_X + ω × (r_i − X) on the particles of the bodies selected by ``which`` (Eq. 11)."""
    for b in range(body_start.shape[0] - 1):
        if not which[b]:
            continue
        ox = omega[b, 0]
        oy = omega[b, 1]
        oz = omega[b, 2]
        for s in range(body_start[b], body_start[b + 1]):
            i = body_particles[s]
            rx = x[i] - ref[b, 0]
            ry = y[i] - ref[b, 1]
            rz = z[i] - ref[b, 2]
            u[i] = velocity[b, 0] + oy * rz - oz * ry
            v[i] = velocity[b, 1] + oz * rx - ox * rz
            w[i] = velocity[b, 2] + ox * ry - oy * rx


@njit(cache=True)
def body_force_and_torque(x, y, z, mass, u_new, v_new, w_new, u_old, v_old, w_old, dt, body_start, body_particles,
                          ref, force, torque):
    """Net force on each body, Σ_S m_i (ũ_i − u_iⁿ)/Δt with ũ the unprojected velocity, and its torque vector
    about the reference point X, Σ_S m_i (r_i − X) × (ũ_i − u_iⁿ)/Δt: the body force plus the pressure and
    viscous forces of the fluid (before the rigid projection), as ``sph/rigid.py::body_force_and_torque``."""
    for b in range(body_start.shape[0] - 1):
        fx = 0.0
        fy = 0.0
        fz = 0.0
        tx = 0.0
        ty = 0.0
        tz = 0.0
        for s in range(body_start[b], body_start[b + 1]):
            i = body_particles[s]
            ax = mass[i] * (u_new[i] - u_old[i])
            ay = mass[i] * (v_new[i] - v_old[i])
            az = mass[i] * (w_new[i] - w_old[i])
            fx += ax
            fy += ay
            fz += az
            rx = x[i] - ref[b, 0]
            ry = y[i] - ref[b, 1]
            rz = z[i] - ref[b, 2]
            tx += ry * az - rz * ay
            ty += rz * ax - rx * az
            tz += rx * ay - ry * ax
        force[b, 0] = fx / dt
        force[b, 1] = fy / dt
        force[b, 2] = fz / dt
        torque[b, 0] = tx / dt
        torque[b, 1] = ty / dt
        torque[b, 2] = tz / dt


# ---------------------------------------------------------------------------------- orientation


@njit(cache=True)
def quaternion_product(a0, a1, a2, a3, b0, b1, b2, b3):
    """The Hamilton product a ⊗ b: the rotation b followed by a."""
    return (a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
            a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
            a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1,
            a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0)


@njit(cache=True)
def rotation_increment(ox, oy, oz, dt):
    """The unit quaternion of the rotation by the angle |ω|Δt about ω/|ω| (the identity where ω = 0)."""
    rate = math.sqrt(ox * ox + oy * oy + oz * oz)
    if rate == 0.0:
        return 1.0, 0.0, 0.0, 0.0
    half = 0.5 * rate * dt
    s = math.sin(half) / rate
    return math.cos(half), s * ox, s * oy, s * oz


@njit(cache=True)
def integrate_orientation(q, omega, dt):
    """q_b ← Δq ⊗ q_b, renormalised, with Δq the exact rotation by |ω_b|Δt about ω_b/|ω_b| (ω in the world frame,
    constant over the step). The 2-D angle's trapezoidal rule (Eq. 26) corresponds to passing ω = (ωⁿ + ωⁿ⁺¹)/2."""
    for b in range(q.shape[0]):
        d0, d1, d2, d3 = rotation_increment(omega[b, 0], omega[b, 1], omega[b, 2], dt)
        p0, p1, p2, p3 = quaternion_product(d0, d1, d2, d3, q[b, 0], q[b, 1], q[b, 2], q[b, 3])
        norm = math.sqrt(p0 * p0 + p1 * p1 + p2 * p2 + p3 * p3)
        q[b, 0] = p0 / norm
        q[b, 1] = p1 / norm
        q[b, 2] = p2 / norm
        q[b, 3] = p3 / norm


@njit(cache=True)
def _rotation(q0, q1, q2, q3):
    # the homogeneous form, scaled by 2/|q|², is orthogonal for any q ≠ 0: a drift of |q| cannot stretch a body
    s = 2.0 / (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    return (1.0 - s * (q2 * q2 + q3 * q3), s * (q1 * q2 - q0 * q3), s * (q1 * q3 + q0 * q2),
            s * (q1 * q2 + q0 * q3), 1.0 - s * (q1 * q1 + q3 * q3), s * (q2 * q3 - q0 * q1),
            s * (q1 * q3 - q0 * q2), s * (q2 * q3 + q0 * q1), 1.0 - s * (q1 * q1 + q2 * q2))


@njit(cache=True)
def rotation_matrix(q, out):
    """The rotation matrix R(q) (3×3, into ``out``) of the quaternion q = (q0, q1, q2, q3): R d = q ⊗ d ⊗ q*."""
    r = _rotation(q[0], q[1], q[2], q[3])
    for k in range(9):
        out[k // 3, k % 3] = r[k]


@njit(cache=True)
def place_rigid(body_start, body_particles, offset_x, offset_y, offset_z, ref, q, x, y, z):
    """r_i = X_b + R(q_b) d_i for every body particle, d_i its body-frame offset (the bodies' Eq. 26)."""
    for b in range(body_start.shape[0] - 1):
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = _rotation(q[b, 0], q[b, 1], q[b, 2], q[b, 3])
        for s in range(body_start[b], body_start[b + 1]):
            i = body_particles[s]
            dx = offset_x[i]
            dy = offset_y[i]
            dz = offset_z[i]
            x[i] = ref[b, 0] + r00 * dx + r01 * dy + r02 * dz
            y[i] = ref[b, 1] + r10 * dx + r11 * dy + r12 * dz
            z[i] = ref[b, 2] + r20 * dx + r21 * dy + r22 * dz


@njit(cache=True, parallel=True)
def band_angular_velocity(x, y, z, box, body_of, ref, radius, omega, out):
    """Ω of the body each particle's band belongs to, for the body-relative viscous form
    (``operators.viscous_pair``), the 2-D ``sph.rigid.band_angular_velocity`` for spheres: a body particle takes
    its own body's ω, any other particle (fluid or wall) its nearest sphere's, by the distance to its surface
    |r − X| − R (the body with the lower index on a tie). ``ref`` (X), ``omega`` are rows of the bodies,
    ``radius`` one per body, ``out`` one row per particle; zero without bodies. r − X by the minimum image of
    ``box`` (a ``Box3.as_tuple()``), so this one function also holds in a periodic box."""
    count = ref.shape[0]
    for i in prange(x.shape[0]):
        b = body_of[i]
        if b < 0 and count > 0:
            best = math.inf
            for k in range(count):
                rx = minimum_image(x[i] - ref[k, 0], box[3], box[6])
                ry = minimum_image(y[i] - ref[k, 1], box[4], box[7])
                rz = minimum_image(z[i] - ref[k, 2], box[5], box[8])
                distance = math.sqrt(rx * rx + ry * ry + rz * rz) - radius[k]
                if distance < best:
                    best = distance
                    b = k
        if b >= 0:
            out[i, 0] = omega[b, 0]
            out[i, 1] = omega[b, 1]
            out[i, 2] = omega[b, 2]
        else:
            out[i, 0] = 0.0
            out[i, 1] = 0.0
            out[i, 2] = 0.0
