"""Two discs (configs/ddd_quick.yaml): a few steps of the shipped quick config through the command line with
its gap diagnostics, and the DDD event columns of the report on series whose events are known."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from isphcli.output.runfile import read_run_file
from isphcli.studies.comparisons.ddd import BOTTOM_GAP, DDD_TIME_UNIT_S, ddd_columns
from isphcli.studies.report import CaseData
from tests.isph_testing import REPO, run_isph


def test_ddd_quick_runs_a_few_steps_with_its_gap_diagnostics(tmp_path):
    out = tmp_path / "ddd.nc"
    result = run_isph("run", REPO / "configs" / "ddd_quick.yaml", "-o", out, "--quiet", "--threads", "1",
                      "--set", "time.max_steps=6", "--set", "time.interval=0.5", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    with read_run_file(out) as ds:
        assert ds.attrs["status"] == "completed" and ds.attrs["steps"] == 6
        assert [str(b) for b in ds["body"].values] == ["disc1", "disc2"]
        gap = ds["body_gap"].values
        wall = ds["body_wall_gap"].values
        x = ds["body_x"].values
        y = ds["body_y"].values
        contact = ds["contact_steps"].values
    # the pair gap is the surface distance d − D, the same for both discs; the nearest wall is the top one for
    # disc1 (centre 4 D below it) and a side wall for disc2
    d = np.hypot(x[:, 0] - x[:, 1], y[:, 0] - y[:, 1])
    assert np.allclose(gap[:, 0], gap[:, 1]) and np.allclose(gap[-1, 0], d[-1] - 1.0, atol=1e-3)
    assert gap[0, 0] == pytest.approx(math.hypot(0.005, 2.0) - 1.0, abs=1e-12)  # the 0.005 D offset
    assert wall[0, 0] == pytest.approx(3.5, abs=1e-12) and wall[0, 1] == pytest.approx(4.5, abs=1e-12)
    assert contact[-1] == 0  # the discs start 1 D apart: no contact force yet
    report = run_isph("report", out, "--reference", "ddd", "--csv", tmp_path / "ddd.csv", "--plots",
                      tmp_path / "plots", cwd=tmp_path)
    assert report.returncode == 0, report.stderr
    rows = list(csv.DictReader((tmp_path / "ddd.csv").open()))
    assert [r["body"] for r in rows] == ["disc1", "disc2"]
    assert {p.name for p in (tmp_path / "plots").iterdir()} >= {"gap.png", "paths.png", "path.png"}


def test_ddd_events_from_series_with_known_events():
    t = np.linspace(0.0, 100.0, 1001)
    # disc1 starts 2 D above disc2 and falls faster: the vertical order inverts at t = 20. Their gap closes to
    # 0.05 D at t = 15 and opens again; later (t = 80) it dips to 0.01 D, after the tumbling, which is not the kiss
    y1 = np.maximum(36.0 - 0.6 * t, 0.55)
    y2 = np.maximum(34.0 - 0.5 * t, 0.55)
    gap = np.where(t < 15.0, 1.0 - 0.95 * t / 15.0, 0.05 + (t - 15.0) * 0.05)
    gap = np.where(np.abs(t - 80.0) < 1e-9, 0.01, gap)
    series = {"body_x": np.full((t.size, 2), 5.0), "body_y": np.stack([y1, y2], 1),
              "body_v": np.stack([np.gradient(y1, t), np.gradient(y2, t)], 1), "body_gap": np.stack([gap, gap], 1),
              "contact_steps": np.arange(t.size)}
    case = CaseData("synthetic", "-", "completed", {"bodies": [{"diameter": 1.0}, {"diameter": 1.0}]},
                    ["disc1", "disc2"], t, series)
    first, second = ddd_columns(case, 0, None), ddd_columns(case, 1, None)
    assert first["tumbling_time"] == pytest.approx(20.0, abs=1e-9) == second["tumbling_time"]
    assert first["kissing_time"] == pytest.approx(15.0) and first["kissing_gap"] == pytest.approx(0.05)
    assert first["kissing_time_s"] == pytest.approx(15.0 * DDD_TIME_UNIT_S)
    assert first["smallest_gap_all"] == pytest.approx(0.01)
    assert first["peak_settling_speed"] == pytest.approx(0.6) and second["peak_settling_speed"] == pytest.approx(0.5)
    # the first sample with y − R ≤ BOTTOM_GAP: near t = (35.5 − 0.1)/0.6 = 59 and (33.5 − 0.1)/0.5 = 66.8
    assert first["bottom_time"] == pytest.approx((35.5 - BOTTOM_GAP) / 0.6, abs=0.11)
    assert second["bottom_time"] == pytest.approx((33.5 - BOTTOM_GAP) / 0.5, abs=0.11)
    assert first["bottom_time"] == t[np.argmax(y1 - 0.5 <= BOTTOM_GAP)]
    assert first["contact_steps"] == t.size - 1


def _uhlmann_case(shift_cm: float = 0.0, mirror: bool = False):
    """Series that follow Uhlmann's digitised curves (configs/dkt_uhlmann.yaml's units: d = 0.25 cm, time unit
    √(d/g)), the trailing disc's fall distance shifted by shift_cm; mirrored about the axis when asked."""
    from isphcli.studies.published import UHLMANN2005_DKT, UHLMANN2005_DKT_EVENTS

    d_cm = UHLMANN2005_DKT_EVENTS["length_cm"]
    unit_s = math.sqrt(d_cm / UHLMANN2005_DKT_EVENTS["gravity_cm_s2"])
    t_s = np.linspace(0.01, 0.30, 30)  # the reference times and one beyond
    xs, ys = [], []
    for role in ("trailing", "leading"):
        ref = np.array(UHLMANN2005_DKT[role])
        fall = np.interp(t_s, ref[:, 0], ref[:, 1]) + (shift_cm if role == "trailing" else 0.0)
        lateral = np.interp(t_s, ref[:, 0], ref[:, 2]) * (-1.0 if mirror else 1.0)
        xs.append(4.0 + lateral / d_cm)
        ys.append(24.0 - fall / d_cm)
    y = np.stack(ys, 1)
    series = {"body_x": np.stack(xs, 1), "body_y": y, "body_v": np.gradient(y, t_s / unit_s, axis=0)}
    config = {"domain": {"width": 8.0, "height": 24.0}, "bodies": [{"diameter": 1.0}, {"diameter": 1.0}]}
    return CaseData("synthetic", "-", "completed", config, ["trailing", "leading"], t_s / unit_s, series)


@pytest.mark.parametrize("mirror", [False, True])
def test_uhlmann_comparison_of_series_that_follow_his_curves(mirror):
    from isphcli.studies.comparisons.ddd import dkt_uhlmann_columns

    trailing, leading = (dkt_uhlmann_columns(_uhlmann_case(mirror=mirror), b, None) for b in (0, 1))
    assert trailing["role"] == "trailing" and leading["role"] == "leading"
    for row in (trailing, leading):
        assert abs(row["fall_max_deviation"]) < 1e-9 and abs(row["fall_max_deviation_drafting"]) < 1e-9
        assert row["fall_final_cm"] == pytest.approx(row["ref_fall_final_cm"], abs=1e-9)
        # the mirror image is the same run: compared on the side the leading disc leaves to
        assert row["lateral_final_cm"] == pytest.approx(row["ref_lateral_final_cm"], abs=1e-9)
    # the leading disc against Koblitz et al.: the largest difference of the two published curves, 0.175 cm
    assert leading["fall_max_deviation_koblitz"] == pytest.approx((4.679 - 4.504) / 0.25, abs=1e-9)
    assert math.isnan(trailing["fall_max_deviation_koblitz"])
    # the curves' own crossing of the fall distances, near the 0.280 s read from the same figure
    assert trailing["tumbling_time_s"] == pytest.approx(trailing["ref_tumbling_time_s"], abs=0.005)


def test_uhlmann_comparison_measures_a_shift_of_the_fall_distance():
    from isphcli.studies.comparisons.ddd import dkt_uhlmann_columns

    trailing, leading = (dkt_uhlmann_columns(_uhlmann_case(shift_cm=0.05), b, None) for b in (0, 1))
    assert trailing["fall_max_deviation"] == pytest.approx(0.05 / 0.25, abs=1e-9)  # in d
    assert trailing["fall_max_deviation_drafting"] == pytest.approx(0.05 / 0.25, abs=1e-9)
    assert abs(leading["fall_max_deviation"]) < 1e-9
