"""The 3-D rigid projection (Eqs. 9–12 with the inertia tensor), the force and torque diagnostic, on synthetic
bodies (``sph/space3d/rigid.py``)."""

import numpy as np

from isphcli.sph.space3d import rigid

REF = np.array([5.0, 4.0, 3.0])


def _cloud(seed=0, n=300, axes=(0.5, 0.5, 0.5)):
    """Points in an ellipsoid of semi-axes ``axes`` about REF, with weights in [0.5, 1.5)."""
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, 3))
    p *= (rng.uniform(0, 1, n) ** (1 / 3) / np.linalg.norm(p, axis=1))[:, None]
    p = p * np.asarray(axes) + REF
    return p[:, 0].copy(), p[:, 1].copy(), p[:, 2].copy(), rng.uniform(0.5, 1.5, n), rng


def _csr(n):
    return np.array([0, n]), np.arange(n)


def _project(x, y, z, u, v, w, weights, ref=REF, free=True, prescribed=((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))):
    start, parts = _csr(x.size)
    vel, om = np.zeros((1, 3)), np.zeros((1, 3))
    refs = np.asarray(ref, float).reshape(1, 3)
    rigid.rigid_projection(x, y, z, u, v, w, weights, start, parts, refs, np.full(1, free, np.bool_),
                           np.array([prescribed[0]], float), np.array([prescribed[1]], float), vel, om)
    uu, vv, ww = u.copy(), v.copy(), w.copy()
    rigid.set_rigid_velocities(x, y, z, start, parts, refs, vel, om, np.ones(1, np.bool_), uu, vv, ww)
    return uu, vv, ww, vel[0], om[0]


def _rigid_field(x, y, z, U, omega, centre):
    r = np.c_[x, y, z] - centre
    vel = U + np.cross(omega, r)
    return vel[:, 0].copy(), vel[:, 1].copy(), vel[:, 2].copy()


def _momenta(x, y, z, u, v, w, weights):
    r = np.c_[x, y, z]
    c = (weights[:, None] * r).sum(0) / weights.sum()
    vel = np.c_[u, v, w]
    return (weights[:, None] * vel).sum(0), (weights[:, None] * np.cross(r - c, vel)).sum(0)


def test_projection_of_a_rigid_field_returns_it():
    x, y, z, weights, rng = _cloud(1)
    U, omega = rng.normal(size=3), rng.normal(size=3)
    u, v, w = _rigid_field(x, y, z, U, omega, REF + (0.1, -0.2, 0.05))
    uu, vv, ww, _, om = _project(x, y, z, u, v, w, weights)
    scale = np.max(np.abs(np.c_[u, v, w]))
    assert np.max(np.abs(np.c_[uu - u, vv - v, ww - w])) < 1e-13 * scale
    assert np.allclose(om, omega, rtol=1e-13, atol=0.0)


def test_projection_preserves_linear_and_angular_momentum():
    x, y, z, weights, rng = _cloud(2)
    u, v, w = rng.normal(size=(3, x.size))
    p0, l0 = _momenta(x, y, z, u, v, w, weights)
    uu, vv, ww, *_ = _project(x, y, z, u, v, w, weights)
    p1, l1 = _momenta(x, y, z, uu, vv, ww, weights)
    assert np.linalg.norm(p1 - p0) <= 1e-12 * np.linalg.norm(p0)
    assert np.linalg.norm(l1 - l0) <= 1e-12 * np.linalg.norm(l0)


def test_the_projected_field_is_one_rigid_motion():
    x, y, z, weights, rng = _cloud(3)
    u, v, w = rng.normal(size=(3, x.size))
    uu, vv, ww, vel, om = _project(x, y, z, u, v, w, weights)
    # U and ω from three particles alone reproduce every particle's velocity
    r = np.c_[x, y, z]
    q = np.c_[uu, vv, ww]
    i, j, k = 0, 1, 2
    # u_j − u_i = ω × (r_j − r_i): two such equations fix ω (least squares over the 6 components)
    A = np.vstack([-_skew(r[j] - r[i]), -_skew(r[k] - r[i])])
    omega3, *_ = np.linalg.lstsq(A, np.r_[q[j] - q[i], q[k] - q[i]], rcond=None)
    U3 = q[i] - np.cross(omega3, r[i] - REF)
    assert np.allclose(omega3, om, rtol=1e-12, atol=1e-13)
    assert np.allclose(U3, vel, rtol=1e-12, atol=1e-13)
    assert np.max(np.abs(U3 + np.cross(omega3, r - REF) - q)) < 1e-12


def _skew(a):
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def _rotation(axis, angle):
    K = _skew(np.asarray(axis) / np.linalg.norm(axis))
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def test_a_tilted_rod_needs_the_full_inertia_tensor():
    """A rod-like cloud (semi-axes 1, 0.1, 0.1) turned off the axes: I has off-diagonal terms, and ω from the
    scalar moment L/(tr I/3) or from I's diagonal alone is wrong, while I⁻¹ L recovers it."""
    x, y, z, weights, rng = _cloud(4, n=400, axes=(1.0, 0.1, 0.1))
    R = _rotation((1.0, 2.0, 0.5), 0.9)
    p = (np.c_[x, y, z] - REF) @ R.T + REF
    x, y, z = p[:, 0].copy(), p[:, 1].copy(), p[:, 2].copy()
    omega = np.array([0.3, -1.1, 0.7])
    u, v, w = _rigid_field(x, y, z, np.array([0.2, 0.0, -0.4]), omega, REF)
    *_, om = _project(x, y, z, u, v, w, weights)
    assert np.allclose(om, omega, rtol=1e-12, atol=1e-13)
    c = (weights[:, None] * p).sum(0) / weights.sum()
    r = p - c
    inertia = (weights * (r * r).sum(1)).sum() * np.eye(3) - np.einsum("i,ij,ik->jk", weights, r, r)
    off = np.abs(inertia - np.diag(np.diag(inertia))).max() / np.abs(np.diag(inertia)).max()
    assert off > 0.2
    L = inertia @ omega
    scalar = L / (np.trace(inertia) / 3.0)
    diagonal = L / np.diag(inertia)
    assert np.linalg.norm(scalar - omega) > 0.3 * np.linalg.norm(omega)
    assert np.linalg.norm(diagonal - omega) > 0.3 * np.linalg.norm(omega)


def test_collinear_particles_turn_about_the_perpendicular_axes_only():
    """All particles on one line: I is of rank 2; the spin about the line is undefined and comes out zero, the
    perpendicular part of ω exactly."""
    rng = np.random.default_rng(5)
    t = np.linspace(-1.0, 1.0, 21)
    axis = np.array([1.0, 2.0, -2.0]) / 3.0
    p = REF + t[:, None] * axis
    x, y, z = p[:, 0].copy(), p[:, 1].copy(), p[:, 2].copy()
    weights = rng.uniform(0.5, 1.5, t.size)
    omega = np.array([0.4, 0.9, -1.3])
    u, v, w = _rigid_field(x, y, z, np.zeros(3), omega, REF)
    *_, om = _project(x, y, z, u, v, w, weights)
    perpendicular = omega - np.dot(omega, axis) * axis
    assert np.allclose(om, perpendicular, rtol=1e-12, atol=1e-12)


def test_one_particle_moves_with_its_velocity_and_does_not_spin():
    x, y, z = np.array([5.1]), np.array([4.0]), np.array([3.0])
    uu, vv, ww, vel, om = _project(x, y, z, np.array([0.3]), np.array([-0.2]), np.array([0.1]), np.ones(1))
    assert np.all(om == 0.0)
    assert (uu[0], vv[0], ww[0]) == (0.3, -0.2, 0.1)


def test_a_held_body_keeps_its_prescribed_motion():
    x, y, z, weights, rng = _cloud(6)
    u, v, w = rng.normal(size=(3, x.size))
    prescribed = ((0.1, 0.2, 0.3), (0.0, 0.0, 2.0))
    uu, vv, ww, vel, om = _project(x, y, z, u, v, w, weights, free=False, prescribed=prescribed)
    assert np.array_equal(vel, prescribed[0]) and np.array_equal(om, prescribed[1])
    eu, ev, ew = _rigid_field(x, y, z, np.array(prescribed[0]), np.array(prescribed[1]), REF)
    assert np.allclose(np.c_[uu, vv, ww], np.c_[eu, ev, ew], rtol=0, atol=1e-15)


def test_force_and_torque_of_a_known_velocity_change():
    """ΔU and a spin-up Δω over Δt: F = M ΔU/Δt, and the torque about X is I_X Δω/Δt with I_X the inertia tensor
    about X (plus, for X off the centre of mass, the moment of the force, (r_c − X) × F)."""
    x, y, z, mass, rng = _cloud(7, axes=(0.6, 0.4, 0.3))
    u0, v0, w0 = rng.normal(size=(3, x.size))
    dU, dOmega, dt = np.array([0.5, -0.3, 0.2]), np.array([1.5, 0.4, -0.8]), 0.01
    du, dv, dw = _rigid_field(x, y, z, dU, dOmega, REF)
    start, parts = _csr(x.size)
    force, torque = np.zeros((1, 3)), np.zeros((1, 3))
    rigid.body_force_and_torque(x, y, z, mass, u0 + du, v0 + dv, w0 + dw, u0, v0, w0, dt, start, parts,
                                REF.reshape(1, 3), force, torque)
    M = mass.sum()
    r = np.c_[x, y, z] - REF
    c = (mass[:, None] * r).sum(0) / M
    # the velocity change of the centre of mass is ΔU + Δω × (r_c − X)
    assert np.allclose(force[0], M * (dU + np.cross(dOmega, c)) / dt, rtol=1e-12, atol=0.0)
    inertia_x = (mass * (r * r).sum(1)).sum() * np.eye(3) - np.einsum("i,ij,ik->jk", mass, r, r)
    expected = inertia_x @ dOmega / dt + np.cross(c, M * dU) / dt
    assert np.allclose(torque[0], expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())


def test_force_and_torque_of_a_pure_spin_up_about_the_centre():
    x, y, z, mass, _ = _cloud(8)
    p = np.c_[x, y, z]
    centre = (mass[:, None] * p).sum(0) / mass.sum()
    dOmega, dt = np.array([0.0, 0.0, 3.0]), 0.02
    du, dv, dw = _rigid_field(x, y, z, np.zeros(3), dOmega, centre)
    zero = np.zeros_like(x)
    start, parts = _csr(x.size)
    force, torque = np.zeros((1, 3)), np.zeros((1, 3))
    rigid.body_force_and_torque(x, y, z, mass, du, dv, dw, zero, zero, zero, dt, start, parts,
                                centre.reshape(1, 3), force, torque)
    r = p - centre
    inertia = (mass * (r * r).sum(1)).sum() * np.eye(3) - np.einsum("i,ij,ik->jk", mass, r, r)
    scale = np.abs(inertia @ dOmega).max() / dt
    assert np.abs(force[0]).max() < 1e-12 * scale
    assert np.allclose(torque[0], inertia @ dOmega / dt, rtol=0, atol=1e-12 * scale)


def test_two_bodies_with_interleaved_particles_are_projected_apart():
    """The CSR picks each body's particles: a held body and a free one whose particles alternate in the arrays."""
    xa, ya, za, wa, rng = _cloud(9, n=100)
    xb, yb, zb, wb, _ = _cloud(10, n=100)
    x, y, z = np.empty(200), np.empty(200), np.empty(200)
    weights = np.empty(200)
    for arr, a, b in ((x, xa, xb + 3.0), (y, ya, yb), (z, za, zb), (weights, wa, wb)):
        arr[0::2], arr[1::2] = a, b
    u, v, w = rng.normal(size=(3, 200))
    start = np.array([0, 100, 200])
    parts = np.r_[np.arange(0, 200, 2), np.arange(1, 200, 2)]
    refs = np.array([REF, REF + (3.0, 0.0, 0.0)])
    vel, om = np.zeros((2, 3)), np.zeros((2, 3))
    prescribed_v, prescribed_o = np.array([[0.1, 0.0, 0.0], [9.0, 9.0, 9.0]]), np.array([[0.0, 1.0, 0.0], [9.0] * 3])
    rigid.rigid_projection(x, y, z, u, v, w, weights, start, parts, refs, np.array([False, True]),
                           prescribed_v, prescribed_o, vel, om)
    assert np.array_equal(vel[0], prescribed_v[0]) and np.array_equal(om[0], prescribed_o[0])
    *_, vel1, om1 = _project(x[1::2].copy(), y[1::2].copy(), z[1::2].copy(), u[1::2].copy(), v[1::2].copy(),
                             w[1::2].copy(), weights[1::2].copy(), ref=refs[1])
    assert np.allclose(vel[1], vel1, rtol=1e-14, atol=1e-15) and np.allclose(om[1], om1, rtol=1e-14, atol=1e-15)
