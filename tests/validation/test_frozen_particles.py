"""numerics.particle_motion 'frozen': the particles keep their initial positions while the flow and the bodies'
velocities evolve, so that a run reaches the discrete steady flow of its initial configuration (docs/method.md,
Frozen particles). The creeping settling of configs/sdd_creeping.yaml in the 8 × 16 box of
tests/validation/test_creeping_settling.py, D/Δx = 8, body-relative form, filtered carried pressure."""

import numpy as np
import pytest

from isphcli.cases.builders import build
from isphcli.step import StepSolver
from isphcli.studies.comparisons.settling import stokes_settling_speed
from tests.validation.runner import load

pytestmark = pytest.mark.validation

FROZEN = dict(domain__height=16.0, bodies__0__center=[4.0, 8.0], numerics__resolution=8,
              numerics__viscous_form="body_relative", numerics__carried_pressure="filtered",
              numerics__particle_motion="frozen")


def _settle(dt, steps, **more):
    config = load("sdd_creeping", **FROZEN, **more)
    solver = StepSolver(config, build(config))
    start = {name: getattr(solver.particles, name).copy() for name in ("x", "y")}
    speeds = np.empty(steps)
    for n in range(steps):
        solver.advance(dt)
        speeds[n] = -solver.bodies.v[0]
    return config, solver, start, speeds


@pytest.fixture(scope="module")
def settled():
    return _settle(0.05, 400)


def test_no_particle_moves_and_the_body_keeps_its_place(settled):
    config, solver, start, speeds = settled
    P, B = solver.particles, solver.bodies
    assert np.array_equal(P.x, start["x"]) and np.array_equal(P.y, start["y"])
    assert B.ref_y[0] == 8.0 and B.theta[0] == 0.0
    assert solver.nl.builds == 1  # nothing moved, so the first list serves every step
    assert np.max(np.abs(P.v)) > 0.5 * speeds[-1]  # the flow itself is not frozen


def test_the_settling_speed_reaches_a_fixed_point_near_the_stokes_speed(settled):
    """With the filtered carried pressure the frozen run settles to a fixed point within a few hundred steps
    (measured at D/Δx = 10 in the 8 × 32 box: docs/results.md, SDD in creeping flow, frozen particles); its level
    is the discretisation's error of the initial configuration at this step."""
    config, solver, start, speeds = settled
    stokes = stokes_settling_speed(config.model_dump(mode="json"))
    late = speeds[300:]
    drift = (late.max() - late.min()) / late.mean()
    error = speeds[-1] / stokes - 1.0
    print(f"\nfrozen settling speed − Stokes {error:+.4%}, spread over the last 100 steps {drift:.2e}")
    assert drift < 1e-5
    # measured +2.237 % (D/Δx = 8, Δt = 0.05); the band is that value ± a fifth
    assert 0.0179 < error < 0.0268


def test_without_the_key_the_disc_moves():
    """The default stays 'moving': the same case without the key moves the disc in its first steps."""
    overrides = {k: v for k, v in FROZEN.items() if k != "numerics__particle_motion"}
    config = load("sdd_creeping", **overrides)
    solver = StepSolver(config, build(config))
    y0 = solver.bodies.ref_y[0]
    for _ in range(3):
        solver.advance(0.05)
    assert solver.bodies.ref_y[0] < y0
