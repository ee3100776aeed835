"""Particle shifting in 3-D (Eq. 20, isphcli/sph/space3d/shifting.py::shifting_displacement):
δr_i = ε r̄_i² |u|_max Δt Σ_j r_ij/r_ij³, by its exact values where the sum is known, and its effect on a random
cloud."""

import numpy as np
from scipy.spatial import cKDTree

from isphcli.sph.space3d import shifting
from isphcli.sph.space3d.neighbors import Box3, NeighborList3


def _shift(x, y, z, movable, coefficient=0.5, speed=2.0, dt=0.01, support=0.3, periodic=False, length=1.0):
    box = Box3(0.0, 0.0, 0.0, length, length, length, periodic, periodic, periodic)
    nl = NeighborList3(x.size, box, support, 0.0)
    nl.build(x, y, z)
    out = [np.full(x.size, np.nan) for _ in range(3)]
    shifting.shifting_displacement(x, y, z, box.as_tuple(), nl.start, nl.index, support, movable, coefficient, speed,
                                   dt, *out)
    return np.array(out)


def _lattice(n):
    g = (np.arange(n) + 0.5) / n
    return [a.ravel().copy() for a in np.meshgrid(g, g, g, indexing="ij")]


def test_two_particles_push_each_other_apart_by_epsilon_u_dt():
    """One neighbour at distance r: r̄ = r and Σ r_ij/r³ = e_ij/r², so δr_i = ε |u|_max Δt e_ij exactly, away from j,
    for both particles; a particle that is not movable (a wall's or a body's) is not shifted."""
    x, y, z = np.array([0.40, 0.52]), np.array([0.50, 0.55]), np.array([0.45, 0.38])
    d = np.array([x[0] - x[1], y[0] - y[1], z[0] - z[1]])
    e = d / np.linalg.norm(d)
    s = _shift(x, y, z, np.array([True, True]), coefficient=0.5, speed=2.0, dt=0.01)
    assert np.allclose(s[:, 0], 0.5 * 2.0 * 0.01 * e, rtol=1e-12, atol=0.0)
    assert np.allclose(s[:, 1], -0.5 * 2.0 * 0.01 * e, rtol=1e-12, atol=0.0)
    held = _shift(x, y, z, np.array([True, False]), coefficient=0.5, speed=2.0, dt=0.01)
    assert np.array_equal(held[:, 0], s[:, 0]) and np.all(held[:, 1] == 0.0)


def test_the_displacement_scales_with_the_speed_and_the_step():
    """|u|_max Δt is the only scale of the displacement (Eq. 20 has no other cap): doubling |u|_max or Δt doubles
    δr, at |u|_max = 0 nothing moves, and no particle moves by more than ε |u|_max Δt r̄_i²/r_min² Σ_j 1, here
    checked on a jittered lattice against the bound with r_min the least pair distance."""
    n = 8
    x, y, z = _lattice(n)
    rng = np.random.default_rng(2)
    for a in (x, y, z):
        a += 0.2 / n * rng.uniform(-1, 1, a.size)
        a %= 1.0
    movable = rng.uniform(size=x.size) < 0.7
    support = 3.0 / n
    base = _shift(x, y, z, movable, 0.04, 1.0, 0.01, support, periodic=True)
    assert np.all(base[:, ~movable] == 0.0) and np.abs(base[:, movable]).max() > 0.0
    assert np.allclose(_shift(x, y, z, movable, 0.04, 2.0, 0.01, support, periodic=True), 2.0 * base,
                       rtol=1e-14, atol=0.0)
    assert np.allclose(_shift(x, y, z, movable, 0.04, 1.0, 0.02, support, periodic=True), 2.0 * base,
                       rtol=1e-14, atol=0.0)
    assert np.all(_shift(x, y, z, movable, 0.04, 0.0, 0.01, support, periodic=True) == 0.0)
    tree = cKDTree(np.c_[x, y, z], boxsize=1.0)
    r_min = tree.query(np.c_[x, y, z], k=2)[0][:, 1].min()
    neighbours = tree.query_ball_point(np.c_[x, y, z], support, return_length=True) - 1
    bound = 0.04 * 1.0 * 0.01 * support ** 2 / r_min ** 2 * neighbours
    assert np.all(np.linalg.norm(base, axis=0) <= bound)


def test_a_uniform_periodic_lattice_is_not_shifted_and_a_displaced_particle_is_pushed_back():
    n = 10
    dx = 1.0 / n
    x, y, z = _lattice(n)
    movable = np.ones(x.size, np.bool_)
    support = 3.3 * dx  # no lattice distance at the cut-off (3Δx is one, √10 Δx the next)
    s = _shift(x, y, z, movable, support=support, periodic=True)
    scale = 0.5 * 2.0 * 0.01
    assert np.linalg.norm(s, axis=0).max() < 1e-12 * scale  # measured 6.2e-14 of it
    k = ((n // 2) * n + n // 2) * n + n // 2
    z[k] += 0.2 * dx  # towards its neighbour above: the shift points back, down
    s = _shift(x, y, z, movable, support=support, periodic=True)
    assert s[2, k] < -0.1 * scale * 0.2 and np.hypot(s[0, k], s[1, k]) < 1e-12 * scale


def _spread(x, y, z):
    """std/mean of the nearest-neighbour distance in the periodic unit cube, and its least value."""
    d = cKDTree(np.c_[x, y, z], boxsize=1.0).query(np.c_[x, y, z], k=2)[0][:, 1]
    return d.std() / d.mean(), d.min()


def test_shifting_evens_out_a_random_cloud():
    """n³ = 512 uniformly random points in the periodic unit cube (Δx = 1/8, support 3Δx), shifted 20 times with
    ε |u|_max Δt = 0.005 Δx and the neighbour list rebuilt each time: the nearest-neighbour distance's spread
    (std/mean) falls from 0.359 to 0.058 and its least value from 0.043 Δx to 0.76 Δx (measured; asserted with about a
    third to spare)."""
    n = 8
    dx = 1.0 / n
    rng = np.random.default_rng(1)
    x, y, z = (rng.uniform(0.0, 1.0, n ** 3) for _ in range(3))
    before, least_before = _spread(x, y, z)
    movable = np.ones(x.size, np.bool_)
    for _ in range(20):
        s = _shift(x, y, z, movable, 0.04, 1.0, 0.125 * dx, 3 * dx, periodic=True)
        x, y, z = ((a + d) % 1.0 for a, d in zip((x, y, z), s))
    after, least_after = _spread(x, y, z)
    print(f"spread {before:.4f} -> {after:.4f}, least {least_before / dx:.4f} -> {least_after / dx:.4f} dx")
    assert before > 0.3
    assert after < 0.075
    assert least_after > 0.6 * dx
