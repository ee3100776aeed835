"""A free disc on the centreline of plane Couette flow turns at the creeping-flow rate of its channel
(configs/sdr.yaml at Re_p = γ̇D²/ν = 0.1, D/W = 1/4, period 2W; the exact rate is
isphcli/creeping_flow.py::confined_rotation_rate; docs/results.md, SDR), in both viscous forms that leave a
rigid motion alone."""

import numpy as np
import pytest

from isphcli.creeping_flow import confined_rotation_rate
from tests.validation.runner import run

CREEPING = dict(physics__reynolds=0.2, time__end=6.0, time__interval=0.1, output__particle_frames=False)


def _rate(form, resolution):
    """−ω/γ̇ averaged over t = 4–6, after the start-up (steady from t ≈ 4 at D/Δx = 8: the means over 4–6 and
    10–20 agree within 0.13 %)."""
    record = run("sdr", numerics__viscous_form=form, numerics__resolution=resolution, **CREEPING)
    t = np.asarray(record.time)
    omega = np.asarray(record.body_omega)[:, 0]
    return -float(omega[(t >= 4.0) & (t <= 6.0)].mean()) / 0.5


@pytest.fixture(scope="module")
def exact_rate():
    return -confined_rotation_rate(0.25, period_over_width=2.0)


# measured at D/Δx = 8, −ω/γ̇ over t = 4–6 against the exact rate: stress −0.48 %, body_relative −1.18 % (the band's
# lagged rate; docs/method.md, The body-relative form); the bands leave room for the 0.1–0.3 % noise of the mean
BAND_AT_8 = {"stress": 0.008, "body_relative": 0.015}


@pytest.mark.validation  # the free body's rotation in shear of docs/results.md, Validation suite
@pytest.mark.parametrize("form", ["stress", "body_relative"])
def test_free_disc_turns_at_the_creeping_flow_rate_of_its_channel(form, exact_rate):
    error = _rate(form, 8) / exact_rate - 1.0
    print(f"\n{form}: −ω/γ̇ against the creeping-flow rate {exact_rate:.5f} at D/Δx = 8: {error:+.3%}")
    assert abs(error) < BAND_AT_8[form]


@pytest.mark.slow
@pytest.mark.parametrize("form", ["stress", "body_relative"])
def test_the_rotation_rate_converges_to_the_creeping_flow_rate(form, exact_rate):
    """Measured (D/Δx = 8, 12): stress −0.48 %, −0.18 %; body_relative −1.18 %, −0.50 %."""
    errors = [_rate(form, res) / exact_rate - 1.0 for res in (8, 12, 16)]
    print(f"\n{form}: D/Δx = 8, 12, 16: " + ", ".join(f"{e:+.3%}" for e in errors))
    assert abs(errors[2]) < abs(errors[1]) < abs(errors[0])
    assert abs(errors[2]) < 0.005
