"""A fluid at rest in the closed cube under gravity (ρ_f = g = H = 1, Re = 1): u ≡ 0 and ∂p/∂z = −ρg.

With the full gravity form the pressure solve carries the hydrostatic pressure. The step does not reach it
exactly: ∇·u* jumps at the walls (u* = Δt g in the fluid, 0 at the walls), and the Laplacian of Eq. (15) is
not the divergence of the corrected gradient there, so the step settles at a small steady circulation whose
pressure carries ∇·u/Δt (docs/space3d.md, The 3-D time step). Measured at 8 and 12 across after 50 and 115
steps of the explicit predictor's own Δt (t ≈ 0.1): largest fluid speed 4.595e-3 and 1.647e-3 (√(gH) units),
fitted ∂p/∂z −0.9110 and −0.9629. The 2-D box at 8 across gives 2.158e-3 and −0.9924 (Laplacian form); the
3-D cube periodic along x gives 2.139e-3 and −0.9918: the walls of a third axis (its edges and corners)
account for the difference. Bands: the measured values plus a fifth of their distance from the exact ones."""

from __future__ import annotations

import numpy as np

from isphcli.particles import FLUID

from .helpers import box_solver


def _settle(across, steps):
    solver = box_solver(across, viscous="explicit")
    dt = solver.time_step()
    for _ in range(steps):
        solver.advance(dt)  # the step's own Δt throughout: a shortened last step would move p by ∇·u/Δt
    P = solver.particles
    fluid = P.phase == FLUID
    speed = float(np.sqrt(P.u ** 2 + P.v ** 2 + P.w ** 2)[fluid].max())
    slope = float(np.polyfit(P.z[fluid], P.p[fluid], 1)[0])
    return speed, slope, steps * dt


def test_the_fluid_at_rest_stays_at_rest_with_the_hydrostatic_pressure_gradient():
    coarse_speed, coarse_slope, t = _settle(8, 50)
    fine_speed, fine_slope, t_fine = _settle(12, 115)
    print(f"8 across, t = {t:.4f}: max speed {coarse_speed:.4e}, dp/dz {coarse_slope:.4f}; "
          f"12 across, t = {t_fine:.4f}: {fine_speed:.4e}, {fine_slope:.4f}")
    assert coarse_speed < 5.6e-3 and fine_speed < 2.0e-3
    assert abs(coarse_slope + 1.0) < 0.107 and abs(fine_slope + 1.0) < 0.045
    assert fine_speed < coarse_speed / 2.5 and abs(fine_slope + 1.0) < abs(coarse_slope + 1.0) / 2.0  # order ≈ 2


def test_the_reduced_form_is_exact():
    """The reduced form applies (1 − ρ_f/ρ⁰) g = 0 to the fluid and adds ρ_f g·(r − r_top) to the pressure it
    reports: nothing moves, and the reported pressure's gradient is −ρg to round-off."""
    solver = box_solver(8, reduced_gravity=True, viscous="implicit")
    for _ in range(5):
        solver.advance(solver.time_step())
    P = solver.particles
    fluid = P.phase == FLUID
    assert np.abs(np.concatenate([P.u, P.v, P.w])).max() == 0.0
    slope = np.polyfit(P.z[fluid], solver.reported_pressure()[fluid], 1)[0]
    assert abs(slope + 1.0) < 1e-12
