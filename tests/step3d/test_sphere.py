"""A sphere in the closed cube: at rest when neutrally buoyant, and the initial acceleration of a heavy one
against the added mass of potential flow.

Initial acceleration. From rest, before viscosity acts (t ≪ Re h², where no boundary layer is resolved), a
sphere of density ratio ρ_r accelerates at dw/dt = −(ρ_r − 1) g/(ρ_r + C_m), C_m = 1/2 in unbounded fluid
(Lamb, Hydrodynamics, §92; Brennen 1982, A review of added mass and fluid inertial forces, Naval Civil
Engineering Laboratory CR 82.010, §3). A container raises it: inside a concentric sphere of radius b,
C_m = ½ (1 + 2(a/b)³)/(1 − (a/b)³) (Brennen, §3), 0.558 for the cube's inscribed sphere (b = 1.5 d) at a box of
3 d, so in the cube 0.5 < C_m < 0.558. Measured at d/Δx = 4 (λ_μ = 100, Re = 100, Δt = 10⁻³, body_mass
'geometric'): the first steps carry a discrete transient of the rigid projection (C_m 0.25, 0.35, 0.39, ...
per step, the same per step at Δt = 10⁻² and 10⁻³), then the per-step acceleration settles; over steps 11 to
20 it is −0.40954 at ρ_r = 2 (C_m = 0.4418) and −0.73673 at ρ_r = 5 (C_m = 0.4294): 2.38 % and 1.30 % above
the unbounded value, C_m 12 % and 14 % below ½. The discrete sphere is coarse (33 particles, h = d/4) and its
effective size for the potential flow is not its fill's. Bands: the measured relative errors plus a fifth
(2.9 % and 1.6 %), and C_m's independence of ρ_r within 0.015 (measured 0.0124), which the formula asserts.
At d/Δx = 5 the per-step C_m does not settle within 50 steps (0.61 at step 5, 0.72 at step 50;
docs/space3d.md, The 3-D time step)."""

from __future__ import annotations

import numpy as np

from isphcli.particles import FLUID
from isphcli.step.space3d import run_sphere

from .helpers import sphere_solver


def _settled_acceleration(density_ratio):
    solver = sphere_solver(4, 3.0, density_ratio=density_ratio, dt_max=1e-3)
    series = run_sphere(solver, 1.0, max_steps=20)
    per_step = np.diff(series.w) / np.diff(series.t)
    return float(np.mean(per_step[10:20])), per_step


def test_the_initial_acceleration_of_a_heavy_sphere_has_the_added_mass_of_potential_flow():
    measured = {}
    for density_ratio, band in ((2.0, 0.029), (5.0, 0.016)):
        acceleration, per_step = _settled_acceleration(density_ratio)
        unbounded = -(density_ratio - 1.0) / (density_ratio + 0.5)
        added_mass = -(density_ratio - 1.0) / acceleration - density_ratio
        measured[density_ratio] = added_mass
        print(f"rho_r {density_ratio:g}: dw/dt {acceleration:.5f} (unbounded {unbounded:.5f}, "
              f"{acceleration / unbounded - 1:+.3%}), C_m {added_mass:.4f}; per step {np.round(per_step, 4)}")
        assert abs(acceleration / unbounded - 1.0) < band
        assert abs(per_step[19] - per_step[10]) < 1e-3 * abs(acceleration)  # settled
    assert abs(measured[2.0] - measured[5.0]) < 0.015


def test_a_neutrally_buoyant_sphere_stays_at_rest():
    """Density ratio 1 in the reduced form: no particle feels a body force, and nothing moves, to the bit, over
    20 steps, the implicit viscous and pressure solves included (their right sides are zero)."""
    solver = sphere_solver(4, 2.5, density_ratio=1.0)
    series = run_sphere(solver, 100.0, max_steps=20)
    P = solver.particles
    assert series.steps == 20
    assert np.abs(np.concatenate([P.u, P.v, P.w, P.p])).max() == 0.0
    assert np.abs(series.w).max() == 0.0 and np.abs(series.omega).max() == 0.0


def test_a_neutrally_buoyant_sphere_in_the_full_gravity_form():
    """With the full form the fluid and the sphere both feel g and the pressure must carry ρg. On the sphere's
    particles, off the lattice, the Laplacian of Eq. (15) is not exact for the linear hydrostatic pressure, so
    the sphere is not in equilibrium: measured at d/Δx = 4 in a 2.5 d cube, Re = 1, after 20 steps (t = 1.25),
    the sphere's vertical velocity is −0.0838, 6.7 % of the free fall g t, and the fluid's largest speed 0.0845.
    This is why the reduced form is the default (docs/method.md, Gravity; 2-D's held disc drifts likewise in the
    full form). Band: the measured values plus a fifth, so that a change shows."""
    solver = sphere_solver(4, 2.5, density_ratio=1.0, reynolds=1.0, reduced_gravity=False)
    series = run_sphere(solver, 10.0, max_steps=20)
    P = solver.particles
    fall = abs(series.w[-1]) / series.t[-1]
    speed = float(np.sqrt(P.u ** 2 + P.v ** 2 + P.w ** 2)[P.phase == FLUID].max())
    print(f"full form: w {series.w[-1]:.4e} at t {series.t[-1]:.3f} ({fall:.2%} of g t), fluid speed {speed:.4e}")
    assert fall < 0.081 and speed < 0.102
