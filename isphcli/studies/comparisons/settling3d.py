"""A sphere settling in a closed 3-D box (a run of a config with ``domain.depth``): its settling-speed series and,
where the run is one of ten Cate et al.'s four experiments (``ten_cate.py``), the comparison with their measured
speed and gap curves (docs/cases.md, ten Cate).

A run is a ten Cate experiment when its box, its release height and its fluid are the paper's: the config's
numbers are turned back into SI units with the paper's d = 15 mm, ρ_s = 1120 kg/m³ and g = 9.81 m/s² (L = d over
the sphere's diameter in the config, U = √(g L/|g|) from the config's gravity, ρ_f = ρ_s/λ_ρ, μ_f = ρ_f U L/Re), so
the comparison does not depend on which reference velocity a config chose; it then takes the fluid whose ρ_f and
μ_f match to ``MATCH`` (relative). The speed is u = −w, positive downwards, and the gap is the sphere's surface
above the bottom wall, as in the paper's Fig. 5.
"""

from __future__ import annotations

import math

import numpy as np

from ...config.overrides import dotted_value
from . import ten_cate as tc
from .sampling import sample_at

GRAVITY = 9.81  # m/s², the paper's
MATCH = 0.01  # relative tolerance of a fluid's ρ_f and μ_f, and of the box and the release height
PLATEAU_FRACTION = 0.98  # the measured curve is on its plateau from where it first reaches this fraction of its peak


def is_3d(config: dict) -> bool:
    return dotted_value(config, "domain.depth") is not None


def _body(config: dict, b: int) -> dict:
    bodies = dotted_value(config, "bodies") or []
    return bodies[b] if b < len(bodies) and isinstance(bodies[b], dict) else {}


def units(config: dict, b: int = 0) -> dict:
    """The config's units in SI with the paper's sphere and gravity: length L [m], velocity U [m/s], time L/U [s]."""
    diameter = float(_body(config, b).get("diameter", 1.0))
    length = tc.SPHERE_DIAMETER / diameter
    g = math.sqrt(sum(float(v) ** 2 for v in (dotted_value(config, "physics.gravity") or [0.0, 0.0, 0.0])))
    velocity = math.sqrt(GRAVITY * length / g) if g > 0 else math.nan
    return {"length_m": length, "velocity_m_s": velocity, "time_s": length / velocity}


def _close(value: float, reference: float) -> bool:
    return abs(value / reference - 1.0) <= MATCH


def ten_cate_fluid(config: dict, b: int = 0) -> str | None:
    """The ten Cate experiment (E1 … E4) a 3-D run's config is, or None (module docstring)."""
    if not is_3d(config) or not _body(config, b):
        return None
    u = units(config, b)
    if not math.isfinite(u["velocity_m_s"]):
        return None
    box = [float(dotted_value(config, f"domain.{k}")) * u["length_m"] for k in ("width", "depth", "height")]
    centre = _body(config, b).get("center") or [0.0, 0.0, 0.0]
    if len(centre) != 3 or not all(_close(v, ref) for v, ref in zip(box, tc.BOX)) \
            or not _close(float(centre[2]) * u["length_m"], tc.RELEASE_CENTRE_HEIGHT):
        return None
    rho = tc.SPHERE_DENSITY / float(dotted_value(config, "physics.density_ratio") or 1.0)
    mu = rho * u["velocity_m_s"] * u["length_m"] / float(dotted_value(config, "physics.reynolds"))
    for name, fluid in tc.FLUIDS.items():
        if _close(rho, fluid.density) and _close(mu, fluid.viscosity):
            return name
    return None


def _curve_at(curve, t_s: np.ndarray) -> np.ndarray:
    """A (t, value) curve at the times ``t_s``, NaN outside its span (no extrapolation; 1e-9 s of slack for the
    round-off of a run's times converted to seconds)."""
    times = np.array([p[0] for p in curve])
    values = np.array([p[1] for p in curve])
    out = np.interp(t_s, times, values)
    out[(t_s < times[0] - 1e-9) | (t_s > times[-1] + 1e-9)] = np.nan
    return out


def _gap(case, b: int) -> np.ndarray:
    gap = case.series.get("body_bottom_gap")
    if gap is not None:
        return gap[:, b]
    return case.series["body_z"][:, b] - 0.5 * float(_body(case.config, b).get("diameter", 1.0))


def settling_series(case, b: int) -> dict:
    """Body ``b``'s series in the config's units (t, z, w, the speed −w and the gap to the bottom) and in SI, with
    the measured speed and gap of its ten Cate experiment at the same times (NaN outside the measured span, and
    without an experiment) and the relative differences: the speed against the measured plateau, the gap in d."""
    u = units(case.config, b)
    t = np.asarray(case.time, float)
    speed, gap = -case.series["body_w"][:, b], _gap(case, b)
    out = {"t": t, "z": case.series["body_z"][:, b], "w": case.series["body_w"][:, b], "speed": speed, "gap": gap,
           "t_s": t * u["time_s"], "speed_m_s": speed * u["velocity_m_s"], "gap_m": gap * u["length_m"]}
    fluid = ten_cate_fluid(case.config, b)
    nan = np.full(t.shape, np.nan)
    paper_speed = _curve_at(tc.SPEED[fluid], out["t_s"]) if fluid else nan
    paper_gap = _curve_at(tc.GAP[fluid], out["t_s"]) if fluid else nan
    plateau = tc.MEASURED_PLATEAU[fluid] if fluid else math.nan
    out.update(paper_speed_m_s=paper_speed, paper_gap_m=paper_gap,
               speed_difference=(out["speed_m_s"] - paper_speed) / plateau,
               gap_difference_d=(out["gap_m"] - paper_gap) / tc.SPHERE_DIAMETER)
    return out


def settling_columns(case, b: int, sample_time: float | None) -> dict:
    """The table's columns of a 3-D body: z_c and w_c at the sample time, the gap to the bottom, the settling
    speed there and its peak over the run; for a ten Cate experiment (``tencate``) the same in SI units beside the
    measured values and the relative differences, the measured plateau (its peak) and the rms differences of the
    speed (relative to the plateau) and of the gap (in d) over the measured points inside the run's span."""
    if not is_3d(case.config) or "body_w" not in case.series or case.time.size == 0:
        return {}
    t = np.asarray(case.time, float)
    when = sample_time if sample_time is not None else float(t[-1])
    s = settling_series(case, b)
    k = int(np.nanargmax(s["speed"])) if np.isfinite(s["speed"]).any() else 0
    row = {"z_c": sample_at(t, s["z"], when), "w_c": sample_at(t, s["w"], when),
           "bottom_gap": sample_at(t, s["gap"], when), "settling_speed": sample_at(t, s["speed"], when),
           "peak_speed": float(s["speed"][k]), "t_peak": float(t[k])}
    fluid = ten_cate_fluid(case.config, b)
    if fluid is None:
        return row
    u = units(case.config, b)
    when_s = when * u["time_s"]
    speed_m_s = row["settling_speed"] * u["velocity_m_s"]
    gap_m = row["bottom_gap"] * u["length_m"]
    paper_speed = _curve_at(tc.SPEED[fluid], np.array([when_s]))[0]
    paper_gap = _curve_at(tc.GAP[fluid], np.array([when_s]))[0]
    plateau = tc.MEASURED_PLATEAU[fluid]
    peak_m_s = row["peak_speed"] * u["velocity_m_s"]
    measured = np.array(tc.SPEED[fluid])
    on_plateau = float(measured[np.argmax(measured[:, 1] >= PLATEAU_FRACTION * plateau), 0])
    row.update({
        "tencate": fluid, "t_s": when_s, "speed_m_s": speed_m_s, "paper_speed_m_s": paper_speed,
        "speed_difference": (speed_m_s - paper_speed) / paper_speed if paper_speed else math.nan,
        "gap_mm": 1e3 * gap_m, "paper_gap_mm": 1e3 * paper_gap,
        "gap_difference": (gap_m - paper_gap) / paper_gap if paper_gap else math.nan,
        "peak_speed_m_s": peak_m_s, "paper_plateau_m_s": plateau,
        "plateau_difference": (peak_m_s - plateau) / plateau,
        # whether the run reached the time the measured sphere is on its plateau: else its peak is no plateau
        "paper_plateau_from_s": on_plateau, "reached_plateau": bool(t[-1] * u["time_s"] >= on_plateau),
        "speed_rms_difference": _rms_at(tc.SPEED[fluid], s["t_s"], s["speed_m_s"], plateau),
        "gap_rms_difference_d": _rms_at(tc.GAP[fluid], s["t_s"], s["gap_m"], tc.SPHERE_DIAMETER),
    })
    return row


def _rms_at(curve, t_s: np.ndarray, values: np.ndarray, scale: float) -> float:
    """The rms of (run − measured)/scale at the measured points inside the run's span (after t = 0), the run
    interpolated linearly in time; NaN when none lies inside."""
    ok = np.isfinite(values)
    t_s, values = t_s[ok], values[ok]
    points = np.array([p for p in curve if 0.0 < p[0] and t_s.size and p[0] <= t_s[-1]])
    if points.size == 0:
        return math.nan
    run = np.interp(points[:, 0], t_s, values)
    return float(np.sqrt(np.mean(((run - points[:, 1]) / scale) ** 2)))


def settling_table(cases) -> tuple[list[str], list[dict]]:
    """Every sample of every 3-D body as rows (case, body and ``settling_series``' columns), for the CSV beside
    the report's table and for the printed series."""
    columns = ["case", "body", "t", "z", "w", "speed", "gap", "t_s", "speed_m_s", "gap_m", "paper_speed_m_s",
               "paper_gap_m", "speed_difference", "gap_difference_d"]
    rows = []
    for c in cases:
        if not is_3d(c.config) or "body_w" not in c.series:
            continue
        for b, body in enumerate(c.bodies):
            s = settling_series(c, b)
            for k in range(s["t"].size):
                rows.append({"case": c.case_id, "body": body, **{name: float(s[name][k]) for name in columns[2:]}})
    return columns, rows


def settling_figures(data, rows: list[dict], plt) -> list:
    """The settling speed and the gap to the bottom against time for every 3-D body, in seconds, m/s and mm where
    the run is a ten Cate experiment, beside the measured curves (and the independent digitisations of E1 and E4);
    in the config's units otherwise. Returns [(fig, name)]."""
    lines = [(c, b) for c in data.cases if is_3d(c.config) and "body_w" in c.series for b in range(len(c.bodies))]
    if not lines:
        return []
    si = all(ten_cate_fluid(c.config, b) is not None for c, b in lines)
    fig, (ax_u, ax_g) = plt.subplots(2, 1, figsize=(8, 7.5), dpi=120, sharex=True)
    cmap = plt.get_cmap("tab10")
    fluids = []
    for i, (c, b) in enumerate(lines):
        s = settling_series(c, b)
        tag = c.case_id + (f" {c.bodies[b]}" if len(c.bodies) > 1 else "")
        x = s["t_s"] if si else s["t"]
        ax_u.plot(x, s["speed_m_s"] if si else s["speed"], color=cmap(i % 10), lw=1.4, label=tag)
        ax_g.plot(x, 1e3 * s["gap_m"] if si else s["gap"], color=cmap(i % 10), lw=1.4, label=tag)
        fluid = ten_cate_fluid(c.config, b)
        if fluid and fluid not in fluids:
            fluids.append(fluid)
    if si:
        for j, fluid in enumerate(fluids):
            style = dict(color="k", marker="os^d"[j % 4], ms=3.5, mfc="none", ls="none")
            ts, us = zip(*tc.SPEED[fluid])
            ax_u.plot(ts, us, label=f"ten Cate {fluid}, measured", **style)
            tg, hg = zip(*tc.GAP[fluid])
            ax_g.plot(tg, [1e3 * h for h in hg], label=f"ten Cate {fluid}, measured", **style)
            other = {"E1": tc.SEDFOAM_E1_SPEED, "E4": tc.LETHE_E4_SPEED}.get(fluid)
            if other is not None:
                to, uo = zip(*other)
                ax_u.plot(to, uo, color="0.5", lw=0.8, ls="--", label=f"{fluid}, another digitisation")
            if fluid == "E1":  # the measured gap curve above starts 0.13–0.18 d high (docs/space3d_reference.md)
                to, ho = zip(*tc.SEDFOAM_E1_GAP)
                ax_g.plot(to, [1e3 * h for h in ho], color="0.5", lw=0.8, ls="--", label="E1, another digitisation")
    ax_u.set_ylabel("settling speed (m/s)" if si else "settling speed −w (U)")
    ax_g.set_ylabel("gap to the bottom (mm)" if si else "gap to the bottom (L)")
    ax_g.set_xlabel("time (s)" if si else "time (L/U)")
    for ax in (ax_u, ax_g):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    ax_u.set_title("sphere settling in a closed box" + (" against ten Cate et al. (2002), Fig. 5" if si else ""),
                   fontsize=10)
    fig.tight_layout()
    return [(fig, "settling.png")]


__all__ = ["is_3d", "units", "ten_cate_fluid", "settling_series", "settling_columns", "settling_table",
           "settling_figures"]
