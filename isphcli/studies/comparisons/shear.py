"""Discs in plane Couette flow: rotation (SDR) and migration (SDM) columns of a report.

The channel's walls move along x at ``physics.wall_velocity_bottom/top``; the shear rate is
γ̇ = (u_top − u_bottom)/H with H the channel height, and lengths and times are in the config's units
(L = D). The disc turns with the shear's vorticity: clockwise, ω < 0, for u_top > u_bottom, so ω/γ̇ → −1/2 in
unbounded Stokes flow (the sign convention of the run file: counter-clockwise positive).
"""

from __future__ import annotations

import math

import numpy as np

from ...config.overrides import dotted_value
from ...creeping_flow import confined_rotation_rate
from ..figures import body_lines, finish
from ..published import FHJ1994_MIGRATION
from .sampling import sample_at

STEADY_WINDOW = 10.0  # time units over which a "steady" rotation rate may change by at most STEADY_CHANGE
STEADY_CHANGE = 0.01
CENTRELINE_BAND = 0.02  # of the width: "at the centreline"


def _channel(config: dict) -> tuple[float, float, float, float]:
    """(height H, γ̇, ν, bottom wall speed) of the case."""
    height = float(dotted_value(config, "domain.height"))
    ub = float(dotted_value(config, "physics.wall_velocity_bottom") or 0.0)
    ut = float(dotted_value(config, "physics.wall_velocity_top") or 0.0)
    nu = 1.0 / float(dotted_value(config, "physics.reynolds"))
    return height, (ut - ub) / height, nu, ub


def _diameter(config: dict, b: int) -> float:
    bodies = dotted_value(config, "bodies") or []
    return float(bodies[b].get("diameter", 1.0)) if b < len(bodies) else 1.0


def _stokes_rotation(confinement: float, config: dict) -> float:
    """The creeping-flow ω/γ̇ of the same confinement and, for a periodic channel, the same period
    (``creeping_flow.confined_rotation_rate``); NaN outside the range it is verified on."""
    if not 0.0 < confinement <= 0.6:
        return math.nan
    height = float(dotted_value(config, "domain.height"))
    periodic = bool(dotted_value(config, "domain.periodic_x"))
    period = float(dotted_value(config, "domain.width")) / height if periodic else None
    return confined_rotation_rate(confinement, period_over_width=period)


def sdr_columns(case, b: int, sample_time: float | None) -> dict:
    """Re_p = γ̇D²/ν, D/W, ω/γ̇ at the sample time (default: the last sample) and its relative change over the
    last STEADY_WINDOW time units before it; ``steady`` when that change is below STEADY_CHANGE. Beside them the
    creeping-flow rate of the same channel (``stokes_confined``) and the relative difference of the rates from it
    (positive: the disc turns faster), the reference for Re_p → 0 (inertia lowers |ω| further)."""
    height, shear, nu, _ = _channel(case.config)
    diameter = _diameter(case.config, b)
    t = case.time
    omega = case.series["body_omega"][:, b]
    when = sample_time if sample_time is not None else (float(t[-1]) if t.size else math.nan)
    now = sample_at(t, omega, when)
    before = sample_at(t, omega, when - STEADY_WINDOW)
    change = abs(now - before) / abs(now) if now and math.isfinite(before) else math.nan
    ratio = now / shear if shear else math.nan
    stokes = _stokes_rotation(diameter / height, case.config)
    return {
        "particle_reynolds": shear * diameter ** 2 / nu,
        "confinement": diameter / height,
        "omega_over_shear": ratio,
        "omega_change_last_10": change,
        "steady": bool(change < STEADY_CHANGE) if math.isfinite(change) else False,
        "stokes_unbounded": -0.5,
        "stokes_confined": stokes,
        "stokes_confined_difference": (ratio - stokes) / stokes if math.isfinite(stokes) else math.nan,
    }


def sdm_columns(case, b: int, sample_time: float | None) -> dict:
    """Lateral position y/W at the sample time, the time (in W/ΔU) after which the disc stays within
    CENTRELINE_BAND·W of the centreline, and the slip velocity u_c − u_fluid(y_c) at the sample time."""
    height, shear, nu, ub = _channel(case.config)
    t = case.time
    y = case.series["body_y"][:, b]
    u = case.series["body_u"][:, b]
    when = sample_time if sample_time is not None else (float(t[-1]) if t.size else math.nan)
    y_now = sample_at(t, y, when)
    off = np.abs(y - 0.5 * height) > CENTRELINE_BAND * height
    if t.size and not off[-1]:
        last_off = np.flatnonzero(off)
        settle = float(t[last_off[-1] + 1]) if last_off.size else float(t[0])
    else:
        settle = math.nan
    delta_u = abs(shear) * height  # ΔU
    time_unit_w = height / delta_u if delta_u else math.nan  # W/ΔU in the run's time unit
    # against FHJ's curve, mirrored for a release from the upper half (y/W → 1 − y/W)
    released_low = y.size and y[0] < 0.5 * height
    t_ref = np.array([p[0] for p in FHJ1994_MIGRATION]) * time_unit_w
    y_ref = np.array([p[1] for p in FHJ1994_MIGRATION])
    y_ref = y_ref if released_low else 1.0 - y_ref
    inside = t_ref <= (t[-1] if t.size else -1.0) + 1e-9
    if inside.any() and t.size:
        deviation = np.interp(t_ref[inside], t, y / height) - y_ref[inside]
        worst = int(np.argmax(np.abs(deviation)))
        fhj_max, fhj_at = float(deviation[worst]), float(t_ref[inside][worst] / time_unit_w)
    else:
        fhj_max, fhj_at = math.nan, math.nan
    return {
        "y_over_w": y_now / height,
        "fhj_max_deviation": fhj_max,
        "fhj_max_deviation_at_w": fhj_at,
        "t_centreline_w": settle / time_unit_w,
        "slip_velocity": sample_at(t, u, when) - (ub + shear * y_now),
        "reynolds_w": delta_u * height / nu,
    }


def sdr_figure(data, rows: list[dict], plt):
    """ω/γ̇ against Re_p, one line per confinement D/W, each with its creeping-flow value (dashed) and the unbounded
    Stokes value marked. Returns [(fig, name)]."""
    fig, ax = plt.subplots(figsize=(6.5, 4.5), dpi=120)
    groups: dict[float, list[tuple[float, float]]] = {}
    stokes: dict[float, float] = {}
    for r in rows:
        if math.isfinite(r.get("omega_over_shear", math.nan)):
            conf = round(r["confinement"], 6)
            groups.setdefault(conf, []).append((r["particle_reynolds"], -r["omega_over_shear"]))
            if math.isfinite(r.get("stokes_confined", math.nan)):
                stokes[conf] = -r["stokes_confined"]
    for conf, pts in sorted(groups.items()):
        pts.sort()
        line, = ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=f"isph, D/W = {conf:g}")
        if conf in stokes:
            ax.axhline(stokes[conf], color=line.get_color(), ls="--", lw=0.9,
                       label=f"creeping flow, D/W = {conf:g}: {stokes[conf]:.4f}")
    ax.axhline(0.5, color="0.5", ls=":", label="unbounded Stokes flow, 1/2")
    ax.set_xscale("log")
    ax.set_xlabel("particle Reynolds number Re_p = γ̇D²/ν")
    ax.set_ylabel("steady rotation rate −ω/γ̇")
    finish(fig, ax, "Free disc in plane Couette flow", legend_size=8)
    return [(fig, "omega_over_shear.png")]


def sdm_figure(data, rows: list[dict], plt):
    """y/W against t ΔU/W for every case, with the curve of Feng, Hu & Joseph (1994) (mirrored for a release from
    the upper half). Returns [(fig, name)]."""
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=120)
    t_ref = np.array([p[0] for p in FHJ1994_MIGRATION])
    y_ref = np.array([p[1] for p in FHJ1994_MIGRATION])
    ax.plot(t_ref, y_ref, "ks", ms=4, mfc="none", label="Feng, Hu & Joseph 1994 (digitised)")
    ax.plot(t_ref, 1.0 - y_ref, "ks", ms=4, mfc="none")
    for c, b, tag, colour, _ in body_lines(data.cases, plt):
        height, shear, _, _ = _channel(c.config)
        unit = 1.0 / abs(shear) if shear else math.nan  # W/ΔU in the run's time unit
        ax.plot(c.time / unit, c.series["body_y"][:, b] / height, color=colour, lw=1.3, label=tag)
    ax.axhline(0.5, color="0.6", lw=0.8, ls=":")
    ax.set_xlabel("time t ΔU / W")
    ax.set_ylabel("lateral position y / W")
    finish(fig, ax, "Disc migration in plane Couette flow, Re = ΔU W/ν = 40")
    return [(fig, "y_over_w.png")]
