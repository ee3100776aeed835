"""Two runs of the same config with the same thread count give bitwise identical results."""

import numpy as np

from isphcli.simulation import run_simulation
from tests.validation.runner import load


def test_identical_runs_are_bitwise_identical():
    cfg = load("sdd", numerics__resolution=8, numerics__viscous="implicit", time__end=0.6, time__interval=0.2,
               output__particle_frames=True, time__frame_interval=0.6)
    a = run_simulation(cfg)
    b = run_simulation(cfg)
    for name in ("body_x", "body_y", "body_u", "body_v", "body_omega", "particle_x", "particle_p"):
        assert np.array_equal(np.asarray(getattr(a, name)), np.asarray(getattr(b, name))), name
