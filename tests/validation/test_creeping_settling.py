"""A disc settling in creeping flow on the axis of a closed box settles at the exact Stokes speed of that box, to a
first-order error in the particle spacing (configs/sdd_creeping.yaml; the reference is
isphcli/creeping_flow.py::confined_translation_drag, checked against Faxén's series in
tests/test_creeping_flow.py; docs/results.md, SDD in creeping flow)."""

import math

import pytest

from isphcli.creeping_flow import confined_translation_drag
from isphcli.studies.comparisons.settling import stokes_settling_speed
from tests.validation.runner import load, observed_order, run

pytestmark = pytest.mark.validation  # an exact value at the cheapest resolution (docs/results.md, Validation suite)

# a box 8 × 16 (its ends one width from the disc add 1.6e-6 of the drag), to t = 2
SHORT_BOX = dict(domain__height=16.0, bodies__0__center=[4.0, 8.0], time__end=2.0)


def _speed_error(resolution, form="stress", **more):
    overrides = dict(numerics__resolution=resolution, numerics__viscous_form=form, **SHORT_BOX, **more)
    record = run("sdd_creeping", **overrides)
    speed = -float(record.body_v[-1][0])
    stokes = stokes_settling_speed(load("sdd_creeping", **overrides).model_dump(mode="json"))
    assert stokes == (0.25 * math.pi / 4.0) * 0.1 / confined_translation_drag(0.125, box_half_length=1.0)
    return speed / stokes - 1.0


@pytest.fixture(scope="module")
def speed_errors():
    return {(form, res): _speed_error(res, form) for form in ("stress", "body_relative") for res in (8, 12)}


def test_the_settling_speed_converges_to_the_stokes_speed_at_first_order(speed_errors):
    coarse, fine = speed_errors["stress", 8], speed_errors["stress", 12]
    (order,) = observed_order([coarse, fine], [8, 12])
    print(f"\nsettling speed − Stokes: {coarse:+.4%} at D/Δx = 8, {fine:+.4%} at 12; observed order {order:.2f}")
    # measured: +4.90 % and +3.37 %, order 0.92 (the disc falls a little fast, too little drag)
    assert abs(coarse) < 0.06 and abs(fine) < 0.04
    assert 0.6 < order < 1.6


def test_the_body_relative_form_settles_closer_to_the_stokes_speed_than_the_stress_form(speed_errors):
    """The band's excess taken in the Laplacian form, relative to the body's rate (zero here: the disc does not
    turn), transmits the drag that the stress form's central excess loses across the band."""
    coarse, fine = speed_errors["body_relative", 8], speed_errors["body_relative", 12]
    print(f"\nbody_relative: settling speed − Stokes: {coarse:+.4%} at D/Δx = 8, {fine:+.4%} at 12")
    # measured: +2.37 % and +1.90 % (stress form +4.90 %, +3.37 %), to t = 2 in the 8 × 16 box
    assert 0.0 < fine < coarse < 0.03 and fine < 0.025
    for res in (8, 12):
        assert speed_errors["body_relative", res] < 0.6 * speed_errors["stress", res]


@pytest.mark.slow
def test_the_settling_speed_converges_in_the_step_with_the_incremental_predictor_and_the_total_solve():
    """With numerics.pressure_projection 'incremental_total' pⁿ is not carried into p^{n+1}: the speed's
    changes shrink as the step halves (docs/results.md, The body-relative form of the viscous term, what acts per
    step). At D/Δx = 10 in the 8 × 32 box the changes of 'incremental' grow; here, at D/Δx = 8 to t = 2, they do not
    yet (−0.79, −0.65 points), so only the option's own convergence is checked."""
    errors = [_speed_error(8, "body_relative", numerics__dt_max=dt, numerics__pressure_projection="incremental_total")
              for dt in (0.05, 0.025, 0.0125)]
    changes = [fine - coarse for coarse, fine in zip(errors, errors[1:])]
    print("\nincremental_total: " + ", ".join(f"{e:+.3%}" for e in errors))
    # measured: +13.21, +9.29, +6.55 % (changes −3.92, −2.74: a factor 0.70, observed order 0.52)
    assert errors[0] > errors[1] > errors[2] > 0.0
    assert abs(changes[1]) < 0.8 * abs(changes[0])
