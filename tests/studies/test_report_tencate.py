"""``isph report`` on a 3-D run file: the settling series, and for a ten Cate experiment the comparison with the
measured speed and gap curves (``studies/comparisons/settling3d.py``), on small synthetic run files whose series are
the measured curves themselves, exactly or scaled, so that every difference is known."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from isphcli.config.loading import load_case
from isphcli.output.runfile import write_run_file
from isphcli.record import RunRecord
from isphcli.studies import report as rep
from isphcli.studies.comparisons import settling3d
from isphcli.studies.comparisons import ten_cate as tc
from tests.isph_testing import REPO

D = tc.SPHERE_DIAMETER
U = math.sqrt(9.81 * D)  # the configs' reference velocity
T = D / U


def synthetic_run(path, *, speed_factor=1.0, gap_offset_d=0.0, config_name="tencate_e1.yaml"):
    """A run file of configs/``config_name`` whose sphere moves with E1's measured speed × ``speed_factor`` and its
    measured gap + ``gap_offset_d`` d, sampled at every point of both curves (so that a linear reading of the run
    at a measured point is that point)."""
    config = load_case(REPO / "configs" / config_name)
    t_s = np.union1d([p[0] for p in tc.SPEED["E1"]], [p[0] for p in tc.GAP["E1"]])
    speed = speed_factor * np.interp(t_s, *zip(*tc.SPEED["E1"]))
    gap = np.interp(t_s, *zip(*tc.GAP["E1"])) + gap_offset_d * D
    record = RunRecord(body_names=["sphere"], particle_phase=np.zeros(3, np.int8),
                       particle_body=np.full(3, -1, np.int32))
    one = np.ones(1)
    for k, ts in enumerate(t_s):
        record.time.append(float(ts / T))
        z, w = gap[k] / D + 0.5, -speed[k] / U
        for name, value in (("body_x", 10 / 3), ("body_y", 10 / 3), ("body_z", z), ("body_u", 0.0), ("body_v", 0.0),
                            ("body_w", w), ("body_omega", 0.0), ("body_theta", math.nan), ("body_bottom_gap", z - 0.5)):
            getattr(record, name).append(value * one)
        record.dt.append(0.1)
        record.pressure_iterations.append(5)
        record.pressure_residual.append(1e-7)
    record.status, record.steps = "completed", len(t_s)
    return write_run_file(record, config, path)


def _row(path):
    data = rep.read_inputs([path], lambda m: None)
    _, rows = rep.build_table(data)
    return data, rows[0]


def test_the_measured_curves_compare_with_themselves_exactly(tmp_path):
    data, row = _row(synthetic_run(tmp_path / "exact.nc"))
    assert data.reference == "ten_cate"  # a ten Cate run is compared without --reference
    assert row["tencate"] == "E1" and row["reached_plateau"] is True
    assert row["peak_speed_m_s"] == pytest.approx(tc.MEASURED_PLATEAU["E1"], rel=1e-12)
    assert row["plateau_difference"] == pytest.approx(0.0, abs=1e-12)
    assert row["speed_rms_difference"] == pytest.approx(0.0, abs=1e-12)
    assert row["gap_rms_difference_d"] == pytest.approx(0.0, abs=1e-12)
    assert row["z_c"] == pytest.approx(tc.GAP["E1"][-1][1] / D + 0.5)


def test_a_faster_and_higher_sphere_gets_its_relative_differences(tmp_path):
    _, row = _row(synthetic_run(tmp_path / "fast.nc", speed_factor=1.1, gap_offset_d=0.25))
    assert row["plateau_difference"] == pytest.approx(0.1, rel=1e-9)
    measured = np.array([u for t, u in tc.SPEED["E1"] if t > 0])
    assert row["speed_rms_difference"] == pytest.approx(0.1 * np.sqrt(np.mean(measured ** 2))
                                                        / tc.MEASURED_PLATEAU["E1"], rel=1e-9)
    assert row["gap_rms_difference_d"] == pytest.approx(0.25, rel=1e-9)
    # read at the last sample (4.1239 s): the gap 0.1317 d measured against 0.3817 d
    assert row["gap_difference"] == pytest.approx(0.25 / 0.1317, rel=1e-9)


def test_another_fluid_gets_the_series_without_a_comparison(tmp_path):
    config = load_case(REPO / "configs" / "tencate_e1.yaml")
    assert settling3d.ten_cate_fluid(config.model_dump(mode="json")) == "E1"
    other = config.model_dump(mode="json")
    other["physics"]["reynolds"] = 5.0
    assert settling3d.ten_cate_fluid(other) is None
    other["physics"]["reynolds"] = config.physics.reynolds
    other["domain"]["height"] = 8.0
    assert settling3d.ten_cate_fluid(other) is None


def test_isph_report_prints_the_series_and_writes_the_figure(tmp_path):
    path = synthetic_run(tmp_path / "run.nc", speed_factor=1.1)
    out = subprocess.run([sys.executable, "-m", "isphcli.cli", "report", str(path), "--plots", str(tmp_path / "p"),
                          "--csv", str(tmp_path / "t.csv")], cwd=REPO, capture_output=True, text=True,
                         env={"PYTHONPATH": str(REPO), "COLUMNS": "200", "PATH": ""})
    assert out.returncode == 0, out.stderr
    assert "settling series" in out.stdout and "plateau_difference" in out.stdout
    assert "ten Cate" in out.stderr
    assert (tmp_path / "p" / "settling.png").stat().st_size > 10_000
    assert not (tmp_path / "p" / "y_c.png").exists()  # a 3-D y is across the box, not a height
    lines = (tmp_path / "t_settling.csv").read_text().splitlines()
    assert lines[0].startswith("case,body,t,z,w,speed,gap") and len(lines) == 1 + len(data_points())


def data_points() -> list:
    return sorted(set(p[0] for p in tc.SPEED["E1"]) | set(p[0] for p in tc.GAP["E1"]))
