"""The sphere's shell fill (``cases/sphere_fill.py``) against the exact sphere, and the fluid lattice cut around it.
Bounds are those measured by benchmarks/sphere_fill.py (docs/space3d_bodies.md), at most 1.5 times the
measured value."""

from __future__ import annotations

import math

import numpy as np
import pytest

from isphcli.cases import sphere_fill as fill
from isphcli.cases.geometry import inside_shape

RESOLUTIONS = (6, 8, 10, 15)


@pytest.fixture(scope="module")
def measured():
    out = {}
    for res in RESOLUTIONS:
        points, volumes = fill.sphere_shells(1.0, 1.0 / res)
        out[res] = (points, volumes, fill.measure_fill(points, volumes, 1.0, 1.0 / res))
    return out


def test_the_volumes_sum_to_the_sphere_and_the_particles_lie_inside(measured):
    for res, (points, volumes, m) in measured.items():
        assert abs(m["volume_error"]) < 1e-14
        assert np.all(np.linalg.norm(points, axis=1) < 0.5)
        # one particle per Δx³, as the fluid lattice (measured 0.9991 to 1.0008)
        assert abs(m["number_density"] - 1.0) < 1.2e-3


def test_the_shells_carry_the_exact_second_moment(measured):
    """At the slabs' RMS radii Σ V_i |r_i|² is the ball's ∫ r² dV = (3/5) V₀ R², so the inertia's trace is exact."""
    for res, (points, volumes, _) in measured.items():
        second = float((volumes * (points * points).sum(axis=1)).sum())
        assert second == pytest.approx(0.6 * (math.pi / 6.0) * 0.25, rel=1e-13)


def test_the_centroid_lies_at_the_centre(measured):
    for res, (_, _, m) in measured.items():
        assert m["centroid_offset"] < 1e-3  # measured 8.7e-4 (d/Δx = 6) down to 2.3e-5 (15)


def test_the_inertia_tensor_is_the_spheres(measured):
    # measured max |I/I₀ − 𝟙| = 1.93e-4 at d/Δx = 10 (the anisotropy of the Fibonacci shells), 6.5e-5 at 15
    assert measured[10][2]["inertia_error"] < 2.5e-4
    assert measured[15][2]["inertia_error"] < 9e-5


def test_the_particles_keep_apart(measured):
    # measured least nearest-neighbour distance 0.878 Δx (d/Δx = 6, 8, 10: the two innermost shells), 0.858 (15)
    assert measured[10][2]["nn_min"] >= 0.87
    assert min(m["nn_min"] for _, _, m in measured.values()) >= 0.85
    assert 0.95 < measured[10][2]["nn_mean"] < 1.0  # measured 0.961


def test_the_fibonacci_shell_is_of_unit_vectors_balanced_in_height():
    for count in (3, 4, 17, 100, 1001):
        p = fill.fibonacci_sphere(count)
        assert np.allclose(np.linalg.norm(p, axis=1), 1.0, rtol=0, atol=1e-15)
        assert abs(p[:, 2].sum()) < 1e-12
    assert np.array_equal(fill.fibonacci_sphere(1), np.zeros((1, 3)))


def test_the_fluid_lattice_is_cut_at_the_sphere_as_the_2d_builder_cuts_at_the_disc():
    dx = 1.0 / 10
    n = 30
    x, y, z = fill.cubic_lattice(n, n, n, dx)
    centre = (1.5, 1.52, 1.45)  # the plane z = 1.45 holds lattice sites
    keep = fill.outside_sphere(x, y, z, centre, 1.0)
    r = np.sqrt((x - centre[0]) ** 2 + (y - centre[1]) ** 2 + (z - centre[2]) ** 2)
    assert np.array_equal(keep, r >= 0.5)
    assert abs((~keep).sum() * dx ** 3 / (math.pi / 6.0) - 1.0) < 0.1
    plane = np.isclose(z, centre[2])
    assert np.array_equal(~keep[plane], inside_shape(x[plane], y[plane], centre[:2], 0.5, 0.5, 0.0))
    wider = fill.outside_sphere(x, y, z, centre, 1.0, clearance=0.5 * dx)
    assert np.array_equal(wider, r >= 0.5 + 0.5 * dx) and (~wider).sum() > (~keep).sum()
