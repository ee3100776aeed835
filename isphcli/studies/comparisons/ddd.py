"""Two discs settling: the drafting–kissing–tumbling (DDD) events of a report, and its gap and path figures.

The events, read from the stored series of each case (per body row; the pair's events repeat on both rows):

* kissing: the smallest surface gap between the two discs (``body_gap``, the minimum over the steps since
  each sample) before they tumble, and its sample time;
* tumbling: the first sample at which the vertical order of the two discs is the reverse of the initial one
  (linear interpolation of y₁ − y₂ between samples);
* the peak settling speed of each disc, max(−v), and when;
* the time each disc reaches the bottom: the first sample at which its surface is within BOTTOM_GAP of the
  bottom wall (y − R for a disc).

Lengths in D, times in D/U with U = √(gD) (the config's units); the seconds of the cgs set-up are
t · √(D/g), given beside it when the config states D in cm (``physics`` does not; DDD_TIME_UNIT_S is the
Glowinski set-up's D = 0.2 cm, g = 981 cm/s²).

``reference: dkt_uhlmann`` (configs/dkt_uhlmann.yaml) gives the same events in the units of Uhlmann's (2005)
set-up (d = 0.25 cm) and compares each disc (the first body the trailing one, the second the leading one)
with his digitised curves (``reference.UHLMANN2005_DKT``): the fall distance below the top and the lateral
offset from the axis, in cm, against t in s; ``fall_max_deviation`` (in d) is the largest difference in the
fall distance over his curve, ``fall_max_deviation_drafting`` the same up to his kissing time, and for the
leading disc ``fall_max_deviation_koblitz`` that over the curve of Koblitz et al. (2017). The mirror
image of a run is an equally valid run, so the lateral offsets are compared on the side the leading disc
leaves to.
"""

from __future__ import annotations

import math

import numpy as np

from ...config.overrides import dotted_value
from ..figures import body_lines, finish
from ..published import KOBLITZ2017_DKT_LEADING, UHLMANN2005_DKT, UHLMANN2005_DKT_EVENTS

BOTTOM_GAP = 0.1  # surface gap to the bottom wall, in D, at which a disc "reaches the bottom"
DDD_LENGTH_CM, GRAVITY_CM_S2 = 0.2, 981.0  # Glowinski's set-up: D = 0.2 cm, g = 981 cm/s²


def time_unit_s(length_cm: float, gravity_cm_s2: float = GRAVITY_CM_S2) -> float:
    """D/U = √(D/g) in seconds for a set-up with D in cm."""
    return math.sqrt(length_cm / gravity_cm_s2)


DDD_TIME_UNIT_S = time_unit_s(DDD_LENGTH_CM)


def _signed_largest(values: np.ndarray) -> float:
    """The entry of largest magnitude, with its sign."""
    return float(values[int(np.argmax(np.abs(values)))])


def _radius(config: dict, b: int) -> float:
    bodies = dotted_value(config, "bodies") or []
    return 0.5 * float(bodies[b].get("diameter", 1.0)) if b < len(bodies) else 0.5


def _first_crossing(t: np.ndarray, f: np.ndarray) -> float:
    """First time f changes sign from its initial sign (linear between samples), NaN if never."""
    if t.size < 2 or not np.isfinite(f[0]) or f[0] == 0.0:
        return math.nan
    s0 = math.copysign(1.0, f[0])
    flipped = np.flatnonzero(np.sign(f) == -s0)
    if flipped.size == 0:
        return math.nan
    k = int(flipped[0])
    return float(t[k - 1] + (t[k] - t[k - 1]) * f[k - 1] / (f[k - 1] - f[k]))


def tumbling_time(case) -> float:
    y = case.series["body_y"]
    return _first_crossing(case.time, y[:, 0] - y[:, 1]) if y.shape[1] >= 2 else math.nan


def ddd_columns(case, b: int, sample_time: float | None, length_cm: float = DDD_LENGTH_CM,
                gravity_cm_s2: float = GRAVITY_CM_S2) -> dict:
    t = case.time
    y = case.series["body_y"][:, b]
    v = case.series["body_v"][:, b]
    gap = case.series.get("body_gap")
    tumble = tumbling_time(case)
    kiss_t, kiss_gap = math.nan, math.nan
    if gap is not None and np.isfinite(gap[:, b]).any():
        window = t <= tumble if math.isfinite(tumble) else np.ones_like(t, bool)
        g = np.where(window & np.isfinite(gap[:, b]), gap[:, b], np.inf)
        k = int(np.argmin(g))
        if math.isfinite(g[k]):
            kiss_t, kiss_gap = float(t[k]), float(g[k])
    k_peak = int(np.argmax(-v)) if v.size else 0
    bottom_gap = y - _radius(case.config, b)
    reached = np.flatnonzero(bottom_gap <= BOTTOM_GAP)
    t_bottom = float(t[reached[0]]) if reached.size else math.nan
    contact_steps = case.series.get("contact_steps")
    unit_s = time_unit_s(length_cm, gravity_cm_s2)
    return {
        "kissing_time": kiss_t,
        "kissing_time_s": kiss_t * unit_s,
        "kissing_gap": kiss_gap,
        "tumbling_time": tumble,
        "tumbling_time_s": tumble * unit_s,
        "peak_settling_speed": float(-v[k_peak]) if v.size else math.nan,
        "peak_settling_speed_cm_s": float(-v[k_peak]) * math.sqrt(gravity_cm_s2 * length_cm) if v.size
        else math.nan,
        "peak_time": float(t[k_peak]) if v.size else math.nan,
        "peak_time_s": float(t[k_peak]) * unit_s if v.size else math.nan,
        "bottom_time": t_bottom,
        "bottom_time_s": t_bottom * unit_s,
        "x_final": float(case.series["body_x"][-1, b]) if t.size else math.nan,
        "smallest_gap_all": float(np.nanmin(gap[:, b])) if gap is not None and np.isfinite(gap[:, b]).any()
        else math.nan,
        "contact_steps": int(contact_steps[-1]) if contact_steps is not None and contact_steps.size else 0,
    }


def ddd_figures(data, rows: list[dict], plt):
    """The surface gap between the discs against t, and the discs' paths in the x–y plane, one line per case
    and body. Returns [(fig, name), ...]."""
    figures = []
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=120)
    cmap = plt.get_cmap("tab10")
    for i, c in enumerate(data.cases):
        gap = c.series.get("body_gap")
        if gap is None:
            continue
        ax.semilogy(c.time, np.maximum(gap[:, 0], 1e-6), color=cmap(i % 10), lw=1.3, label=c.case_id)
        wall = c.series.get("body_wall_gap")
        if wall is not None:
            ax.semilogy(c.time, np.maximum(np.nanmin(wall, axis=1), 1e-6), color=cmap(i % 10), lw=0.8, ls=":")
    ax.set_xlabel("time t / √(D/g)")
    ax.set_ylabel("surface gap / D")
    ax.set_title("gap between the discs (solid) and smallest gap to a wall (dotted)", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    figures.append((fig, "gap.png"))

    fig, ax = plt.subplots(figsize=(4.5, 9), dpi=120)
    for c, b, tag, colour, style in body_lines(data.cases, plt):
        x, y = c.series["body_x"], c.series["body_y"]
        ax.plot(x[:, b], y[:, b], color=colour, lw=1.2, ls=style, label=tag)
        ax.plot(x[0, b], y[0, b], "o", color=colour, ms=3)
    width = float(dotted_value(data.cases[0].config, "domain.width") or 10.0) if data.cases else 10.0
    for wall in (0.0, width):
        ax.axvline(wall, color="0.3", lw=1.5)
    ax.set_xlim(-0.2, width + 0.2)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x / D")
    ax.set_ylabel("y / D")
    finish(fig, ax, "paths (dots: release)", legend_size=6, loc="lower left")
    figures.append((fig, "paths.png"))
    return figures


def _uhlmann_track(case, b: int, units: dict):
    """(t [s], fall distance below the top [cm], lateral offset [cm] on the leading disc's side) of body b."""
    d_cm = units["length_cm"]
    t_s = case.time * time_unit_s(d_cm, units["gravity_cm_s2"])
    height = float(dotted_value(case.config, "domain.height") or 0.0)
    width = float(dotted_value(case.config, "domain.width") or 0.0)
    x, y = case.series["body_x"], case.series["body_y"]
    lateral = (x - 0.5 * width) * d_cm
    lead = min(1, x.shape[1] - 1)
    side = 1.0
    if t_s.size and np.isfinite(lateral[-1, lead]) and lateral[-1, lead] < 0.0:
        side = -1.0
    return t_s, (height - y[:, b]) * d_cm, side * lateral[:, b]


def _uhlmann_role(case, b: int) -> str:
    names = list(getattr(case, "bodies", []) or [])
    if b < len(names) and names[b] in UHLMANN2005_DKT:
        return names[b]
    return "trailing" if b == 0 else "leading"


def dkt_uhlmann_columns(case, b: int, sample_time: float | None) -> dict:
    """The DDD events in Uhlmann's units and this disc against his digitised fall and lateral curves."""
    units = UHLMANN2005_DKT_EVENTS
    row = ddd_columns(case, b, sample_time, length_cm=units["length_cm"], gravity_cm_s2=units["gravity_cm_s2"])
    role = _uhlmann_role(case, b)
    ref = np.array(UHLMANN2005_DKT[role])
    t_s, fall, lateral = _uhlmann_track(case, b, units)
    inside = ref[:, 0] <= (t_s[-1] if t_s.size else -1.0)
    deviation, at, drafting = math.nan, math.nan, math.nan
    if inside.any() and t_s.size >= 2:
        dev = (np.interp(ref[inside, 0], t_s, fall) - ref[inside, 1]) / units["length_cm"]
        deviation = _signed_largest(dev)
        at = float(ref[inside, 0][int(np.argmax(np.abs(dev)))])
        before = ref[inside, 0] <= units["kissing_time_s"]
        if before.any():
            drafting = _signed_largest(dev[before])
    koblitz = math.nan
    if role == "leading" and t_s.size >= 2:
        kob = np.array(KOBLITZ2017_DKT_LEADING)
        kob = kob[kob[:, 0] <= t_s[-1]]
        if kob.size:
            koblitz = _signed_largest(np.interp(kob[:, 0], t_s, fall) - kob[:, 1]) / units["length_cm"]
    t_last_ref = float(ref[-1, 0])
    reached = t_s.size >= 2 and t_s[-1] >= t_last_ref
    row.update({
        "role": role,
        "ref_kissing_time_s": units["kissing_time_s"],
        "ref_tumbling_time_s": units["tumbling_time_s"],
        "ref_peak_settling_speed_cm_s": units["peak_fall_speed_cm_s"][role],
        "ref_peak_time_s": units["peak_time_s"][role],
        "fall_max_deviation": deviation,
        "fall_max_deviation_at_s": at,
        "fall_max_deviation_drafting": drafting,
        "fall_max_deviation_koblitz": koblitz,
        "fall_final_cm": float(np.interp(t_last_ref, t_s, fall)) if reached else math.nan,
        "ref_fall_final_cm": float(ref[-1, 1]),
        "lateral_final_cm": float(np.interp(t_last_ref, t_s, lateral)) if reached else math.nan,
        "ref_lateral_final_cm": float(ref[-1, 2]),
    })
    return row


def dkt_uhlmann_figures(data, rows: list[dict], plt):
    """The gap and path figures, and each disc's fall distance and lateral offset against t with Uhlmann's
    digitised curves and Koblitz et al.'s for the leading disc (markers)."""
    figures = ddd_figures(data, rows, plt)
    units = UHLMANN2005_DKT_EVENTS
    fig, (ax_f, ax_l) = plt.subplots(1, 2, figsize=(11, 4.5), dpi=120)
    for c, b, tag, colour, style in body_lines(data.cases, plt):
        t_s, fall, lateral = _uhlmann_track(c, b, units)
        ax_f.plot(t_s, fall, color=colour, lw=1.2, ls=style, label=tag)
        ax_l.plot(t_s, lateral, color=colour, lw=1.2, ls=style, label=tag)
    for role, marker in (("trailing", "s"), ("leading", "o")):
        ref = np.array(UHLMANN2005_DKT[role])
        label = f"Uhlmann 2005, {role}"
        ax_f.plot(ref[:, 0], ref[:, 1], marker, color="k", ms=3.5, mfc="none", label=label)
        ax_l.plot(ref[:, 0], ref[:, 2], marker, color="k", ms=3.5, mfc="none", label=label)
    kob = np.array(KOBLITZ2017_DKT_LEADING)
    ax_f.plot(kob[:, 0], kob[:, 1], "+", color="0.4", ms=5, label="Koblitz et al. 2017, leading")
    ax_l.plot(kob[:, 0], kob[:, 2], "+", color="0.4", ms=5, label="Koblitz et al. 2017, leading")
    ax_f.set_xlabel("t (s)")
    ax_f.set_ylabel("fall distance below the top (cm)")
    ax_l.set_xlabel("t (s)")
    ax_l.set_ylabel("lateral offset from the axis (cm)")
    finish(fig, ax_f, "fall distance", legend_size=6, loc="upper left")
    ax_l.set_title("lateral offset (on the leading disc's side)", fontsize=10)
    ax_l.grid(True, alpha=0.3)
    fig.tight_layout()
    figures.append((fig, "uhlmann.png"))
    return figures
