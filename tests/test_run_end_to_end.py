"""`isph run` with the real solver, a few steps of a small case, through the real command."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from isphcli import analytic

from tests.isph_testing import run_isph
from isphcli.output.runfile import read_run_file

# A small plane Poiseuille start-up (no bodies) and a small settling disc, a handful of steps each.
POISEUILLE = {
    "case": "poiseuille",
    "physics": {"reynolds": 1.0, "gravity": [8.0, 0.0]},
    "domain": {"width": 0.75, "height": 1.0, "periodic_x": True},
    "numerics": {"resolution": 12, "shifting": 0.0},
    "time": {"end": 1.0, "interval": 0.001, "max_steps": 5},
}


def test_run_writes_a_complete_run_file(tmp_path):
    (tmp_path / "poiseuille.yaml").write_text(yaml.safe_dump(POISEUILLE))
    result = run_isph("run", "poiseuille.yaml", "--quiet", "--threads", "1", cwd=tmp_path)
    assert result.returncode == 0, result.stderr  # time.max_steps ends a run as completed
    assert "Traceback" not in result.stderr
    with read_run_file(tmp_path / "poiseuille.nc") as ds:
        assert ds.attrs["status"] == "completed" and ds.attrs["steps"] == 5
        # 0.75 × 1 at 12 per length: 9 × 12 fluid particles and 3 wall layers of 9 below and above
        phase = ds["particle_phase"].values
        assert ds.attrs["particles"] == ds.sizes["particle"] == 162
        assert ((phase == 0).sum(), (phase == 2).sum()) == (108, 54)
        # samples every 0.001 and the last state: Δt = 0.0005 (the sample interval in two steps)
        assert np.allclose(ds["time"].values, [0.0, 0.001, 0.002, 0.0025], rtol=0, atol=1e-12)
        assert np.allclose(ds["frame_time"].values, [0.0, 0.0025], rtol=0, atol=1e-12)
        fluid = phase == 0
        u = ds["particle_u"].values[-1][fluid]
        y = ds["particle_y"].values[-1][fluid]
        v = ds["particle_v"].values[-1]
    # from rest under the driving force 8: the core accelerates freely (u = 8 t), the walls hold the rest
    assert u.max() == pytest.approx(8 * 0.0025, rel=1e-6)
    assert np.abs(v).max() < 1e-8
    assert analytic.relative_l2(u, analytic.poiseuille(y, 0.0025)) < 0.07  # 5.8 % after five steps
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 4 and lines[1].startswith("isph run: completed: 5 steps")
    assert lines[2].startswith("isph run: ∇·u: max |∇·u|")  # the incompressibility line (output/summary.py)
    assert lines[3].startswith("isph run: final checkpoint ")  # kept for `isph run --continue`
