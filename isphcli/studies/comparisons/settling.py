"""A disc settling in creeping flow on the axis of a closed box (``configs/sdd_creeping.yaml``): its settling speed
against the exact Stokes speed of the same box.

The reference is the drag F = λ μ U of a cylinder translating along the centreline of a closed rectangular box,
midway between its ends (``creeping_flow.confined_translation_drag``), so a disc of area A and density ratio
λ_ρ settles at U_S = (λ_ρ − 1) ρ_f g A / (λ μ_f) once its acceleration has died away. Lengths and times are in the
config's units (ρ_f = 1, μ_f = 1/Re). The reference needs the disc centred in a box with walls all round; for any
other set-up the columns are NaN. The run's particle Reynolds number U D/ν should be ≪ 1 (it is reported).
"""

from __future__ import annotations

import math

from ...config.overrides import dotted_value
from ...creeping_flow import confined_translation_drag
from ..figures import finish
from .sampling import sample_at

CENTRED = 1e-6  # |offset of the release point from the box's centre| / its width: "centred"
STEADY_WINDOW = 1.0  # time units over which the report gives the settling speed's relative change


def stokes_settling_speed(config: dict, b: int = 0) -> float:
    """U_S of body ``b`` of a case config, or NaN when the set-up is not a centred disc in a closed box."""
    bodies = dotted_value(config, "bodies") or []
    if b >= len(bodies) or bodies[b].get("shape", "disc") != "disc":
        return math.nan
    if dotted_value(config, "domain.periodic_x") or dotted_value(config, "domain.periodic_y"):
        return math.nan
    width = float(dotted_value(config, "domain.width"))
    height = float(dotted_value(config, "domain.height"))
    diameter = float(bodies[b].get("diameter", 1.0))
    cx, cy = (float(v) for v in bodies[b]["center"])
    gravity = dotted_value(config, "physics.gravity") or [0.0, 0.0]
    if abs(cx - 0.5 * width) > CENTRED * width or abs(cy - 0.5 * height) > CENTRED * width:
        return math.nan
    if abs(float(gravity[0])) > 0.0 or float(gravity[1]) >= 0.0 or not 0.0 < diameter < width < height:
        return math.nan
    density_ratio = float(dotted_value(config, "physics.density_ratio") or 1.0)
    viscosity = 1.0 / float(dotted_value(config, "physics.reynolds"))
    drag = confined_translation_drag(diameter / width, box_half_length=0.5 * height / width)
    weight = (density_ratio - 1.0) * abs(float(gravity[1])) * math.pi * diameter ** 2 / 4.0
    return weight / (drag * viscosity)


def creeping_settling_columns(case, b: int, sample_time: float | None) -> dict:
    """The settling speed −v_c at the sample time (default: the last sample), its relative change over the
    STEADY_WINDOW before it, the particle Reynolds number U D/ν, the Stokes speed of the same box
    (``stokes_speed``) and the relative difference from it (positive: the disc falls faster)."""
    t = case.time
    when = sample_time if sample_time is not None else float(t[-1])
    v = -case.series["body_v"][:, b]
    speed = sample_at(t, v, when)
    before = sample_at(t, v, when - STEADY_WINDOW)
    stokes = stokes_settling_speed(case.config, b)
    bodies = dotted_value(case.config, "bodies") or []
    diameter = float(bodies[b].get("diameter", 1.0)) if b < len(bodies) else 1.0
    reynolds = float(dotted_value(case.config, "physics.reynolds"))
    return {
        "settling_speed": speed,
        "speed_change_last_1": (speed - before) / speed if speed and math.isfinite(before) else math.nan,
        "particle_reynolds": speed * diameter * reynolds,
        "stokes_speed": stokes,
        "stokes_difference": (speed - stokes) / stokes if math.isfinite(stokes) else math.nan,
    }


def creeping_settling_figure(data, rows: list[dict], plt):
    """|settling speed/U_S − 1| against Δx/D on log axes, one line per viscous form and viscosity ratio (from the
    cases' configs), the difference of the two forms where both ran at two resolutions or more, and a first-order
    slope for reference. Returns [(fig, name)]."""
    groups: dict[tuple, list[tuple[float, float]]] = {}
    cases = {c.case_id: c for c in data.cases}
    for r in rows:
        c = cases.get(r["case"])
        error = r.get("stokes_difference", math.nan)
        if c is None or not math.isfinite(error):
            continue
        key = (str(dotted_value(c.config, "numerics.viscous_form") or "stress"),
               float(dotted_value(c.config, "numerics.viscosity_ratio") or 1.0))
        groups.setdefault(key, []).append((1.0 / float(dotted_value(c.config, "numerics.resolution")), error))
    if not groups:
        return []
    fig, ax = plt.subplots(figsize=(6.5, 4.5), dpi=120)
    for (form, ratio), pts in sorted(groups.items()):
        pts.sort()
        ax.plot([p[0] for p in pts], [abs(p[1]) for p in pts], "o-" if len(pts) > 1 else "s",
                label=f"{form} form, λ_μ = {ratio:g}" + (" (settles fast)" if pts[0][1] > 0 else ""))
    for ratio in sorted({k[1] for k in groups}):
        stress = dict(groups.get(("stress", ratio), []))
        laplacian = dict(groups.get(("laplacian", ratio), []))
        common = sorted(set(stress) & set(laplacian))
        if len(common) > 1:
            ax.plot(common, [abs(stress[d] - laplacian[d]) for d in common], "^--", color="0.35",
                    label=f"stress − Laplacian, λ_μ = {ratio:g}")
    spacing = sorted({p[0] for pts in groups.values() for p in pts})
    top = max(abs(p[1]) for pts in groups.values() for p in pts)
    ax.plot(spacing, [top * s / spacing[-1] for s in spacing], "k:", lw=0.9, label="first order")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("particle spacing Δx / D")
    ax.set_ylabel("|settling speed / Stokes speed − 1|")
    finish(fig, ax, "Disc settling in creeping flow against the exact Stokes speed", legend_size=8)
    return [(fig, "settling_error.png")]

