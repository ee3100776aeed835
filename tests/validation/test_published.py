"""The paper's benchmarks run through the real chain (``isph run`` on a config of configs/, then ``isph report
--reference …`` on its run file) and compared with the published values, at the cheapest resolution that
resolves each (issue 38, item 1; docs/results.md, Validation suite).

Each band is the error measured at that resolution against the published value (the run of this test, one
thread, and the resolution series of docs/results.md that says how much of it is resolution error), plus a
stated margin; a change that moves a benchmark outside it fails here. The free disc's rotation in shear and the
settling speed in creeping flow, against exact values, are tests/validation/test_rotation_rate.py and
test_creeping_settling.py. ``pytest -m validation`` runs them all; the runs of more than about a minute are also
``slow``, out of the default suite.
"""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from isphcli.studies.published import FHJ1994_MIGRATION, UHLMANN2005_DKT_EVENTS, XIA2009_SED_EVENTS, table1_row
from tests.isph_testing import REPO, run_isph

pytestmark = pytest.mark.validation


def _run_and_report(tmp_path_factory, name: str, config: str, reference: str, *sets: str) -> dict[str, dict]:
    """``isph run`` the config with the overrides (one thread, no particle frames), then ``isph report
    --reference`` on its run file: the report's CSV rows by body name, numbers as floats."""
    work = tmp_path_factory.mktemp(name)
    run_file = work / f"{name}.nc"
    args = [a for s in (*sets, "output.particle_frames=false") for a in ("--set", s)]
    ran = run_isph("run", REPO / "configs" / config, *args, "--threads", "1", "-q", "-o", run_file, cwd=work)
    assert ran.returncode == 0, ran.stderr[-2000:]
    table = work / f"{name}.csv"
    reported = run_isph("report", run_file, "--reference", reference, "--csv", table, cwd=work)
    assert reported.returncode == 0, reported.stderr[-2000:]
    rows = {}
    with table.open() as f:
        for row in csv.DictReader(f):
            rows[row["body"]] = {k: _number(v) for k, v in row.items()}
    print(f"\n{name}: " + "; ".join(f"{b}: " + ", ".join(f"{k}={v}" for k, v in r.items()) for b, r in rows.items()))
    return rows


def _number(text: str):
    try:
        return float(text)
    except ValueError:
        return text


# --- Two discs, drafting and kissing: Uhlmann (2005) ----------------------------------------------------------------
# configs/dkt_uhlmann.yaml at D/Δx = 8 (13,884 particles, 904 steps, 60 s on one thread beside three other jobs).
# Compared: the drafting and the kiss, which isph resolves; not the tumbling and the paths after the kiss, which
# move between D/Δx = 8, 12 and 16 by more than their difference from Uhlmann (docs/results.md, DDD, "Against
# published trajectories: Uhlmann's two discs").

@pytest.fixture(scope="module")
def uhlmann(tmp_path_factory):
    return _run_and_report(tmp_path_factory, "dkt_uhlmann_d8", "dkt_uhlmann.yaml", "dkt_uhlmann",
                           "numerics.resolution=8")


def test_two_discs_kiss_at_uhlmanns_time(uhlmann):
    """Uhlmann 2005, Fig. 6b: the kiss (the speed exchange) at ≈ 0.17 s. Measured at D/Δx = 8: 0.180 s (+0.010 s);
    docs/results.md gives 0.180, 0.195, 0.179 s at D/Δx = 8, 12, 16, a spread of 0.015 s that does not shrink:
    band 0.17 ± 0.025 s, the measured difference plus that spread."""
    t = uhlmann["trailing"]["kissing_time_s"]
    assert t == uhlmann["leading"]["kissing_time_s"]
    assert abs(t - UHLMANN2005_DKT_EVENTS["kissing_time_s"]) < 0.025


@pytest.mark.parametrize("role, measured, band", [("trailing", 0.080, 0.11), ("leading", 0.123, 0.15)])
def test_the_discs_peak_fall_speeds_are_uhlmanns_within_the_measured_excess(uhlmann, role, measured, band):
    """Uhlmann 2005, Fig. 6b: peak fall speeds 19.3 (trailing) and 18.0 cm/s (leading). Measured at D/Δx = 8:
    20.84 and 20.22 cm/s, +8.0 % and +12.3 %; docs/results.md: +7.8/+12.2, +10.4/+12.8, +6.7/+11.1 % at D/Δx = 8,
    12, 16, an excess that does not shrink with the resolution (its cause is not traced). Band: the largest of
    the series plus 0.7 and 2.2 points (trailing, leading): 11 % and 15 %."""
    row = uhlmann[role]
    excess = row["peak_settling_speed_cm_s"] / UHLMANN2005_DKT_EVENTS["peak_fall_speed_cm_s"][role] - 1.0
    print(f"\n{role}: peak fall speed {row['peak_settling_speed_cm_s']:.3f} cm/s, {excess:+.2%} (measured "
          f"{measured:+.1%})")
    assert abs(excess) < band


@pytest.mark.parametrize("role, band", [("trailing", 0.45), ("leading", 0.80)])
def test_the_discs_fall_on_uhlmanns_curves_while_drafting(uhlmann, role, band):
    """Uhlmann 2005, Figs. 6a–7a (digitised, studies/published.py::UHLMANN2005_DKT): the largest difference in
    the fall distance up to his kiss at 0.17 s. Measured at D/Δx = 8: +0.27 d (trailing), +0.48 d (leading);
    docs/results.md: +0.27/+0.48, +0.38/+0.76, +0.38/+0.50 d at D/Δx = 8, 12, 16 (the isph discs fall faster from
    0.12 s). Band: the largest of the series plus 0.05 d, the scatter of the digitised points (0.02 cm)
    and more: 0.45 d and 0.80 d."""
    deviation = uhlmann[role]["fall_max_deviation_drafting"]
    assert 0.0 < deviation < band  # ahead of his discs, as measured at every resolution


# --- Single ellipse descent: Xia et al. (2009) ------------------------------------------------------------------
# configs/sed.yaml at A/Δx = 8 (uniform body masses; 8,740 particles, 2,018 steps to t = 170, 70 s on one thread
# beside three other jobs). docs/results.md, "SED against Xia et al.'s curves", resolution series with uniform
# body masses, A/Δx = 8, 12, 16, 18, 24: terminal −v 1.3721, 1.3259, 1.3163, 1.3054, 1.3044 cm/s; overshoot
# 11.7°, 15.8°, 16.5°, 16.5°, 16.8°; largest drift 0.489, 0.497, 0.505, 0.505, 0.511 A.

@pytest.fixture(scope="module")
def xia(tmp_path_factory):
    return _run_and_report(tmp_path_factory, "sed_a8", "sed.yaml", "sed", "numerics.resolution=8")["ellipse"]


def test_the_ellipse_settles_at_xias_terminal_speed_within_the_resolution_error_at_a8(xia):
    """Xia et al. 2009 (digitised curve): terminal speed 1.2952 cm/s. Measured at A/Δx = 8: 1.3733 cm/s, +6.0 %,
    of which +5.2 % is resolution error (A/Δx = 8 against 24, where the series has converged to 0.1 % at +0.7 %
    from Xia). Band: +6.0 % plus a margin of 1.5 points (the 1.8 % by which the last window's speed falls at
    A/Δx = 8, as the body nears the bottom): 0 to +7.5 %."""
    assert xia["ref_terminal_speed_cm_s"] == XIA2009_SED_EVENTS["terminal_speed_cm_s"]
    difference = xia["terminal_speed_cm_s"] / XIA2009_SED_EVENTS["terminal_speed_cm_s"] - 1.0
    # the report writes 6 significant digits: the speed read back carries up to half a unit of its last digit
    speed = xia["terminal_speed_cm_s"]
    rounding = 0.5 * 10.0 ** (math.floor(math.log10(speed)) - 5) / XIA2009_SED_EVENTS["terminal_speed_cm_s"]
    assert difference == pytest.approx(xia["terminal_speed_difference"], abs=rounding)
    assert 0.0 < difference < 0.075
    assert 0.99 < xia["terminal_speed_change"] < 1.01  # steady over the window


def test_the_ellipse_overshoots_broadside_as_xias_within_the_resolution_error_at_a8(xia):
    """Xia et al. 2009: the angle overshoots broadside by 17.22° (at y = 21.71 A). Measured at A/Δx = 8: 11.71°,
    −5.5°, of which −5.1° is resolution error (11.7° against 16.8° at A/Δx = 24). Band: 17.22° − 7°
    to 17.22° + 2° (the measured difference plus 1.5°; the finer runs approach from below)."""
    overshoot = xia["angle_overshoot_deg"]
    assert XIA2009_SED_EVENTS["angle_overshoot_deg"] - 7.0 < overshoot < XIA2009_SED_EVENTS["angle_overshoot_deg"] + 2.0
    assert xia["angle_from_broadside_deg"] < 2.0  # ends broadside on, as Xia's (measured 0.53°)


def test_the_ellipse_drifts_sideways_as_xias_within_the_resolution_error_at_a8(xia):
    """Xia et al. 2009: largest sideways excursion 0.516 A (towards −x) at y = 21.58 A. Measured at A/Δx = 8:
    0.4885 A (−0.0275 A) at y = 21.31 A, of which −0.022 A is resolution error (0.489 against 0.511 A at 24).
    Band: ± 0.04 A in the drift (the measured difference plus 0.0125 A), ± 0.5 A in its height (measured −0.27 A).
    The path and the angle against their curves: measured −0.087 A and +9.3° (the first turn, where the angle
    changes by 30° per A of height; docs/results.md: 10.2°, 5.6°, 3.9° at A/Δx = 8, 12, 16), bands 0.12 A and
    12°."""
    assert abs(xia["max_drift_over_a"] - XIA2009_SED_EVENTS["max_drift_over_a"]) < 0.04
    assert abs(xia["y_at_max_drift_over_a"] - XIA2009_SED_EVENTS["y_at_max_drift_over_a"]) < 0.5
    assert abs(xia["path_max_deviation_over_a"]) < 0.12
    assert abs(xia["angle_max_deviation_deg"]) < 12.0


# --- Single disc migration in plane Couette flow: Feng, Hu & Joseph (1994) ------------------------------------------
# configs/sdm.yaml at D/Δx = 8 to t ΔU/W = 200 (2,444 particles, 25,602 steps, 5:56 on one thread beside three
# other jobs). docs/results.md, SDM: the largest deviation from FHJ's curve is −0.0176, −0.0135, −0.0107 W at
# D/Δx = 8, 12, 16 (at t ΔU/W = 40, 30, 30), shrinking with the resolution (observed orders 0.66, 0.80); the time
# after which the disc stays within 2 % of W of the centreline is 88.3, 83.8, 81.8 W/ΔU.

@pytest.fixture(scope="module")
def fhj(tmp_path_factory):
    return _run_and_report(tmp_path_factory, "sdm_d8", "sdm.yaml", "sdm", "numerics.resolution=8")["disc"]


def _fhj_time_within(band: float) -> float:
    """The time (W/ΔU) from which FHJ's digitised curve stays within ``band`` of the centreline y/W = 1/2."""
    t = np.array([p[0] for p in FHJ1994_MIGRATION])
    off = 0.5 - np.array([p[1] for p in FHJ1994_MIGRATION])
    k = int(np.flatnonzero(off > band)[-1])
    return float(t[k] + (t[k + 1] - t[k]) * (off[k] - band) / (off[k] - off[k + 1]))


@pytest.mark.slow
def test_the_disc_migrates_on_fhjs_curve_within_the_resolution_error_at_d8(fhj):
    """Feng, Hu & Joseph 1994 (their migration curve, digitised, studies/published.py::FHJ1994_MIGRATION).
    Measured at D/Δx = 8: the largest deviation −0.0173 W at t ΔU/W = 40, the disc migrating later than theirs, as
    at every resolution. Band: −0.022 to 0 W, the measured deviation plus 0.004 W (its change from D/Δx = 8 to 12)."""
    assert -0.022 < fhj["fhj_max_deviation"] < 0.0
    assert 30.0 <= fhj["fhj_max_deviation_at_w"] <= 50.0


@pytest.mark.slow
def test_the_disc_reaches_the_centreline_when_fhjs_does_within_the_resolution_error_at_d8(fhj):
    """FHJ 1994: the disc ends on the centreline (y/W = 0.4995 at t ΔU/W = 200) and stays within 2 % of W of it
    from t ΔU/W = 76.3 (their curve, interpolated). Measured at D/Δx = 8: y/W = 0.50011 at 200 and within 2 % of W
    from 88.5, 12.2 W/ΔU later than theirs, which the resolution series halves by D/Δx = 16 (81.8). Bands:
    0.5 ± 0.002 (measured 0.0001, 0.0008 in docs/results.md; FHJ 0.0005) and 0 to +15 W/ΔU (the measured lag plus
    3 W/ΔU)."""
    assert abs(fhj["y_over_w"] - 0.5) < 0.002
    lag = fhj["t_centreline_w"] - _fhj_time_within(0.02)
    assert 0.0 < lag < 15.0


# --- Single disc descent, Table 1 of the paper: Tofighi et al. (2015) ------------------------------------------
# configs/sdd.yaml at D/Δx = 10, implicit viscous predictor, WHM, λ_μ = 100, to t = 30, with the paper's operator,
# the Laplacian form of Eq. (14) (21,171 particles, 845 steps, 1:19 on one thread beside three other jobs).
# docs/results.md, "SDD: Table 1 at D/Δx = 10 and 14, implicit" and "Single disc descent (SDD): Table 1" (the
# Laplacian form): y_c − paper −0.048, +0.001, +0.029 D and v_c − paper +0.5, +0.9, +1.0 % (positive: slower) at
# D/Δx = 10, 14, 18; its y_c(30) is within 0.005 D of its own limit from D/Δx = 10 on (the stress form's tables of
# docs/method.md), which makes 10 the cheapest resolution that resolves it. The default stress form needs a finer
# spacing for the same y_c (below).

@pytest.fixture(scope="module")
def table1(tmp_path_factory):
    return _run_and_report(tmp_path_factory, "sdd_d10", "sdd.yaml", "table1", "numerics.resolution=10",
                           "numerics.viscous=implicit", "numerics.viscous_form=laplacian")["disc"]


@pytest.mark.slow
def test_the_disc_descends_to_table_1s_height_within_the_resolution_error_at_d10(table1):
    """Tofighi et al. 2015, Table 1, WHM, λ_μ = 100: y_c = 7.0217 D at t = 30. Measured at D/Δx = 10: 6.9717 D
    (−0.050 D; docs/results.md −0.048 D). Band: ± 0.07 D, the measured difference plus 0.02 D."""
    paper = table1_row("WHM", 100)
    assert (table1["paper_y_c"], table1["paper_v_c"]) == (paper.y_c, paper.v_c)
    assert table1["sample_time"] == 30.0
    assert abs(table1["y_c"] - paper.y_c) < 0.07


@pytest.mark.slow
def test_the_disc_descends_at_table_1s_speed_within_the_resolution_error_at_d10(table1):
    """Tofighi et al. 2015, Table 1, WHM, λ_μ = 100: v_c = −0.3565 √(gD) at t = 30. Measured at D/Δx = 10:
    −0.35446, 0.57 % slower, and 0.59 % slower when it passes the paper's y_c (at t = 29.86); docs/results.md: +0.5,
    +0.9, +1.0 % at D/Δx = 10, 14, 18. Band: ± 1.2 %, the largest of the series plus 0.2 points."""
    paper = table1_row("WHM", 100)
    assert abs((table1["v_c"] - paper.v_c) / abs(paper.v_c)) < 0.012
    assert abs((table1["v_c_at_pass"] - paper.v_c) / abs(paper.v_c)) < 0.012


# The default stress form of the viscous term (exact for rigid motion) at D/Δx = 14, implicit (40,377 particles, 1,232
# steps, 3:57 on one thread beside three other jobs): y_c − paper −0.285, −0.148, −0.077 D at D/Δx = 10, 14, 18
# (10 and 14 measured for this test, 18 in docs/results.md, "Rerun on the code of 6375c7e"), approaching the paper
# from below; v_c − paper −1.9, −0.64, +0.01 %. D/Δx = 14 is the cheapest spacing within 0.15 D of the paper.

@pytest.fixture(scope="module")
def table1_stress(tmp_path_factory):
    return _run_and_report(tmp_path_factory, "sdd_d14", "sdd.yaml", "table1", "numerics.resolution=14",
                           "numerics.viscous=implicit")["disc"]


@pytest.mark.slow
def test_the_default_stress_form_descends_as_table_1_within_the_resolution_error_at_d14(table1_stress):
    """Tofighi et al. 2015, Table 1, WHM, λ_μ = 100: y_c = 7.0217 D, v_c = −0.3565 at t = 30. Measured at
    D/Δx = 14 with the stress form: 6.8734 D (−0.148 D, of which −0.072 D is the change to D/Δx = 18) and −0.35878
    (0.64 % faster; 0.62 % when it passes the paper's y_c, at t = 29.59). Bands: ± 0.17 D and ± 0.9 %, the measured
    differences plus 0.02 D and 0.25 points."""
    paper = table1_row("WHM", 100)
    assert table1_stress["paper_y_c"] == paper.y_c
    assert abs(table1_stress["y_c"] - paper.y_c) < 0.17
    assert abs((table1_stress["v_c"] - paper.v_c) / abs(paper.v_c)) < 0.009
    assert abs((table1_stress["v_c_at_pass"] - paper.v_c) / abs(paper.v_c)) < 0.009
