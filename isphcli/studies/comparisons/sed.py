"""Single ellipse descent (SED, Xia et al., J. Fluid Mech. 625 (2009) 249): orientation, sideways drift and
settling speed columns of a report, and its figures.

Lengths are in the config's unit (L = A, the major axis), times in √(A/g) when the case is made dimensionless
with U = √(gA) (configs/sed.yaml). The body's orientation is the run file's ``body_theta`` (counter-clockwise
from its initial orientation, radians) plus its initial angle ``bodies[k].angle`` (degrees): the absolute angle
of the major axis from +x. Broadside on means the major axis horizontal, an angle of 0 mod 180°.
"""

from __future__ import annotations

import math

import numpy as np

from ...config.overrides import dotted_value
from ..figures import body_lines, finish
from ..published import XIA2009_SED, XIA2009_SED_EVENTS

TERMINAL_WINDOW = 0.2  # the terminal speed is the mean −v over this last fraction of the samples' time span
XIA_LABEL = "Xia et al. 2009 (45° release, digitised)"
REFERENCE_RELEASE_DEG = 45.0  # Xia et al.'s curves are of the release at 45°; other releases get no curve columns


def reference_units() -> tuple[float, float]:
    """(velocity √(gA) in cm/s, time √(A/g) in s) of Xia et al.'s ellipse (A = 0.1 cm, g = 981 cm/s²)."""
    a, g = XIA2009_SED_EVENTS["length_cm"], XIA2009_SED_EVENTS["gravity_cm_s2"]
    return math.sqrt(g * a), math.sqrt(a / g)


def _body(config: dict, b: int) -> dict:
    bodies = dotted_value(config, "bodies") or []
    return bodies[b] if b < len(bodies) else {}


def _length(config: dict, b: int) -> float:
    return float(_body(config, b).get("diameter", 1.0))


def absolute_angle_deg(case, b: int) -> np.ndarray:
    """The major axis' angle from +x in degrees: the initial ``angle`` plus ``body_theta``."""
    theta = case.series.get("body_theta")
    initial = float(_body(case.config, b).get("angle", 0.0))
    if theta is None:
        return np.full(case.time.shape, math.nan)
    return initial + np.degrees(theta[:, b])


def from_broadside_deg(angle_deg: float) -> float:
    """Distance of an axis' angle from the horizontal, mod 180°: in [0, 90]."""
    r = math.fmod(angle_deg, 180.0)
    r = r + 180.0 if r < 0 else r
    return min(r, 180.0 - r)


def terminal_speed(t: np.ndarray, v: np.ndarray, window: float = TERMINAL_WINDOW) -> float:
    """Mean of −v over the last ``window`` of the sampled time span (time-weighted, trapezoidal); NaN if the
    span is empty."""
    ok = np.isfinite(v)
    t, v = t[ok], v[ok]
    if t.size < 2 or t[-1] <= t[0]:
        return math.nan
    start = t[-1] - window * (t[-1] - t[0])
    keep = t >= start
    tt, vv = t[keep], v[keep]
    if tt.size < 2:
        return float(-v[-1])
    return float(-np.trapezoid(vv, tt) / (tt[-1] - tt[0]))


def sed_columns(case, b: int, sample_time: float | None) -> dict:
    """Final absolute angle of the major axis (deg) and its distance from broadside (deg, mod 180); the
    overshoot of the angle past broadside (the largest swing beyond the first broadside crossing, deg; 0
    when it never crosses); the largest sideways excursion |x − x0|/A and the height y/A where it happens;
    the terminal settling speed −v (mean over the last TERMINAL_WINDOW of the samples), in U and its ratio to
    the settling speed at the start of that window (near 1 when the descent is steady); and the comparison with
    Xia et al. (2009), ``_against_xia``."""
    a = _length(case.config, b)
    t = case.time
    x = case.series["body_x"][:, b]
    y = case.series["body_y"][:, b]
    v = case.series["body_v"][:, b]
    angle = absolute_angle_deg(case, b)
    final = float(angle[-1]) if angle.size else math.nan
    out = {"angle_deg": final,
           "angle_from_broadside_deg": from_broadside_deg(final) if math.isfinite(final) else math.nan}
    # the broadside line the body turns to: the multiple of 180° nearest its final angle
    target = 180.0 * round(final / 180.0) if math.isfinite(final) else math.nan
    rel = angle - target
    overshoot = 0.0
    if angle.size and math.isfinite(target) and rel[0] != 0.0:
        crossed = np.flatnonzero(np.sign(rel) != np.sign(rel[0]))
        if crossed.size:
            overshoot = float(np.max(np.abs(rel[crossed[0]:][np.sign(rel[crossed[0]:]) != np.sign(rel[0])])))
    out["angle_overshoot_deg"] = overshoot
    dev = np.abs(x - x[0]) if x.size else x
    k = int(np.nanargmax(dev)) if dev.size else -1
    out["max_drift_over_a"] = float(dev[k]) / a if k >= 0 else math.nan
    out["y_at_max_drift_over_a"] = float(y[k]) / a if k >= 0 else math.nan
    speed = terminal_speed(t, v)
    out["terminal_speed"] = speed
    if t.size >= 2:
        start = t[-1] - TERMINAL_WINDOW * (t[-1] - t[0])
        v_start = float(np.interp(start, t, v))
        out["terminal_speed_change"] = speed / -v_start if v_start else math.nan
    else:
        out["terminal_speed_change"] = math.nan
    out.update(_against_xia(case, b, a, y, x, angle, speed))
    return out


def _against_xia(case, b: int, a: float, y: np.ndarray, x: np.ndarray, angle: np.ndarray, speed: float) -> dict:
    """The terminal speed in cm/s against Xia et al.'s (any release), and for a release at 45° the largest
    signed deviations of the path x/A and of the angle (deg) from their curves, over the heights both cover
    while the body descends (up to its first rise)."""
    ev = XIA2009_SED_EVENTS
    velocity_cm_s, _ = reference_units()
    out = {"terminal_speed_cm_s": speed * velocity_cm_s, "ref_terminal_speed_cm_s": ev["terminal_speed_cm_s"],
           "terminal_speed_difference": speed * velocity_cm_s / ev["terminal_speed_cm_s"] - 1.0,
           "ref_angle_overshoot_deg": ev["angle_overshoot_deg"], "ref_max_drift_over_a": ev["max_drift_over_a"],
           "ref_y_at_max_drift_over_a": ev["y_at_max_drift_over_a"],
           "path_max_deviation_over_a": math.nan, "path_max_deviation_at_y_over_a": math.nan,
           "angle_max_deviation_deg": math.nan, "angle_max_deviation_at_y_over_a": math.nan}
    release = float(_body(case.config, b).get("angle", 0.0))
    if abs(release - REFERENCE_RELEASE_DEG) > 1e-9 or y.size < 2:
        return out  # the curves are of the 45° release
    rises = np.flatnonzero(np.diff(y) > 0.0)
    n = int(rises[0]) + 1 if rises.size else y.size  # the descent up to its first rise (a bounce at the bottom)
    if n < 2:
        return out
    height = y[:n][::-1] / a  # ascending for interpolation
    for key, curve, run in (("path", XIA2009_SED["path"], x[:n][::-1] / a),
                            ("angle", XIA2009_SED["angle"], angle[:n][::-1])):
        ref = np.array(curve)
        inside = (ref[:, 0] >= height[0]) & (ref[:, 0] <= height[-1])
        if inside.any():
            dev = np.interp(ref[inside, 0], height, run) - ref[inside, 1]
            k = int(np.argmax(np.abs(dev)))
            out[f"{key}_max_deviation_{'over_a' if key == 'path' else 'deg'}"] = float(dev[k])
            out[f"{key}_max_deviation_at_y_over_a"] = float(ref[inside, 0][k])
    return out


def sed_figures(data, rows, plt) -> list:
    """The path x/A against y/A, the major axis' angle against y/A and the settling speed −v against t,
    one line per case and body, with Xia et al.'s digitised curves (markers). Returns [(figure, file name)]."""
    cases = data.cases
    figures = []
    fig, ax = plt.subplots(figsize=(4.5, 8), dpi=120)
    for c, b, tag, colour, _ in body_lines(cases, plt):
        a = _length(c.config, b)
        ax.plot(c.series["body_x"][:, b] / a, c.series["body_y"][:, b] / a, color=colour, lw=1.4, label=tag)
    ref = np.array(XIA2009_SED["path"])
    ax.plot(ref[::2, 1], ref[::2, 0], "o", color="k", ms=3, mfc="none", label=XIA_LABEL)
    width = float(dotted_value(cases[0].config, "domain.width") or 0.0) if cases else 0.0
    if width > 0.0:
        for wall in (0.0, width):
            ax.axvline(wall, color="0.3", lw=1.5)
        ax.set_xlim(-0.1 * width, 1.1 * width)
    ax.set_xlabel("x / A")
    ax.set_ylabel("y / A")
    if width <= 0.0:
        ax.set_aspect("equal", adjustable="datalim")  # with the channel drawn, x is stretched to show the drift
    finish(fig, ax, "Ellipse path", loc="lower left")
    figures.append((fig, "sed_path.png"))

    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=120)
    for c, b, tag, colour, _ in body_lines(cases, plt):
        a = _length(c.config, b)
        ax.plot(c.series["body_y"][:, b] / a, absolute_angle_deg(c, b), color=colour, lw=1.4, label=tag)
    ref = np.array(XIA2009_SED["angle"])
    ax.plot(ref[::2, 0], ref[::2, 1], "o", color="k", ms=3, mfc="none", label=XIA_LABEL)
    ax.axhline(0.0, color="0.5", ls=":", label="broadside (major axis horizontal)")
    ax.invert_xaxis()  # the body falls: read left to right
    ax.set_xlabel("y / A (falling)")
    ax.set_ylabel("angle of the major axis from +x (deg)")
    finish(fig, ax, "Orientation against height")
    figures.append((fig, "sed_angle.png"))

    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=120)
    for c, b, tag, colour, _ in body_lines(cases, plt):
        ax.plot(c.time, -c.series["body_v"][:, b], color=colour, lw=1.4, label=tag)
    velocity_cm_s, time_s = reference_units()
    ref = np.array(XIA2009_SED["speed"])
    ax.plot(ref[::3, 0] / time_s, ref[::3, 1] / velocity_cm_s, "o", color="k", ms=3, mfc="none", label=XIA_LABEL)
    ax.set_xlabel("time t / √(A/g)")
    ax.set_ylabel("settling speed −v / √(gA)")
    finish(fig, ax, "Settling speed")
    figures.append((fig, "sed_speed.png"))
    return figures
