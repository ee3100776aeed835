"""The implicit viscous predictor on the channel start-up flows, at a time step ten times the explicit
viscous limit (issue: implicit viscosity, validation before any speed claim)."""

import dataclasses

import numpy as np
import pytest

from isphcli import analytic
from .runner import frame_at, load, run

TIMES = (0.02, 0.05, 0.1)


@pytest.mark.parametrize("case", ["poiseuille", "couette"])
def test_implicit_startup_at_ten_times_the_explicit_limit(case):
    resolution = 20
    h = 1.0 / resolution
    explicit_limit = 0.125 * h * h * 1.0  # ξ ρ h² Re / μ with Re = 1
    end = 1.0 if case == "poiseuille" else 0.1
    rec = run(case, numerics__resolution=resolution, domain__width=0.7, time__end=end, time__frame_interval=0.01,
              numerics__viscous="implicit", numerics__dt_max=10 * explicit_limit)
    dts = np.asarray(rec.dt[1:])
    assert dts.max() <= 10 * explicit_limit * (1 + 1e-12)
    assert dts.max() > 5 * explicit_limit
    fluid = rec.particle_phase == 0
    exact = analytic.poiseuille if case == "poiseuille" else analytic.couette
    errors = []
    for t in TIMES:
        k = frame_at(rec, t)
        errors.append(analytic.relative_l2(rec.particle_u[k][fluid], exact(rec.particle_y[k][fluid], t)))
    print(case, "implicit", dict(zip(TIMES, errors)))
    if case == "couette":
        assert errors[1] <= 0.02  # the core target: Couette at t = 0.05 within 2 %
    else:
        assert max(errors) <= 0.02
        steady = analytic.relative_l2(rec.particle_u[-1][fluid], exact(rec.particle_y[-1][fluid], 1.0))
        print("poiseuille implicit steady", steady)
        assert steady <= 0.01  # the core target: steady Poiseuille within 1 %


def _startup_velocity(case, theta, dt, t=0.05):
    rec = run(case, numerics__resolution=20, domain__width=0.7, time__end=t, time__frame_interval=0.01,
              numerics__viscous="implicit", numerics__dt_max=dt, numerics__viscous_theta=theta)
    k = frame_at(rec, t)
    return rec.particle_u[k][rec.particle_phase == 0]


@pytest.mark.parametrize("case", ["poiseuille", "couette"])
def test_time_order_of_the_implicit_predictor(case):
    """Order in Δt of the θ-method at fixed particles: against a run at Δt/16 of the finest, backward Euler
    (θ = 1) converges at first order, Crank–Nicolson (θ = ½) at second. The pressure is uniform in these
    flows, so the error is the viscous predictor's alone. Steps 16, 8 and 4 times the explicit limit."""
    steps = [0.01 / m for m in (2, 4, 8)]
    reference = _startup_velocity(case, 0.5, steps[-1] / 16)
    orders = {}
    errors = {}
    for theta in (1.0, 0.5):
        e = [np.linalg.norm(_startup_velocity(case, theta, dt) - reference) / np.linalg.norm(reference)
             for dt in steps]
        errors[theta] = e
        orders[theta] = [np.log2(e[i] / e[i + 1]) for i in range(len(e) - 1)]
    print(case, "errors", errors, "orders", orders)
    assert all(0.9 <= p <= 1.1 for p in orders[1.0])
    assert all(1.8 <= p <= 2.5 for p in orders[0.5])
    assert errors[0.5][-1] < 0.02 * errors[1.0][-1]


# -- the two predictors of the SDD against each other (issue #19) ------------------------------------------

def _sdd_solver(**overrides):
    """An SDD solver at D/Δx = 8, λ_μ = 100 after five implicit steps of 0.05 (the disc and the fluid moving)."""
    from isphcli.simulation import build_setup
    from isphcli.step import StepSolver

    cfg = load("sdd", numerics__resolution=8, numerics__viscosity_ratio=100, numerics__viscous="implicit",
               output__particle_frames=False, **overrides)
    solver = StepSolver(cfg, build_setup(cfg))
    for _ in range(5):
        solver.advance(0.05)
    return solver


def _predictor(solver, dt, implicit, theta=1.0):
    """u* of one predictor from the solver's present state (which ``predict`` leaves as it is)."""
    settings = solver.settings
    solver.use_settings(dataclasses.replace(settings, implicit=implicit, viscous_theta=theta))
    # each system with its own stiff-block factors: the solver keeps them across steps, and a block of another
    # θ and Δt would leave the comparison at the solve's tolerance instead of round-off (the Laplacian form has no
    # coupled solver)
    if solver.viscous.coupled_solver is not None:
        solver.viscous.coupled_solver.refresh_preconditioner()
    try:
        solver.predict(dt)
    finally:
        solver.use_settings(settings)
    return solver.viscous.us.copy(), solver.viscous.vs.copy()


@pytest.mark.parametrize("form, motion", [("stress", "free"), ("laplacian", "free"), ("stress", "fixed"),
                                          ("body_relative", "fixed")])
def test_implicit_system_at_theta_zero_is_the_explicit_predictor(form, motion):
    """The θ-method system of the implicit predictor at θ = 0 is (c_i) u* = c_i (uⁿ + Δt g) − G_μ uⁿ: the explicit
    predictor, with the same operator, walls (β), body rows, band, 2×2 excess blocks, ρ, V and tr a_i. It must
    give the explicit u* to round-off on every particle; then the two predictors differ only by θ. A held
    body (moving at its prescribed velocity, so that its Dirichlet rows carry a velocity) checks the body rows
    and its unconstrained predictor. With θ = 1 the accelerations differ by θ Δt L_μ a: by O(Δt)."""
    held = dict(bodies__0__motion="fixed", bodies__0__velocity=[0.0, -0.1], bodies__0__angular_velocity=0.3) \
        if motion == "fixed" else {}
    solver = _sdd_solver(numerics__viscous_form=form, **held)
    u0, v0 = solver.particles.u.copy(), solver.particles.v.copy()
    dt = 1e-3
    ue, ve = _predictor(solver, dt, implicit=False)
    ui, vi = _predictor(solver, dt, implicit=True, theta=0.0)
    acceleration = np.hypot(ue - u0, ve - v0).max() / dt
    gap = np.hypot(ui - ue, vi - ve).max() / dt
    print(form, motion, "max |a| explicit", acceleration, "θ = 0 against explicit", gap)
    assert acceleration > 0.05
    assert gap < 1e-10 * acceleration
    gaps = []
    for step in (1e-3, 1e-4):
        ue, ve = _predictor(solver, step, implicit=False)
        ui, vi = _predictor(solver, step, implicit=True, theta=1.0)
        gaps.append(np.hypot(ui - ue, vi - ve).max() / step)
    print(form, motion, "θ = 1 against explicit, acceleration at Δt = 1e-3, 1e-4:", gaps)
    assert 8.0 < gaps[0] / gaps[1] < 12.0


def _sdd_descent(viscous, dt, theta=1.0, end=0.5):
    """v_c, y_c of the SDD (D/Δx = 8, λ_μ = 100) at ``end`` with every step Δt (cfl 1 leaves dt_max binding)."""
    rec = run("sdd", numerics__resolution=8, numerics__viscosity_ratio=100, numerics__viscous=viscous,
              numerics__viscous_theta=theta, numerics__dt_max=dt, numerics__cfl=1.0, time__end=end,
              time__interval=end, output__particle_frames=False)
    assert np.allclose(rec.dt[1:], dt, rtol=1e-9, atol=0.0)
    return np.asarray(rec.body_v)[-1, 0], np.asarray(rec.body_y)[-1, 0]


def _order_against_reference(gaps):
    """Order p of gaps e_k = C (Δt_k^p − Δt_ref^p) at Δt_k = 8, 4, 2 Δt_ref: e_1/e_3 = 4^p + 2^p + 1, a quadratic
    in 2^p (the reference's own error makes the plain log₂(e_k/e_k+1) read high next to it)."""
    ratio = gaps[0] / gaps[2]
    return float(np.log2((-1.0 + np.sqrt(1.0 - 4.0 * (1.0 - ratio))) / 2.0))


@pytest.mark.parametrize("theta", [1.0, pytest.param(0.5, marks=pytest.mark.slow)])
def test_implicit_sdd_approaches_the_explicit_one_as_the_step_halves(theta):
    """Issue #19: SDD at D/Δx = 8, λ_μ = 100 to t = 0.5, the implicit predictor at Δt = 1/64, 1/128, 1/256 against
    the explicit one at 1/512 (ξ = 0.64 of its viscous limit). The gap to the explicit result falls at every
    halving, at the order measured (docs/results.md, SDD: explicit against implicit viscosity): its time error
    here is mostly the step's splitting, shared by both predictors, so Crank–Nicolson converges at the same
    first order as backward Euler."""
    ref_v, ref_y = _sdd_descent("explicit", 1.0 / 512)
    steps = [1.0 / 64, 1.0 / 128, 1.0 / 256]
    runs = [_sdd_descent("implicit", dt, theta) for dt in steps]
    gap_v = [abs(v - ref_v) for v, _ in runs]
    gap_y = [abs(y - ref_y) for _, y in runs]
    order_v, order_y = _order_against_reference(gap_v), _order_against_reference(gap_y)
    print("theta", theta, "explicit", ref_v, ref_y, "implicit", runs, "gaps v", gap_v, "y", gap_y,
          "orders v", order_v, "y", order_y)
    assert gap_v[0] > gap_v[1] > gap_v[2] and gap_y[0] > gap_y[1] > gap_y[2]
    assert gap_v[2] < 2e-3 * abs(ref_v)
    # measured (one thread): v_c 0.863 (θ = 1), 0.926 (θ = ½); y_c 0.894, 0.885
    assert 0.8 <= order_v <= 1.0 and 0.8 <= order_y <= 1.0


def test_the_viscous_warm_start_saves_iterations_and_not_accuracy(monkeypatch):
    """The implicit solve starts from uⁿ plus the last step's predictor increment (``_viscous_warm_start``). Against
    a start from uⁿ alone (the increment zeroed), 30 steps of the SDD at D/Δx = 8, λ_μ = 100: fewer conjugate-gradient
    iterations, and the same motion to the solve's tolerance (1e-8)."""
    from isphcli.simulation import build_setup
    from isphcli.step import StepSolver
    from isphcli.step.viscous import ViscousPredictor

    cfg = load("sdd", numerics__resolution=8, numerics__viscosity_ratio=100, numerics__viscous="implicit",
               output__particle_frames=False)

    def run_steps():
        solver = StepSolver(cfg, build_setup(cfg))
        iterations = []
        for _ in range(30):
            solver.advance(solver.time_step())
            iterations.append(solver.viscous.iterations)
        return solver, np.mean(iterations[10:])

    warm, warm_iterations = run_steps()
    with monkeypatch.context() as m:
        m.setattr(ViscousPredictor, "_warm_start", lambda self, dt: (self.us.fill(0.0), self.vs.fill(0.0)))
        cold, cold_iterations = run_steps()
    B, C = warm.bodies, cold.bodies
    speed = np.hypot(cold.particles.u, cold.particles.v).max()
    print("iterations per step, warm / from uⁿ:", warm_iterations, cold_iterations, "body v", B.v[0], C.v[0])
    assert warm_iterations < 0.85 * cold_iterations
    assert abs(B.v[0] - C.v[0]) < 1e-7 * abs(C.v[0]) and abs(B.ref_y[0] - C.ref_y[0]) < 1e-9
    assert np.hypot(warm.particles.u - cold.particles.u, warm.particles.v - cold.particles.v).max() < 1e-6 * speed
