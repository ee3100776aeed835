"""A body's orientation as a unit quaternion and its rigid placement (``sph/space3d/rigid.py``)."""

import math

import numpy as np

from isphcli.sph.space3d import rigid


def _skew(a):
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def _rodrigues(axis, angle):
    n = np.asarray(axis, float) / np.linalg.norm(axis)
    K = _skew(n)
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def _matrix(q):
    out = np.zeros((3, 3))
    rigid.rotation_matrix(q, out)
    return out


def test_constant_spin_about_a_fixed_axis_gives_the_exact_angle():
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    rate, dt, steps = 2.7, 1e-3, 10_000
    q = np.array([[1.0, 0.0, 0.0, 0.0]])
    omega = (rate * axis).reshape(1, 3)
    worst = 0.0
    for _ in range(steps):
        rigid.integrate_orientation(q, omega, dt)
        worst = max(worst, abs(np.dot(q[0], q[0]) - 1.0))
    assert worst < 1e-14
    angle = rate * dt * steps
    expected = np.r_[math.cos(0.5 * angle), math.sin(0.5 * angle) * axis]
    assert np.max(np.abs(q[0] - expected)) < 1e-12
    assert np.max(np.abs(_matrix(q[0]) - _rodrigues(axis, angle))) < 1e-12


def test_composed_rotations_about_different_axes_match_the_matrix_product():
    rng = np.random.default_rng(0)
    q = np.array([[1.0, 0.0, 0.0, 0.0]])
    product = np.eye(3)
    for _ in range(50):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        rate, dt = rng.uniform(0.1, 5.0), rng.uniform(1e-3, 0.5)
        rigid.integrate_orientation(q, (rate * axis).reshape(1, 3), dt)
        # ω in the world frame: each new rotation acts after the ones before
        product = _rodrigues(axis, rate * dt) @ product
        assert abs(np.dot(q[0], q[0]) - 1.0) < 1e-14
    assert np.max(np.abs(_matrix(q[0]) - product)) < 1e-12


def test_the_rotation_matrix_is_orthogonal_and_no_spin_keeps_the_orientation():
    rng = np.random.default_rng(1)
    q = rng.normal(size=(1, 4))
    q /= np.linalg.norm(q)
    R = _matrix(q[0])
    assert np.max(np.abs(R @ R.T - np.eye(3))) < 1e-15 and abs(np.linalg.det(R) - 1.0) < 1e-14
    before = q.copy()
    rigid.integrate_orientation(q, np.zeros((1, 3)), 0.1)
    # the renormalisation's rounding only: an ulp of 1
    assert np.max(np.abs(q - before)) <= np.spacing(1.0)


def test_rigid_placement_keeps_every_distance_after_many_rotations():
    rng = np.random.default_rng(2)
    n = 200
    offsets = rng.uniform(-0.5, 0.5, size=(n, 3))
    ox, oy, oz = offsets[:, 0].copy(), offsets[:, 1].copy(), offsets[:, 2].copy()
    start, parts = np.array([0, n]), np.arange(n)
    ref = np.array([[2.0, 3.0, 4.0]])
    q = np.array([[1.0, 0.0, 0.0, 0.0]])
    x, y, z = np.zeros(n), np.zeros(n), np.zeros(n)
    reference = np.linalg.norm(offsets[:, None, :] - offsets[None, :, :], axis=2)
    for _ in range(2000):
        rigid.integrate_orientation(q, rng.normal(size=(1, 3)) * 3.0, rng.uniform(0.01, 0.3))
        ref += rng.normal(size=(1, 3)) * 0.01
    rigid.place_rigid(start, parts, ox, oy, oz, ref, q, x, y, z)
    p = np.c_[x, y, z]
    distances = np.linalg.norm(p[:, None, :] - p[None, :, :], axis=2)
    assert np.max(np.abs(distances - reference)) < 1e-12
    assert np.max(np.abs(p.mean(0) - ref[0] - _matrix(q[0]) @ offsets.mean(0))) < 1e-14


def test_placement_from_a_drifted_quaternion_is_still_rigid():
    """R(q) is formed with 2/|q|², so even a quaternion off unit norm places the body as a rotation."""
    rng = np.random.default_rng(3)
    n = 50
    offsets = rng.uniform(-0.5, 0.5, size=(n, 3))
    q = np.array([[0.7, 0.2, -0.4, 0.9]]) * 1.3
    x, y, z = np.zeros(n), np.zeros(n), np.zeros(n)
    rigid.place_rigid(np.array([0, n]), np.arange(n), offsets[:, 0].copy(), offsets[:, 1].copy(),
                      offsets[:, 2].copy(), np.zeros((1, 3)), q, x, y, z)
    p = np.c_[x, y, z]
    assert np.max(np.abs(np.linalg.norm(p, axis=1) - np.linalg.norm(offsets, axis=1))) < 1e-14
