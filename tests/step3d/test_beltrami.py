"""The decaying Beltrami (ABC) flow on a triply periodic cube (isphcli/analytic.py::beltrami), the 3-D step's
time-dependent viscous check (issue #37): u = (sin kz + cos ky, sin kx + cos kz, sin ky + cos kx) e^{−k²t/Re}
with p = −|u|²/2 solves the Navier–Stokes equations, its advection term being the gradient the pressure
balances. One wavelength across the unit cube, k = 2π, Re = 1, h = Δx, the step's default numerics otherwise
(the second-moment normalisation of the Laplacian). The stages run at the fixed lattice positions, not moved:
the viscous predictor (``ViscousPredictor3``, the implicit Laplacian-form system of
``sph/space3d/assembly.py::viscous_system``, backward Euler) for the decay, the pressure projection
(``PressureProjection3``, Eqs. 22 to 25) for the pressure. Both run on the periodic cube as they are.

Errors are relative L2 over the three components (or of p less its mean), orders between successive
resolutions (``analytic.observed_order``); the jittered lattice moves each coordinate by up to 0.1 Δx (seed 11).
The measured values are in docs/results.md (3-D: the decaying Beltrami flow, benchmarks/beltrami3d.py); each bound
is the measured error plus 5 %. The errors are bitwise the same on one and two threads, and the solvers'
tolerances at 10⁻⁹ instead of 10⁻¹² move them by 3e-8 of themselves (jittered, 12 per wavelength): the margin
passes any such change and trips on a change of the discretisation that costs 5 % of the error."""

from __future__ import annotations

import math

import numpy as np

from isphcli import analytic
from isphcli.cases.space3d import periodic_cube
from isphcli.step.space3d import StepSolver3
from isphcli.step.space3d.settings import default_numerics
from isphcli.step.timer import PhaseTimer

K = 2.0 * math.pi
RE = 1.0
DECAY = 0.2  # νk²T: the amplitude falls to e^{−0.2} = 0.82
ACROSS = (8, 12, 16)  # particles per wavelength


def _solver(across, jitter=0.0):
    return StepSolver3(periodic_cube(across, jitter=jitter, seed=11), reynolds=RE, gravity=(0.0, 0.0, 0.0),
                       numerics=default_numerics(viscous="implicit", shifting=0.0, viscous_tolerance=1e-12,
                                                 pressure_tolerance=1e-12))


def _decayed(solver, steps):
    """The velocity after ``steps`` viscous predictor steps of Δt = T/steps from the Beltrami flow at t = 0, each
    step's u* the next step's uⁿ; and the exact one at T = DECAY/(νk²)."""
    P, V = solver.particles, solver.viscous
    end = DECAY * RE / (K * K)
    dt = end / steps
    P.u[:], P.v[:], P.w[:] = analytic.beltrami(P.x, P.y, P.z, 0.0, K, RE)
    for _ in range(steps):
        V.begin(dt)
        V.predict(P.x, P.y, P.z, dt)
        P.u[:], P.v[:], P.w[:] = V.us, V.vs, V.ws
    return np.concatenate([P.u, P.v, P.w]), np.concatenate(analytic.beltrami(P.x, P.y, P.z, end, K, RE))


def _amplitude(numeric, exact):
    """The least-squares multiple of the exact field in the numeric one, less 1: the error of the decay alone."""
    return float(np.dot(numeric, exact) / np.dot(exact, exact)) - 1.0


def _decay_errors(jitter, steps):
    errors, amplitudes = [], []
    for n in ACROSS:
        numeric, exact = _decayed(_solver(n, jitter), steps)
        errors.append(analytic.relative_l2(numeric, exact))
        amplitudes.append(_amplitude(numeric, exact))
    return errors, amplitudes


def test_the_viscous_predictor_decays_the_beltrami_flow_at_second_order_in_space():
    """200 steps, νk²Δt = 10⁻³: backward Euler's own error, (νk²)²TΔt/2 = 10⁻⁴ relative, is below 3 % of the
    finest spatial error. On the lattice the modes are the operator's eigenvectors, so the error is the decay
    rate's alone (measured 1.398e-2, 6.397e-3, 3.668e-3 at 8, 12, 16 per wavelength; orders 1.93, 1.93; at 800
    steps 1.392e-2 to 3.595e-3 and 1.620e-3 at 24, orders 1.94, 1.96, 1.97), the amplitude high (the discrete
    rate below νk²)."""
    errors, amplitudes = _decay_errors(0.0, 200)
    orders = analytic.observed_order(errors, ACROSS)
    print("errors", [f"{e:.4e}" for e in errors], "amplitude", [f"{a:+.4e}" for a in amplitudes], "orders",
          [f"{p:.3f}" for p in orders])
    assert all(e < 1.05 * m for e, m in zip(errors, (1.398e-2, 6.397e-3, 3.668e-3)))
    assert all(p >= 1.8 for p in orders)
    assert all(a > 0.99 * e for a, e in zip(amplitudes, errors))  # the decay's error alone, too slow a decay


def test_the_order_survives_a_jittered_lattice_in_the_decay_rate_not_in_the_scatter():
    """Jitter 0.1 Δx: the decay's own error (the amplitude) keeps second order (measured +1.409e-2, +6.504e-3,
    +3.812e-3; orders 1.91, 1.86), while the disorder scatters part of the mode into others (the part of the
    error orthogonal to the exact field, 9.3e-3, 8.7e-3, 7.2e-3; 4.7e-3 at 24 per wavelength), so that the
    L2 error converges at about first order (measured 1.686e-2, 1.086e-2, 8.141e-3; orders 1.08, 1.00)."""
    errors, amplitudes = _decay_errors(0.1, 200)
    orders = analytic.observed_order(errors, ACROSS)
    amplitude_orders = analytic.observed_order([abs(a) for a in amplitudes], ACROSS)
    print("errors", [f"{e:.4e}" for e in errors], "amplitude", [f"{a:+.4e}" for a in amplitudes], "orders",
          [f"{p:.3f}" for p in orders], [f"{p:.3f}" for p in amplitude_orders])
    assert all(e < 1.05 * m for e, m in zip(errors, (1.686e-2, 1.086e-2, 8.141e-3)))
    assert all(p >= 1.8 for p in amplitude_orders)
    assert all(p >= 0.9 for p in orders)


def test_the_viscous_predictor_time_error_is_backward_eulers():
    """16 per wavelength, 10, 20 and 40 steps (νk²Δt = 0.02, 0.01, 0.005). The difference of the runs at Δt and
    Δt/2 is backward Euler's error difference, (νk²)²TΔt/4 relative to leading order: measured 0.951 and 0.960
    of it (first order: the two differences' ratio 1.98, order 0.99). The 4 % below 1 is the discrete decay rate,
    1.8 % below νk² on this lattice (the spatial test's error 3.67e-3 = 0.2 × 1.8 %), which enters squared."""
    solver = _solver(16)
    runs = [_decayed(solver, steps) for steps in (10, 20, 40)]
    exact = runs[0][1]
    differences = [float(np.linalg.norm(a[0] - b[0]) / np.linalg.norm(exact)) for a, b in zip(runs, runs[1:])]
    dt = [DECAY / steps for steps in (10, 20)]  # νk²Δt
    coefficients = [d / (DECAY * x / 4.0) for d, x in zip(differences, dt)]
    order = math.log(differences[0] / differences[1]) / math.log(2.0)
    print("differences", [f"{d:.4e}" for d in differences], "of the leading term", [f"{c:.4f}" for c in coefficients],
          f"order {order:.3f}")
    assert all(0.93 < c < 0.99 for c in coefficients)
    assert 0.95 < order < 1.05


def _projected(across, jitter, dt=1e-3):
    """One projection of u* = u − Δt (u·∇)u, u the Beltrami flow at t = 0 and its advection term the exact one:
    the pressure's relative error (p less its mean against −|u|²/2 less its), and what of Δt (u·∇)u the corrected
    velocity keeps, ‖uⁿ⁺¹ − u‖/‖Δt (u·∇)u‖."""
    solver = _solver(across, jitter)
    P = solver.particles
    u = analytic.beltrami(P.x, P.y, P.z, 0.0, K, RE)
    advection = analytic.beltrami_advection(P.x, P.y, P.z, 0.0, K, RE)
    us, vs, ws = (np.ascontiguousarray(a - dt * b) for a, b in zip(u, advection))
    solver.projection.project(P.x, P.y, P.z, us, vs, ws, us, vs, ws, dt, PhaseTimer())
    exact = analytic.beltrami_pressure(P.x, P.y, P.z, 0.0, K, RE)
    pressure_error = analytic.relative_l2(P.p - P.p.mean(), exact - exact.mean())
    step = dt * np.concatenate(advection)
    kept = float(np.linalg.norm(np.concatenate([P.u, P.v, P.w]) - np.concatenate(u)) / np.linalg.norm(step))
    return pressure_error, kept


def test_the_projection_gives_the_bernoulli_pressure_of_the_beltrami_flow():
    """On the lattice the projection of u* (its divergence −Δt ∇·(u·∇)u, Δt = 10⁻³) gives p = −|u|²/2 at second
    order (measured 0.1387, 0.06295, 0.03566 at 8, 12, 16 per wavelength; orders 1.95, 1.98; 0.01593 at 24, 1.99):
    p's modes have wavenumbers up to 2k, four and more particles per wavelength at the coarsest. The corrected
    velocity keeps 0.356, 0.176, 0.103 of the advection term (orders 1.74, 1.87): the corrected gradient of the
    discrete p against the exact gradient."""
    pressure, kept = zip(*(_projected(n, 0.0) for n in ACROSS))
    orders = analytic.observed_order(pressure, ACROSS)
    kept_orders = analytic.observed_order(kept, ACROSS)
    print("pressure", [f"{e:.4e}" for e in pressure], [f"{p:.3f}" for p in orders], "kept",
          [f"{e:.4e}" for e in kept], [f"{p:.3f}" for p in kept_orders])
    assert all(e < 1.05 * m for e, m in zip(pressure, (0.1387, 0.06295, 0.03566)))
    assert all(p >= 1.8 for p in orders)
    assert all(e < 1.05 * m for e, m in zip(kept, (0.3563, 0.1761, 0.1028)))
    assert all(p >= 1.6 for p in kept_orders)


def test_the_projection_keeps_second_order_on_a_jittered_lattice():
    """Jitter 0.1 Δx: larger errors at the coarse end, the order above 2 (measured 0.3440, 0.1160, 0.05687;
    orders 2.68, 2.48; 0.02063 at 24, 2.50): the disorder's share of the error falls as the resolution grows."""
    pressure, kept = zip(*(_projected(n, 0.1) for n in ACROSS))
    orders = analytic.observed_order(pressure, ACROSS)
    print("pressure", [f"{e:.4e}" for e in pressure], [f"{p:.3f}" for p in orders], "kept",
          [f"{e:.4e}" for e in kept])
    assert all(e < 1.05 * m for e, m in zip(pressure, (0.3440, 0.1160, 0.05687)))
    assert all(p >= 1.8 for p in orders)
