"""Particle shifting (Eq. 20, isphcli/sph/shifting.py::shifting_displacement): δr_i = ε r̄_i² |u|_max Δt Σ_j r_ij/r_ij³,
by its exact values on configurations where the sum is known."""

import numpy as np

from isphcli.sph import shifting
from isphcli.sph.neighbors import Box, NeighborList


def _shift(x, y, movable, coefficient=0.5, speed=2.0, dt=0.01, support=0.3, periodic=False, length=1.0):
    box = Box(0.0, 0.0, length, length, periodic, periodic)
    nl = NeighborList(x.size, box, support, 0.0)
    nl.build(x, y)
    out_x, out_y = np.full(x.size, np.nan), np.full(x.size, np.nan)
    shifting.shifting_displacement(x, y, box.as_tuple(), nl.start, nl.index, support, movable, coefficient, speed,
                                   dt, out_x, out_y)
    return out_x, out_y


def test_two_particles_push_each_other_apart_by_epsilon_u_dt():
    """One neighbour at distance r: r̄ = r and Σ r_ij/r³ = e_ij/r², so δr_i = ε |u|_max Δt e_ij exactly, away from j;
    a particle that is not movable (a wall's or a body's) is not shifted."""
    x, y = np.array([0.40, 0.52]), np.array([0.50, 0.55])
    e = np.array([x[0] - x[1], y[0] - y[1]]) / np.hypot(x[0] - x[1], y[0] - y[1])
    sx, sy = _shift(x, y, np.array([True, False]), coefficient=0.5, speed=2.0, dt=0.01)
    assert np.allclose([sx[0], sy[0]], 0.5 * 2.0 * 0.01 * e, rtol=1e-12, atol=0.0)
    assert sx[1] == 0.0 and sy[1] == 0.0


def test_a_uniform_periodic_lattice_is_not_shifted_and_a_displaced_particle_is_pushed_back():
    n = 20
    dx = 1.0 / n
    g = (np.arange(n) + 0.5) * dx
    x, y = (a.ravel().copy() for a in np.meshgrid(g, g, indexing="ij"))
    movable = np.ones(x.size, np.bool_)
    sx, sy = _shift(x, y, movable, support=3.3 * dx, periodic=True)  # no lattice distance at the cut-off
    scale = 0.5 * 2.0 * 0.01
    assert np.abs(np.hypot(sx, sy)).max() < 1e-12 * scale
    k = (n // 2) * n + n // 2
    x[k] += 0.2 * dx  # towards its right neighbour: the shift points back, to the left
    sx, sy = _shift(x, y, movable, support=3.3 * dx, periodic=True)  # no lattice distance at the cut-off
    assert sx[k] < -0.1 * scale * 0.2 and abs(sy[k]) < 1e-12 * scale
