"""The incremental pressure projection (numerics.pressure_projection = incremental) against what no one here wrote:
the channel flows' series solutions, the hydrostatic pressure, and the creeping-flow rotation rate of a confined
disc (isphcli/creeping_flow.py), where the paper's total-pressure projection leaves an error that grows with
the time step."""

import numpy as np
import pytest

from isphcli.creeping_flow import confined_rotation_rate
from .runner import STARTUP_STEP, run, startup_errors

INCREMENTAL = {"numerics__pressure_projection": "incremental", "numerics__viscous": "implicit"}


@pytest.mark.parametrize("case", ["poiseuille", "couette"])
def test_startup_matches_series_solution_with_the_incremental_projection(case):
    errors, v_max = startup_errors(case, **INCREMENTAL, **STARTUP_STEP)
    print(case, errors)
    assert max(errors) <= 0.02
    assert v_max < 1e-4


def test_hydrostatic_box_is_exact_with_the_incremental_projection():
    rec = run("hydrostatic", physics__gravity_form="reduced", time__end=0.1, **INCREMENTAL)
    fluid = rec.particle_phase == 0
    assert np.hypot(rec.particle_u[-1], rec.particle_v[-1]).max() < 1e-12
    slope = np.polyfit(rec.particle_y[-1][fluid], rec.particle_p[-1][fluid], 1)[0]
    assert slope == pytest.approx(-1.0, abs=1e-10)


def _confined_rotation(cfl: float, projection: str) -> float:
    """−ω/γ̇ of a free disc at D/W = 0.5, Re_p = γ̇D²/ν = 0.1, D/Δx = 8, mean over t = 2 … 4 (steady from t ≈ 0.5:
    the viscous time D²/ν is 0.1)."""
    rec = run("sdr", domain__height=2.0, domain__width=8.0, bodies__0__center=[4.0, 1.0], physics__reynolds=0.1,
              numerics__resolution=8, numerics__viscous="implicit", numerics__cfl=cfl, time__end=4.0,
              output__particle_frames=False, numerics__pressure_projection=projection)
    t = np.asarray(rec.time)
    omega = np.asarray(rec.body_omega)[:, 0]
    shear = 1.0  # walls at ∓1, W = 2
    return float(-omega[t >= 2.0].mean() / shear)


def test_steady_confined_rotation_does_not_depend_on_the_time_step_with_the_incremental_projection():
    stokes = -confined_rotation_rate(0.5, period_over_width=4.0)  # 0.41957
    coarse = _confined_rotation(0.125, "incremental")
    fine = _confined_rotation(0.0625, "incremental")
    print("incremental", coarse, fine, "creeping flow", stokes)
    assert fine == pytest.approx(coarse, rel=3e-3)
    # fluid inertia at Re_p = 0.1 can only lower the rate; the rest is the resolution's
    # (the total-pressure projection gives 0.498 here and 0.476 at a quarter of the step: docs/results.md, SDR)
    assert coarse == pytest.approx(stokes, rel=0.03)


def test_the_incremental_projection_is_refused_with_the_explicit_predictor():
    from .runner import load

    with pytest.raises(ValueError, match="needs numerics.viscous: implicit"):
        load("sdr", numerics__viscous="explicit")
    assert load("sdr").numerics.viscous.value == "implicit"  # the shipped config names it


INCREMENTAL_TOTAL = {"numerics__pressure_projection": "incremental_total", "numerics__viscous": "implicit"}


def test_the_incremental_predictor_with_the_total_solve_is_refused_with_the_explicit_predictor():
    from .runner import load

    with pytest.raises(ValueError, match="needs numerics.viscous: implicit"):
        load("sdr", numerics__viscous="explicit", numerics__pressure_projection="incremental_total")


def test_hydrostatic_box_is_exact_with_the_incremental_predictor_and_the_total_solve():
    rec = run("hydrostatic", physics__gravity_form="reduced", time__end=0.1, **INCREMENTAL_TOTAL)
    fluid = rec.particle_phase == 0
    assert np.hypot(rec.particle_u[-1], rec.particle_v[-1]).max() < 1e-12
    slope = np.polyfit(rec.particle_y[-1][fluid], rec.particle_p[-1][fluid], 1)[0]
    assert slope == pytest.approx(-1.0, abs=1e-10)


def test_the_old_pressure_is_given_back_to_the_divergence_of_the_total_solve():
    """'incremental_total' solves Eq. (24) for p^{n+1} from ∇·(u* + Δt ∇pⁿ/ρ): u* with the predictor's old-pressure
    acceleration given back on the moving particles, walls keeping their velocity."""
    from isphcli.cases.builders import build
    from isphcli.particles import WALL
    from isphcli.step import StepSolver
    from .runner import load

    cfg = load("sdd", numerics__resolution=8, domain__width=4.0, domain__height=8.0, bodies__0__center=[2.0, 5.0],
               output__particle_frames=False, **INCREMENTAL_TOTAL)
    solver = StepSolver(cfg, build(cfg))
    for _ in range(2):
        solver.advance(solver.time_step())
    dt = solver.time_step()
    solver.predict(dt)
    V, Q, F, P = solver.viscous, solver.projection, solver.fields, solver.particles
    assert np.abs(P.p).max() > 0.0 and np.abs(Q.gpx).max() > 0.0
    moving = P.phase != WALL
    u, v = (w.copy() for w in Q._old_pressure_given_back(V.us, V.vs, dt))
    np.testing.assert_allclose(u[moving], (V.us + dt * Q.gpx / F.rho)[moving], rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(v[moving], (V.vs + dt * Q.gpy / F.rho)[moving], rtol=1e-14, atol=1e-14)
    assert np.array_equal(u[~moving], V.us[~moving]) and np.array_equal(v[~moving], V.vs[~moving])
    # the step solves for the whole pressure and corrects with its increment
    p_old = P.p.copy()
    solver.advance(dt)
    np.testing.assert_array_equal(Q.p_increment, P.p - p_old)


FILTERED = {"numerics__pressure_projection": "incremental", "numerics__viscous": "implicit",
            "numerics__carried_pressure": "filtered"}


def test_the_filtered_carried_pressure_is_refused_without_the_incremental_projection():
    from .runner import load

    with pytest.raises(ValueError, match="numerics.carried_pressure: 'filtered' applies to pressure_projection"):
        load("sdr", numerics__carried_pressure="filtered", numerics__pressure_projection="total")
    with pytest.raises(ValueError, match="allowed: 'whole', or 'filtered'"):
        load("sdr", numerics__carried_pressure="filtered", numerics__pressure_projection="incremental_total")


def test_hydrostatic_box_is_exact_with_the_filtered_carried_pressure():
    rec = run("hydrostatic", physics__gravity_form="reduced", time__end=0.1, **FILTERED)
    fluid = rec.particle_phase == 0
    assert np.hypot(rec.particle_u[-1], rec.particle_v[-1]).max() < 1e-12
    slope = np.polyfit(rec.particle_y[-1][fluid], rec.particle_p[-1][fluid], 1)[0]
    assert slope == pytest.approx(-1.0, abs=1e-10)


def _taylor_green_rate_error(cfl: float, **more) -> float:
    rec = run("taylor_green", numerics__cfl=cfl, **more)
    t, ke = np.asarray(rec.time), np.asarray(rec.kinetic_energy)
    return float(-np.polyfit(t, np.log(ke), 1)[0] / (16 * np.pi ** 2 / 100.0) - 1.0)


def test_the_unsteady_taylor_green_decay_converges_in_the_step_with_the_filtered_carried_pressure():
    """With the whole pressure carried, the decay's error grows as the step shrinks (the modes that L and ∇·∇ see
    differently accumulate with the number of steps); with the rough part not carried it shrinks
    (docs/method.md, Carried pressure)."""
    whole = [_taylor_green_rate_error(cfl, **INCREMENTAL) for cfl in (0.125, 0.03125)]
    filtered = [_taylor_green_rate_error(cfl, **FILTERED) for cfl in (0.125, 0.03125)]
    print(f"\nTaylor-Green decay rate error, ξ = 0.125, 1/32: whole {whole[0]:+.3%}, {whole[1]:+.3%}; "
          f"filtered {filtered[0]:+.3%}, {filtered[1]:+.3%}")
    # measured: whole +3.44 %, +10.39 %; filtered +1.085 %, +0.280 % (total: +1.10 %, +0.098 %)
    assert whole[1] > 2.0 * whole[0] > 0.0
    assert 0.0 < filtered[1] < 0.35 * filtered[0] and filtered[0] < 0.015
