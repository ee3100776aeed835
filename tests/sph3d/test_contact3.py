"""The sphere–wall near-contact kernels (``sph/space3d/contact.py``): the lubrication resistance against Brenner's
(1961) exact force on a sphere approaching a plane, its implicit impulse, the repulsion's mirror gap and the
no-overlap impulse's bound on the next gap."""

from __future__ import annotations

import math

import numpy as np
import pytest

from isphcli.sph.space3d import contact as contact3

RADIUS = 0.5
MU = 0.1
CUTOFF = 0.25
MIN_GAP = 0.0025


def brenner_factor(gap: float, radius: float) -> float:
    """Brenner's (1961) exact resistance of a sphere moving normal to a plane wall in Stokes flow,
    F = 6π μ a U λ, by his series in bipolar coordinates, cosh α = (a + h)/a."""
    alpha = math.acosh((radius + gap) / radius)
    total = 0.0
    for n in range(1, 100000):
        k = 2 * n + 1
        ratio = (2.0 * math.sinh(k * alpha) + k * math.sinh(2.0 * alpha)) / (
            4.0 * math.sinh((n + 0.5) * alpha) ** 2 - k * k * math.sinh(alpha) ** 2)
        term = n * (n + 1) / ((2 * n - 1) * (2 * n + 3)) * (ratio - 1.0)
        total += term
        if n > 10 and abs(term) < 1e-17 * abs(total):
            break
    return 4.0 / 3.0 * math.sinh(alpha) * total


def test_the_brenner_series_gives_his_table():
    # Brenner (1961), Table 1: λ at the distances of the centre D/a = cosh α for α = 0.5, 1, 1.5, 2
    for distance, factor in ((1.1276, 9.2518), (1.5431, 3.0361), (2.3524, 1.8375), (3.7622, 1.4129)):
        assert brenner_factor(distance - 1.0, 1.0) == pytest.approx(factor, abs=2e-3)


@pytest.mark.parametrize("gap_over_radius", [0.005, 0.01, 0.02])
def test_the_lubrication_force_is_brenner_s_to_his_next_order(gap_over_radius):
    """The kernel's unresolved force plus the part the particles resolve (its value at the cutoff) is the
    leading term 6π μ a² U/h of Brenner's exact force; what it leaves out is Cox & Brenner's (1967) next order,
    6π μ a U (ln(a/h)/5 + 0.971): the remainder after the logarithm, measured with the series above at
    h/a ≤ 0.02, is 0.971 to within 0.008 (it grows as h ln h)."""
    gap = gap_over_radius * RADIUS
    unresolved = contact3.lubrication_coefficient(gap, RADIUS, CUTOFF, MIN_GAP, MU)
    leading = unresolved + 6.0 * math.pi * MU * RADIUS ** 2 / CUTOFF
    exact = 6.0 * math.pi * MU * RADIUS * brenner_factor(gap, RADIUS)
    remainder = (exact - leading) / (6.0 * math.pi * MU * RADIUS) - 0.2 * math.log(1.0 / gap_over_radius)
    assert remainder == pytest.approx(0.971, abs=0.008)


def test_the_lubrication_force_stops_at_the_cutoff_and_stops_growing_at_the_smallest_gap():
    assert contact3.lubrication_coefficient(CUTOFF, RADIUS, CUTOFF, MIN_GAP, MU) == 0.0
    assert contact3.lubrication_coefficient(0.9 * CUTOFF, RADIUS, CUTOFF, MIN_GAP, MU) > 0.0
    held = contact3.lubrication_coefficient(MIN_GAP, RADIUS, CUTOFF, MIN_GAP, MU)
    assert contact3.lubrication_coefficient(0.1 * MIN_GAP, RADIUS, CUTOFF, MIN_GAP, MU) == held


def _gaps_at_the_bottom(gap, fluid_box=(3.0, 3.0, 3.0)):
    ref = np.array([[1.5, 1.5, RADIUS + gap]])
    gaps = contact3.empty_gaps(1)
    contact3.wall_gaps(ref, np.array([RADIUS]), np.asarray(fluid_box, np.float64), gaps)
    return gaps


def test_the_wall_gaps_are_the_surface_to_each_face():
    gaps = _gaps_at_the_bottom(0.1)
    assert np.allclose(gaps[0], [1.0, 1.0, 1.0, 1.0, 0.1, 3.0 - 0.6 - RADIUS], rtol=0, atol=1e-15)


def test_the_implicit_lubrication_impulse_is_the_force_over_a_small_step_and_never_reverses_the_approach():
    """Over a step short against the film's relaxation time M/c the impulse is −c U Δt (the force above);
    over a long one backward Euler slows the approach to U/(1 + cΔt/M), never past rest."""
    gap = 0.01
    mass = np.array([1.0])
    c = contact3.lubrication_coefficient(gap, RADIUS, CUTOFF, MIN_GAP, MU)
    for dt in (1e-9, 100.0):
        velocity = np.array([[0.0, 0.0, -1.0]])
        force = np.zeros((1, 3))
        assert contact3.lubrication(_gaps_at_the_bottom(gap), np.array([RADIUS]), velocity, mass,
                                    np.array([True]), CUTOFF, MIN_GAP, MU, dt, force)
        assert velocity[0, 2] == pytest.approx(-1.0 / (1.0 + c * dt), rel=1e-12) and velocity[0, 2] < 0.0
        if dt < 1e-6:
            assert force[0, 2] == pytest.approx(c * 1.0, rel=1e-7)
        assert force[0, 0] == force[0, 1] == 0.0


def test_the_repulsion_meets_the_mirror_image_at_twice_the_gap():
    zeta, stiffness = 0.3, 2.0
    for gap, expected in ((0.2, 0.0), (0.1, stiffness * ((zeta - 0.2) / zeta) ** 2)):
        force = np.zeros((1, 3))
        assert contact3.repulsion(_gaps_at_the_bottom(gap), zeta, stiffness, force) == (expected > 0.0)
        assert force[0, 2] == pytest.approx(expected, rel=1e-14) and force[0, 0] == force[0, 1] == 0.0


@pytest.mark.parametrize("speed", [-0.01, -0.2, -0.5, -2.0])
def test_the_no_overlap_impulse_keeps_the_next_gap_at_the_floor(speed):
    """The midpoint update g + Δt (Uⁿ + U⁺)/2 after the impulse leaves the gap at no less than the floor: a
    sphere closing from a gap above the floor at speeds up to one that covers 0.1 d in the step."""
    gap, floor, dt = 0.01, MIN_GAP, 0.05
    old = np.array([[0.0, 0.0, speed]])
    new = old.copy()
    force = np.zeros((1, 3))
    acted = contact3.keep_apart(_gaps_at_the_bottom(gap), old, new, np.array([2.0]), np.array([True]), floor, dt,
                                force, 20)
    after = gap + 0.5 * dt * (old[0, 2] + new[0, 2])
    assert after >= floor - 1e-15
    assert acted == (gap + dt * speed < floor or gap + 1.5 * dt * speed < floor)
    assert force[0, 2] == pytest.approx(2.0 * (new[0, 2] - old[0, 2]) / dt, rel=1e-12)
