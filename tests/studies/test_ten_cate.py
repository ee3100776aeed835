"""The reference data of ten Cate et al. (2002), isphcli/studies/comparisons/ten_cate.py: each digitised curve is
a curve of the experiment as the paper describes it (release at rest 8 d above the bottom, the walls holding the
sphere below its unbounded speed, the terminal Reynolds numbers of the paper), the speed and the trajectory of one
case agree with each other, and the independent digitisations of E1 and E4 agree to the digitisations' spread."""

from __future__ import annotations

import numpy as np
import pytest

from isphcli.studies.comparisons import ten_cate as tc

ALL_CURVES = {
    **{f"speed {c}": tc.SPEED[c] for c in tc.CASES},
    **{f"gap {c}": tc.GAP[c] for c in tc.CASES},
    "sedfoam speed E1": tc.SEDFOAM_E1_SPEED,
    "sedfoam gap E1": tc.SEDFOAM_E1_GAP,
    "lethe speed E4": tc.LETHE_E4_SPEED,
}
SPEEDS = tc.SPEED
D = tc.SPHERE_DIAMETER


@pytest.mark.parametrize("name", ALL_CURVES)
def test_times_increase(name):
    times = np.array([t for t, _ in ALL_CURVES[name]])
    assert times[0] >= 0.0
    assert np.all(np.diff(times) > 0.0)


def test_release_state():
    assert tc.RELEASE_GAP == pytest.approx(0.120, abs=1e-12)
    assert tc.RELEASE_GAP == pytest.approx(8 * D, abs=1e-12)


@pytest.mark.parametrize("curve", [*SPEEDS.values(), tc.SEDFOAM_E1_SPEED, tc.LETHE_E4_SPEED])
def test_speed_starts_at_rest(curve):
    """At rest at t = 0, and the first digitised point (within 0.11 s of the release) is still well below the
    plateau: the curve is the start of the acceleration."""
    assert curve[0] == (0.0, 0.0)
    t1, u1 = curve[1]
    assert t1 < 0.11
    assert 0.0 < u1 < 0.5 * tc.plateau_speed(curve)


@pytest.mark.parametrize("curve", [*tc.GAP.values(), tc.SEDFOAM_E1_GAP])
def test_gap_from_release_to_bottom(curve):
    """The first digitised gap (within 0.11 s of the release) is the release gap of 8 d to 3 % (the offset of
    the basilisk-C digitisation is 2.3 % at most), the gap only shrinks, and the sphere ends within 0.15 d of
    the bottom."""
    gaps = np.array([h for _, h in curve])
    assert curve[0][0] < 0.11
    assert gaps[0] == pytest.approx(tc.RELEASE_GAP, rel=0.03)
    assert np.all(np.diff(gaps) <= 0.0)
    assert 0.0 < gaps[-1] < 0.15 * D


def test_plateaus_order_and_below_unbounded_speed():
    plateaus = [tc.MEASURED_PLATEAU[c] for c in tc.CASES]
    assert plateaus == [tc.plateau_speed(SPEEDS[c]) for c in tc.CASES]
    assert all(a < b for a, b in zip(plateaus, plateaus[1:]))
    for case, plateau in zip(tc.CASES, plateaus):
        assert plateau < tc.FLUIDS[case].u_inf, case


@pytest.mark.parametrize("case", tc.CASES)
def test_terminal_reynolds_numbers(case):
    """ρ_f u_max d / μ_f from the measured plateau is the paper's Re (from u∞) to 25 %, and ρ_f u∞ d / μ_f
    reproduces the paper's Re to its rounding."""
    fluid = tc.FLUIDS[case]
    assert tc.reynolds(case, tc.MEASURED_PLATEAU[case]) == pytest.approx(fluid.reynolds, rel=0.25)
    assert tc.reynolds(case, fluid.u_inf) == pytest.approx(fluid.reynolds, rel=0.03)


@pytest.mark.parametrize("case", tc.CASES)
def test_speed_is_the_gap_slope(case):
    """The two digitised figures of one case agree: over the middle 40 % of the descent the gap's mean slope is
    the mean speed to 5 %."""
    gap, speed = tc.GAP[case], tc.SPEED[case]
    t1, t2 = 0.3 * gap[-1][0], 0.7 * gap[-1][0]
    slope = (tc.interpolate(gap, t1) - tc.interpolate(gap, t2)) / (t2 - t1)
    mean_speed = tc.interpolate(speed, np.linspace(t1, t2, 401)).mean()
    assert slope == pytest.approx(mean_speed, rel=0.05)


def test_independent_digitisations_agree():
    """E1 by basilisk-C and by SedFoam: the speeds within 2 mm/s and the gaps within 0.3 d over 0.2–4 s, the
    plateaus within 5 %; E4 by basilisk-C and by Lethe: the speeds within 5 mm/s over 0.1–1.1 s (after the
    first, steepest part of the acceleration and before the bottom), the plateaus within 1 %."""
    t = np.linspace(0.2, 4.0, 77)
    assert np.max(np.abs(tc.interpolate(tc.SPEED["E1"], t) - tc.interpolate(tc.SEDFOAM_E1_SPEED, t))) < 0.002
    assert np.max(np.abs(tc.interpolate(tc.GAP["E1"], t) - tc.interpolate(tc.SEDFOAM_E1_GAP, t))) < 0.3 * D
    assert tc.plateau_speed(tc.SEDFOAM_E1_SPEED) == pytest.approx(tc.MEASURED_PLATEAU["E1"], rel=0.05)
    t = np.linspace(0.1, 1.1, 41)
    assert np.max(np.abs(tc.interpolate(tc.SPEED["E4"], t) - tc.interpolate(tc.LETHE_E4_SPEED, t))) < 0.005
    assert tc.plateau_speed(tc.LETHE_E4_SPEED) == pytest.approx(tc.MEASURED_PLATEAU["E4"], rel=0.01)


def test_interpolate_and_plateau_speed():
    curve = ((0.0, 0.0), (1.0, 2.0), (3.0, 1.0))
    assert tc.plateau_speed(curve) == 2.0
    assert tc.interpolate(curve, 1.0) == 2.0
    assert tc.interpolate(curve, 0.25) == pytest.approx(0.5)
    assert isinstance(tc.interpolate(curve, 2.0), float)
    np.testing.assert_allclose(tc.interpolate(curve, [0.0, 2.0, 3.0]), [0.0, 1.5, 1.0])
    for outside in (-1e-9, 3.0 + 1e-9, [0.5, 4.0]):
        with pytest.raises(ValueError):
            tc.interpolate(curve, outside)
