"""The implicit viscous predictor on the channel start-up flows, at a time step ten times the explicit
viscous limit (issue: implicit viscosity, validation before any speed claim)."""

import numpy as np
import pytest

from . import analytic
from .runner import frame_at, run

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
