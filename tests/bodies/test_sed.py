"""The single ellipse descent (configs/sed_quick.yaml): a few steps of the shipped quick config, through
the command line, and its report columns."""

from __future__ import annotations

import math

import numpy as np
import pytest

from isphcli.output.runfile import read_run_file
from tests.isph_testing import REPO, run_isph


def test_sed_quick_runs_a_few_steps_and_reports(tmp_path):
    out = tmp_path / "sed.nc"
    result = run_isph("run", REPO / "configs" / "sed_quick.yaml", "-o", out, "--quiet", "--threads", "1",
                      "--set", "time.max_steps=12", "--set", "time.interval=0.1", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    with read_run_file(out) as ds:
        assert ds.attrs["status"] == "completed" and ds.attrs["steps"] == 12
        phase = ds["particle_phase"].values
        # the offset fill of the 2:1 ellipse at A/Δx = 8: 24 particles for π/8 · 64 = 25.1 Δx²
        assert (phase == 1).sum() == 24
        y = ds["body_y"].values[:, 0]
        v = ds["body_v"].values[:, 0]
        theta = ds["body_theta"].values[:, 0]
        ratio = float(np.asarray(ds.attrs["body_volume_ratio"]).ravel()[0])
    # released from rest, it falls from (2, 24); the 45° release turns it (towards broadside, θ < 0)
    assert y[0] == pytest.approx(24.0) and y[-1] < 24.0 and v[-1] < 0.0
    assert np.all(np.isfinite(theta)) and theta[-1] < 0.0
    assert 0.85 < ratio < 1.15
    report = run_isph("report", out, "--reference", "sed", "--csv", tmp_path / "sed.csv", "--plots",
                      tmp_path / "plots", cwd=tmp_path)
    assert report.returncode == 0, report.stderr
    import csv

    (row,) = list(csv.DictReader((tmp_path / "sed.csv").open()))
    assert float(row["angle_deg"]) == pytest.approx(45.0 + math.degrees(theta[-1]), abs=1e-4)
    assert float(row["terminal_speed"]) > 0.0
    assert {p.name for p in (tmp_path / "plots").iterdir()} >= {"sed_path.png", "sed_angle.png", "sed_speed.png"}
