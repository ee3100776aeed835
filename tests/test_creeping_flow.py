"""The creeping-flow references (isphcli/creeping_flow.py): for SDR its exact unbounded limit, convergence,
boundary residual, the small-confinement law, and the torque identity it rests on; for a settling disc the drag of
a cylinder translating in a closed box against Faxén's series. ``pytest -s`` prints the tables.
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from isphcli import creeping_flow as sr

CONFINEMENTS = (0.05, 0.1, 0.125, 0.2, 0.25, 0.3, 0.4, 0.5, 0.6)


def test_unbounded_shear_turns_the_cylinder_at_half_the_shear_rate():
    solution = sr.solve(None)
    cylinder_residual, _ = solution.boundary_residual()
    print(f"\nunbounded: ω/γ̇ + 1/2 = {solution.rotation_rate + 0.5:.1e}, residual {cylinder_residual:.1e} γ̇a, "
          f"condition number {solution.condition_number:.1e}")
    assert abs(solution.rotation_rate + 0.5) <= 1e-8
    assert sr.unbounded_rotation_rate() == solution.rotation_rate
    assert cylinder_residual <= 1e-10


@pytest.mark.parametrize("omega", [0.0, 0.3, -1.0])
def test_unbounded_torque_is_the_exact_one(omega):
    """A cylinder turning at ω in shear γ̇ feels T = 4πμa²(−γ̇/2 − ω) (the rotlet of the relative rotation)."""
    assert sr.solve(None, rotation_rate=omega).torque == pytest.approx(-4.0 * math.pi * (omega + 0.5), abs=1e-9)


def test_the_rate_at_quarter_confinement_does_not_move_with_the_resolution_or_the_wall_length():
    base = sr.DEFAULT_CYLINDER_SOURCES, sr.DEFAULT_WALL_SOURCES_PER_WIDTH, sr.DEFAULT_WALL_HALF_LENGTH
    variants = [("default", base), ("cylinder sources ×2", (2 * base[0], base[1], base[2])),
                ("wall sources ×2", (base[0], 2 * base[1], base[2])),
                ("both ×2", (2 * base[0], 2 * base[1], base[2])), ("X ×1.5", (base[0], base[1], 1.5 * base[2]))]
    rates = {name: sr.confined_rotation_rate(0.25, cylinder_sources=n, wall_sources_per_width=m, wall_half_length=x)
             for name, (n, m, x) in variants}
    reference = rates["default"]
    print("\n| D/W = 0.25 | cylinder sources | wall sources per W | X/W | ω/γ̇ | relative change |")
    print("|---|---|---|---|---|---|")
    for name, (n, m, x) in variants:
        print(f"| {name} | {n} | {m} | {x:g} | {rates[name]:.13f} | {rates[name] / reference - 1:.1e} |")
    for name, rate in rates.items():
        assert abs(rate / reference - 1) <= 1e-9, name  # measured: ~1e-13


@pytest.mark.parametrize("confinement", [0.05, 0.1, 0.25, 0.4, 0.5])
def test_the_boundary_velocity_is_met_between_the_collocation_points(confinement):
    solution = sr.solve(confinement)
    cylinder, walls = solution.boundary_residual()
    print(f"\nD/W = {confinement}: residual {cylinder:.1e} γ̇a on the cylinder, "
          f"{walls / solution.wall_speed:.1e} ΔU/2 on the walls; condition number {solution.condition_number:.1e}")
    assert cylinder <= 1e-6 * solution.wall_speed and walls <= 1e-6 * solution.wall_speed
    assert cylinder <= 1e-9  # in γ̇a, the cylinder's own velocity scale


def test_confinement_slows_the_rotation_monotonically_from_one_half():
    speeds = [-sr.confined_rotation_rate(c) for c in CONFINEMENTS]
    print("\n" + ", ".join(f"D/W = {c}: {s:.10f}" for c, s in zip(CONFINEMENTS, speeds)))
    assert all(0.0 < s < 0.5 for s in speeds)
    assert all(later < earlier for earlier, later in zip(speeds, speeds[1:]))
    assert 0.5 - speeds[0] <= 1e-3


def test_small_confinement_follows_the_walls_first_reflection():
    """ω/γ̇ + 1/2 = K (D/W)² + K₂ (D/W)⁴ + K₃ (D/W)⁶ fitted at small D/W; K against the reflection integral."""
    confinement = np.array([0.02, 0.04, 0.06, 0.08])
    excess = np.array([sr.confined_rotation_rate(c) + 0.5 for c in confinement])
    fitted = np.polynomial.polynomial.polyfit(confinement ** 2, excess / confinement ** 2, 2)
    coefficient = sr.small_confinement_coefficient()
    print(f"\nfitted K = {fitted[0]:.10f}, K₂ = {fitted[1]:.4f}; first reflection K = {coefficient:.10f}")
    assert sr.small_confinement_coefficient(400) == pytest.approx(coefficient, rel=1e-13)
    assert fitted[0] == pytest.approx(coefficient, rel=1e-6)  # measured: 2e-9


@pytest.mark.parametrize("confinement", [0.25, 0.5])
def test_the_free_rate_is_the_one_of_zero_torque_in_the_resistance_form(confinement):
    """T(ω) is linear: from the torques at ω = 0 and ω = 1 the zero-torque rate is −T(0)/(T(1) − T(0))."""
    at_rest = sr.solve(confinement, rotation_rate=0.0).torque
    turning = sr.solve(confinement, rotation_rate=1.0).torque
    free = sr.solve(confinement)
    assert abs(free.torque) <= 1e-12 * abs(at_rest)
    assert -at_rest / (turning - at_rest) == pytest.approx(free.rotation_rate, rel=1e-10)


def _contour_torque(solution: sr.StokesSolution, radius: float, points: int = 256) -> float:
    """∮ x × (σ·n) ds on the circle r = radius: the torque the fluid outside it exerts on what is inside, from the
    Stokeslets' stress σ′_ik = −(1/π) Σ r_i r_k (r·f)/|r|⁴ plus the uniform Couette stress (which adds no torque)."""
    theta = 2.0 * np.pi * np.arange(points) / points
    normal = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    x = radius * normal
    r = x[:, None, :] - solution.sources[None, :, :]
    r2 = np.sum(r * r, axis=2)
    r_dot_f = np.sum(r * solution.forces[None, :, :], axis=2)
    r_dot_n = np.sum(r * normal[:, None, :], axis=2)
    traction = -np.sum((r_dot_f * r_dot_n / r2 ** 2)[:, :, None] * r, axis=1) / np.pi
    traction += normal[:, ::-1]  # σ∞ = [[−p, 1], [1, −p]]: the pressure part exerts no torque
    moment = x[:, 0] * traction[:, 1] - x[:, 1] * traction[:, 0]
    return float(np.sum(moment) * 2.0 * np.pi * radius / points)


def test_the_torque_is_carried_by_the_sources_inside_the_cylinder():
    """The stress on a circle between the cylinder and the walls gives the same torque as −Σ x_k × f_k over the
    cylinder's own sources: the wall sources and the undisturbed flow contribute none."""
    held = sr.solve(0.25, rotation_rate=0.0)
    assert held.torque < 0.0  # the shear's vorticity drags it clockwise
    for radius in (1.5, 2.5):
        assert _contour_torque(held, radius) == pytest.approx(held.torque, rel=1e-9)
        assert abs(_contour_torque(sr.solve(0.25), radius)) <= 1e-9 * abs(held.torque)


def test_a_periodic_row_of_cylinders_far_apart_turns_like_a_single_one():
    """Periodic Stokeslets enforce the walls over a whole period, with no cut ends: an independent check of the
    truncated walls. Cylinders 8 W apart feel each other by ~exp(−4.21 × 8); 2 W apart (the periodic box of
    configs/sdr.yaml) by ~1e-4."""
    for confinement in (0.25, 0.5):
        single = sr.confined_rotation_rate(confinement)
        row = sr.solve(confinement, period_over_width=8.0)
        box = sr.confined_rotation_rate(confinement, period_over_width=2.0)
        print(f"\nD/W = {confinement}: single {single:.12f}, row L = 8W {row.rotation_rate:.12f}, "
              f"row L = 2W {box:.12f} ({box / single - 1:.1e})")
        assert row.rotation_rate == pytest.approx(single, rel=1e-10)
        assert max(row.boundary_residual()) <= 1e-9
        assert abs(box / single - 1) < 1e-2


@pytest.mark.parametrize("confinement", [0.05, 0.1, 0.125, 0.25])
def test_a_translating_cylinder_in_a_long_closed_box_feels_faxen_s_drag(confinement):
    """Two routes to one number: fundamental solutions in a closed box 4 W long (its ends felt by ~exp(−8.4))
    against Faxén's series for an unbounded channel (measured within 3.3e-5 at D/W = 0.25, 9e-6 at 0.125)."""
    box = sr.confined_translation_drag(confinement)
    series = sr.faxen_translation_drag(confinement)
    print(f"\nD/W = {confinement}: closed box {box:.9f}, Faxén {series:.9f} ({box / series - 1:+.1e})")
    assert box == pytest.approx(series, rel=1e-4)


def test_the_drag_in_the_box_does_not_move_with_the_sources_or_the_box_length():
    base = sr.confined_translation_drag(0.125)
    for variant in (dict(cylinder_sources=128), dict(wall_sources_per_width=64), dict(box_half_length=3.0)):
        assert sr.confined_translation_drag(0.125, **variant) == pytest.approx(base, rel=1e-10), variant


def test_end_walls_one_width_away_barely_add_drag():
    """The ends hold the return flow back and add drag, but at one width from the cylinder only 1.6e-6 of it
    (measured): a box 2 W long stands for the unbounded channel in the settling tests."""
    long_box = sr.confined_translation_drag(0.125)
    short = sr.confined_translation_drag(0.125, box_half_length=1.0)
    assert long_box < short < long_box * (1 + 1e-5)


def test_the_reference_imports_neither_numba_nor_the_solver():
    code = ("import sys, isphcli.creeping_flow; "
            "loaded = [m for m in sys.modules if m.split('.')[0] == 'numba' or m.startswith(('isphcli.sph', "
            "'isphcli.step', 'isphcli.simulation', 'isphcli.studies'))]; print(loaded); assert not loaded")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=Path(sr.__file__).resolve().parents[1])
