"""numerics.divergence_relaxation: the pressure solve removes the divergence uⁿ already has over a fixed time τ
instead of within each step (docs/method.md, Divergence relaxation). Checked against what no one here wrote: a
divergent velocity mode decays as exp(−t/τ), the channel flows' series solutions and the hydrostatic pressure are
kept, and, in the slow suite, with τ fixed the settling disc converges as Δt halves, where Eq. (24) as written
keeps drifting."""

import numpy as np
import pytest

from isphcli.simulation import build_setup
from isphcli.step import StepSolver
from .runner import STARTUP_STEP, load, run, startup_errors

RELAXED = {"numerics__divergence_relaxation": 3.125e-3}  # ten start-up steps


@pytest.mark.parametrize("case", ["poiseuille", "couette"])
def test_startup_matches_series_solution_with_divergence_relaxation(case):
    errors, v_max = startup_errors(case, **STARTUP_STEP, **RELAXED)
    print(case, errors)
    assert max(errors) <= 0.02
    assert v_max < 1e-4


def _divergent_mode_left(tau: float | None, dt: float, steps: int, eps: float = 1e-4) -> float:
    """Amplitude left of u = ε sin(2πx), v = 0 (a pure gradient, all divergence) in the periodic unit box after
    ``steps`` steps, without viscosity, shifting or gravity to speak of."""
    cfg = load("taylor_green", numerics__resolution=20, numerics__divergence_relaxation=tau, numerics__shifting=0.0,
               physics__reynolds=1e6)
    solver = StepSolver(cfg, build_setup(cfg))
    p, k = solver.particles, 2.0 * np.pi
    p.u[:] = eps * np.sin(k * p.x)
    p.v[:] = 0.0
    for _ in range(steps):
        solver.advance(dt)
    return float(2.0 * np.mean(p.u * np.sin(k * p.x)) / eps)


def test_a_divergent_mode_decays_as_exp_minus_t_over_tau():
    # Eq. (24) as written removes it within one step (but for the D G ≠ L remainder); with τ the right side is
    # ∇·uⁿ/τ, so each step keeps 1 − Δt/τ of it and the amplitude at t = τ tends to 1/e as Δt → 0
    assert abs(_divergent_mode_left(None, 0.01, 1)) < 0.05
    errors = [abs(_divergent_mode_left(0.04, 0.04 / n, n) - np.exp(-1.0)) for n in (4, 8, 16)]
    print("|amplitude − 1/e| at Δt = τ/4, τ/8, τ/16:", errors)  # measured 0.036, 0.010, 0.0018
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 0.005


def test_hydrostatic_box_is_exact_with_divergence_relaxation():
    rec = run("hydrostatic", physics__gravity_form="reduced", time__end=0.1, numerics__divergence_relaxation=1.0)
    fluid = rec.particle_phase == 0
    assert np.hypot(rec.particle_u[-1], rec.particle_v[-1]).max() < 1e-12
    slope = np.polyfit(rec.particle_y[-1][fluid], rec.particle_p[-1][fluid], 1)[0]
    assert slope == pytest.approx(-1.0, abs=1e-10)


def test_a_relaxation_time_shorter_than_the_step_is_the_papers_projection():
    common = dict(numerics__resolution=8, numerics__viscous="implicit", numerics__cfl=1.0, numerics__dt_max=0.02,
                  time__end=0.4, output__particle_frames=False)
    paper = run("sdd", **common)
    shorter = run("sdd", numerics__divergence_relaxation=0.01, **common)
    relaxed = run("sdd", numerics__divergence_relaxation=0.08, **common)
    np.testing.assert_array_equal(np.asarray(shorter.body_v), np.asarray(paper.body_v))
    assert not np.array_equal(np.asarray(relaxed.body_v), np.asarray(paper.body_v))


def _settling_speed(dt: float, tau: float | None) -> np.ndarray:
    rec = run("sdd", numerics__resolution=8, numerics__viscous="implicit", numerics__cfl=1.0, numerics__dt_max=dt,
              numerics__divergence_relaxation=tau, time__end=6.0, output__particle_frames=False)
    t = np.asarray(rec.time)
    return np.asarray(rec.body_v)[[int(np.argmin(np.abs(t - s))) for s in (2.0, 4.0, 6.0)], 0]


@pytest.mark.slow
def test_the_settling_disc_converges_in_the_time_step_at_a_fixed_relaxation_time():
    """D/Δx = 8, λ_μ = 100, dt_max = 0.008, 0.004, 0.002 (Δt = 0.0077, 0.004, 0.002) at τ = 0.008: the change per
    halving shrinks (measured: 4.0e-4 then 2.3e-4 at t = 6). With Eq. 24 as written, v_c(6) changes by 1.6e-3,
    1.4e-3 and 1.5e-3 per halving from 0.0077 to 0.001 (docs/results.md)."""
    v = [_settling_speed(dt, 0.008) for dt in (0.008, 0.004, 0.002)]
    first, second = np.abs(v[1] - v[0]), np.abs(v[2] - v[1])
    print("v_c at t = 2, 4, 6:", v, "changes", first, second)
    assert np.all(second < 0.8 * first)
