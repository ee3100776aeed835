"""``isph report``: tables (CSV) and figures (PNG) from run files and study files; never runs anything.

Inputs: run files (``run.nc``), study files (``study.nc``) and sweep directories (their ``runs/*/run.nc``
with the study's metadata from ``sweep.json``; their ``study.nc`` when there are no run files). A file that
cannot be read is named on standard error and skipped.

The table has one row per case and body, with the varied parameters, the status and x_c, y_c, u_c, v_c,
ω (``omega``), θ (``theta``) at the sample time (linear interpolation in time; empty when the case did not reach
it). A body's motion (``bodies[].motion`` of the run's resolved config) decides which apply: a ``free`` body has
them all; a ``rotating`` one (its centre held) only ω and θ, and f_x, f_y, the force that holds it; a ``fixed`` one
none of the motion's, and f_x, f_y and the torque. Columns that apply to no row are left out. Each quantity named
with ``--quantity`` (``QUANTITIES``) adds its column. Then:

* Table-1 studies (``reference: table1``): the paper's y_c and v_c for the case's scheme and viscosity
  ratio, and the relative differences (value − paper)/|paper| — comparison (a); and comparison (b): the
  time ``t_pass`` at which the disc passes the paper's y_c (first downward crossing, linear
  interpolation; empty if never), v_c at that moment and its relative difference to the paper's v_c.
* Resolution and CFL studies (``numerics.resolution`` or ``numerics.cfl`` varied): for each quantity named
  with ``--quantity`` (default y_c and v_c, and ω and θ for a body that only rotates) ``change_<q>`` (the value
  minus that of the next finer level) and, on the finest row of each group of
  otherwise equal cases, the observed order of convergence ``order_<q>`` from the three
  finest levels by Richardson's relation (f₁ − f₂)/(f₂ − f₃) = (h₁ᵖ − h₂ᵖ)/(h₂ᵖ − h₃ᵖ), solved for p, with
  h = 1/resolution or h = cfl (for a constant ratio r = h₁/h₂ = h₂/h₃: p = ln((f₁ − f₂)/(f₂ − f₃))/ln r);
  empty when the three values do not converge monotonically.
* Sampled studies (``sample:``): a ``sample`` column (the case's index in the design), and beside the
  table the statistics of each quantity and its sensitivity to each sampled key, with two figures
  (``uq.py``).

Figures: each quantity against time for the bodies it applies to, the bodies' paths inside the domain's walls
(equal aspect, each body's outline at its last sample), forces and diagnostics, and for a grid study each
quantity at the sample time against each varied numeric parameter (``against_<parameter>.png``, one line per
value of the other varied keys, the published values beside them where the study has a reference).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from ..config.identity import with_current_defaults
from ..config.models import Sample
from ..config.sampling import sample_index
from ..config.overrides import dotted_value
from ..output.atomic import write_bytes_atomic
from ..output.runfile import RunFileError, read_run_file
from .assemble import differing_keys, parameter_names
from .layout import read_summary
from ..output.series import BODY_SERIES, TIME_SERIES
from .comparisons import COLUMNS as BENCHMARK_COLUMNS
from .comparisons import FIGURES as BENCHMARK_FIGURES
from .comparisons.sdd import table1_columns, table1_reference
from .comparisons.settling3d import is_3d, settling_columns, settling_figures, settling_table, ten_cate_fluid
from . import uq
from .figures import body_lines, finish

CONVERGENCE_KEYS = {"numerics.resolution": "resolution", "numerics.cfl": "cfl"}
MOTION_THRESHOLD = 1e-6

# the per-body quantities of the table by their short names: column -> series
QUANTITIES = {"x_c": "body_x", "y_c": "body_y", "u_c": "body_u", "v_c": "body_v", "omega": "body_omega",
              "theta": "body_theta", "f_x": "body_fx", "f_y": "body_fy", "torque": "body_torque"}
ALIASES = {"ω": "omega", "θ": "theta", "fx": "f_x", "fy": "f_y"}
TRANSLATION = ("x_c", "y_c", "u_c", "v_c")
ROTATION = ("omega", "theta")
TABLE_QUANTITIES = TRANSLATION + ROTATION  # the table's columns for every body their motion allows
HELD_QUANTITIES = {"rotating": ("f_x", "f_y"), "fixed": ("f_x", "f_y", "torque")}  # what holds a body
DEFAULT_ORDERS = {"free": ("y_c", "v_c"), "rotating": ("omega", "theta"), "fixed": ()}


class ReportError(Exception):
    """Nothing left to report, or an output that cannot be written."""


@dataclass
class CaseData:
    case_id: str
    source: str
    status: str
    config: dict
    bodies: list[str]
    time: np.ndarray
    series: dict  # body_x, ... -> (time, body)
    params: dict = field(default_factory=dict)  # dotted key -> value


@dataclass
class ReportInput:
    cases: list[CaseData]
    varied_keys: list[str]
    sample_time: float | None
    reference: str | None
    sample: Sample | None = None  # a sampled study's design
    quantities: list[str] = field(default_factory=list)  # columns named with --quantity (``quantity_columns``)


def quantity_columns(names: list[str]) -> list[str]:
    """The table columns of the quantities named with ``--quantity``: a short name (x_c, y_c, u_c, v_c, omega,
    theta, f_x, f_y, torque; ω, θ, fx, fy) or the name of any recorded series (``output/series.py``: body_omega,
    body_gap, kinetic_energy, max_divergence, ...), whose column is its short name where it has one.
    ``ReportError`` naming the allowed names for any other."""
    by_series = {series: col for col, series in QUANTITIES.items()}
    out = []
    for name in names:
        key = ALIASES.get(name, name)
        if key in QUANTITIES:
            col = key
        elif key in BODY_SERIES + TIME_SERIES:
            col = by_series.get(key, key)
        else:
            raise ReportError(f"--quantity: {name!r} is not a quantity isph records; allowed: "
                              f"{', '.join(QUANTITIES)} (short names), or a series name: "
                              f"{', '.join(BODY_SERIES + TIME_SERIES)}")
        if col not in out:
            out.append(col)
    return out


def check_recorded(data) -> None:
    """``ReportError`` for a quantity named with ``--quantity`` that no input case recorded, naming the inputs."""
    for col in data.quantities:
        if not any(c.series.get(series_of(col)) is not None for c in data.cases):
            sources = ", ".join(dict.fromkeys(c.source for c in data.cases))
            raise ReportError(f"--quantity {col}: no input records {series_of(col)} ({sources}); the series a run "
                              f"records are listed in docs/outputs.md, Run file")


def series_of(column: str) -> str:
    """The recorded series behind a table column (``y_c`` -> ``body_y``; a series name is its own)."""
    return QUANTITIES.get(column, column)


def body_motion(case, body: str) -> str:
    """``free``, ``rotating`` or ``fixed``: the motion of ``body`` in the case's resolved config."""
    for b in case.config.get("bodies") or []:
        if isinstance(b, dict) and b.get("name") == body:
            return str(b.get("motion") or "free")
    return "free"


def applies(column: str, motion: str) -> bool:
    """Whether a body of this motion has the quantity: translation only when free, rotation unless fixed."""
    if column in TRANSLATION:
        return motion == "free"
    if column in ROTATION:
        return motion != "fixed"
    return True


# --------------------------------------------------------------------------------------------- reading


def _case_from_run(path: Path, ds, case_id: str) -> CaseData:
    series = {name: np.asarray(ds[name].values, float) for name in
              BODY_SERIES + TIME_SERIES if name in ds}
    return CaseData(case_id, str(path), str(ds.attrs.get("status", "")), yaml.safe_load(ds.attrs["config"]) or {},
                    [str(b) for b in ds["body"].values], np.asarray(ds["time"].values, float), series)


def _cases_from_study(path: Path, ds) -> list[CaseData]:
    out = []
    for c, cid in enumerate(str(v) for v in ds["case"].values):
        y = np.asarray(ds["body_y"].values[c], float)
        present = ~np.all(np.isnan(y), axis=1) if y.size else np.zeros(0, bool)
        series = {name: np.asarray(ds[name].values[c], float)[present] for name in
                  BODY_SERIES + TIME_SERIES if name in ds}
        config = yaml.safe_load(str(ds["config"].values[c])) if "config" in ds else {}
        out.append(CaseData(cid, f"{path} (case {cid})", str(ds["status"].values[c]) if "status" in ds else "",
                            config or {}, [str(b) for b in ds["body"].values],
                            np.asarray(ds["time"].values, float)[present], series))
    return out


def _read_path(path: Path, warn) -> tuple[list[CaseData], dict]:
    """Cases in one input path, and the study's metadata where the path is a study file."""
    import xarray as xr

    if path.is_dir():
        # a sweep directory: its run files (always current; study.nc may predate a killed sweep's last
        # cases), in the study's order, with the study's metadata from sweep.json
        summary = read_summary(path)
        runs = sorted(path.glob("runs/*/run.nc")) or sorted(path.glob("*/run.nc"))
        if not runs:
            if (path / "study.nc").exists():
                return _read_path(path / "study.nc", warn)
            warn(f"{path}: no run files and no study.nc in this directory")
            return [], {}
        order = {cid: i for i, cid in enumerate(summary.get("case_order") or [])}
        runs.sort(key=lambda r: (order.get(r.parent.name, len(order)), r.parent.name))
        cases = []
        for run in runs:
            cases += _read_path(run, warn)[0]
        meta = {k: summary.get(k) for k in ("sample_time", "reference", "varied_keys", "sample")
                if summary.get(k) is not None}
        return cases, meta
    if not path.exists():
        warn(f"{path}: no such file")
        return [], {}
    try:
        probe = xr.open_dataset(path, engine="netcdf4")
    except Exception as exc:
        warn(f"{path}: not a readable NetCDF-4 file (corrupt or truncated?): {exc}")
        return [], {}
    try:
        if "case" in probe.dims:
            needed = [v for v in ("body_y", "body_v", "time", "body") if v not in probe.variables]
            if needed:
                warn(f"{path}: not an isph study file (missing {', '.join(needed)})")
                return [], {}
            try:
                probe.load()
                cases = _cases_from_study(path, probe)
            except Exception as exc:
                warn(f"{path}: cannot be read (corrupt or truncated?): {exc}")
                return [], {}
            meta = {"sample_time": probe.attrs.get("sample_time"), "reference": probe.attrs.get("reference") or None,
                    "varied_keys": [k for k in str(probe.attrs.get("varied_keys", "")).split(",") if k]}
            if probe.attrs.get("sample"):
                meta["sample"] = json.loads(str(probe.attrs["sample"]))
            return cases, meta
    finally:
        probe.close()
    try:
        ds = read_run_file(path)
    except RunFileError as exc:
        warn(str(exc))
        return [], {}
    try:
        ds.load()
        case_id = path.parent.name if path.name == "run.nc" else path.stem
        return [_case_from_run(path, ds, case_id)], {}
    except Exception as exc:
        warn(f"{path}: cannot be read (corrupt or truncated?): {exc}")
        return [], {}
    finally:
        ds.close()


def read_inputs(paths: list[str | os.PathLike], warn, *, sample_time: float | None = None,
                reference: str | None = None) -> ReportInput:
    cases: list[CaseData] = []
    meta: dict = {}
    for p in paths:
        c, m = _read_path(Path(p), warn)
        cases += c
        for k, v in m.items():
            meta.setdefault(k, v)
    if not cases:
        raise ReportError("nothing to report: no readable run or study file among the inputs")
    seen: dict[str, int] = {}
    for c in cases:  # the same case id from two inputs: keep both, told apart
        n = seen.get(c.case_id, 0)
        seen[c.case_id] = n + 1
        if n:
            c.case_id = f"{c.case_id}#{n + 1}"
    for c in cases:
        c.config = with_current_defaults(c.config)
    varied = meta.get("varied_keys") or differing_keys([c.config for c in cases])
    for c in cases:
        c.params = {k: dotted_value(c.config, k) for k in varied}
    st = sample_time if sample_time is not None else meta.get("sample_time")
    ref = reference if reference is not None else meta.get("reference")
    if ref is None and any(ten_cate_fluid(c.config) for c in cases):
        # the one benchmark of the 3-D case: a ten Cate run is compared without being asked (docs/cases.md)
        ref = "ten_cate"
    sample = None
    if meta.get("sample"):
        try:
            sample = Sample.model_validate(meta["sample"])
        except ValueError as exc:
            warn(f"the study's sample section (no statistics or indices): {exc}")
    return ReportInput(cases, varied, float(st) if st is not None else None, ref, sample)


# -------------------------------------------------------------------------------------------- numbers


def value_at(t: np.ndarray, f: np.ndarray, when: float) -> float:
    """f at time ``when`` by linear interpolation; NaN outside the sampled interval."""
    ok = np.isfinite(f)
    t, f = t[ok], f[ok]
    if t.size == 0 or when < t[0] - 1e-12 or when > t[-1] + 1e-12:
        return math.nan
    return float(np.interp(when, t, f))


def crossing_time(t: np.ndarray, y: np.ndarray, level: float) -> float:
    """First time y(t) falls to ``level`` (linear interpolation between samples); NaN if it never does."""
    ok = np.isfinite(y)
    t, y = t[ok], y[ok]
    if t.size == 0:
        return math.nan
    d = y - level
    if d[0] <= 0:
        return float(t[0]) if d[0] == 0 else math.nan
    below = np.nonzero(d <= 0)[0]
    if below.size == 0:
        return math.nan
    k = int(below[0])
    return float(t[k - 1] + (t[k] - t[k - 1]) * d[k - 1] / (d[k - 1] - d[k]))


def relative_difference(value: float, reference: float) -> float:
    return (value - reference) / abs(reference) if reference else math.nan


def observed_order(h: list[float], f: list[float]) -> float:
    """Order p from three levels h₁ > h₂ > h₃ (h₃ finest) by Richardson's relation; NaN if not monotone."""
    from scipy.optimize import brentq

    (h1, h2, h3), (f1, f2, f3) = h, f
    if not all(map(math.isfinite, (f1, f2, f3))) or f2 == f3:
        return math.nan
    ratio = (f1 - f2) / (f2 - f3)
    if not ratio > 0:
        return math.nan
    g = lambda p: (h1 ** p - h2 ** p) / (h2 ** p - h3 ** p) - ratio  # noqa: E731
    if abs(h1 / h2 - h2 / h3) < 1e-12 * (h1 / h2):
        return math.log(ratio) / math.log(h1 / h2)
    try:
        return float(brentq(g, 1e-3, 20.0))
    except ValueError:
        return math.nan


# ---------------------------------------------------------------------------------------------- table


def build_table(data: ReportInput) -> tuple[list[str], list[dict]]:
    names = parameter_names(data.varied_keys)
    table1 = data.reference == "table1"
    rows = []
    for c in data.cases:
        # without a study's or the command line's sample time, each case is read at its last sample
        t_s = data.sample_time if data.sample_time is not None else (float(c.time[-1]) if c.time.size else None)
        for b, body in enumerate(c.bodies):
            row = {"case": c.case_id}
            if data.sample is not None:
                row["sample"] = sample_index(c.case_id)
            for key in data.varied_keys:
                row[names[key]] = c.params.get(key)
            motion = body_motion(c, body)
            row.update(status=c.status, body=body, motion=motion,
                       t_last=float(c.time[-1]) if c.time.size else math.nan,
                       sample_time=t_s if t_s is not None else math.nan)
            for col in dict.fromkeys(TABLE_QUANTITIES + HELD_QUANTITIES.get(motion, ()) + tuple(data.quantities)):
                if not applies(col, motion):
                    row[col] = None  # not a quantity of this body: the column is left out where no body has it
                    continue
                s = c.series.get(series_of(col))
                if s is None or t_s is None:
                    row[col] = math.nan
                else:
                    row[col] = value_at(c.time, s[:, b] if s.ndim == 2 else s, t_s)
            if table1:
                row.update(table1_columns(c, b, row, crossing_time, value_at, relative_difference))
            extra = BENCHMARK_COLUMNS.get(data.reference)
            if extra is not None and c.time.size:
                row.update(extra(c, b, t_s))
            if is_3d(c.config):
                row.update(settling_columns(c, b, t_s))
            rows.append(row)
    _convergence_columns(data, rows, names)
    columns = list(dict.fromkeys(k for r in rows for k in r))
    # a quantity no body has (a held body's trajectory), and the motion when every body is free
    columns = [k for k in columns if any(r.get(k) is not None for r in rows)
               and not (k == "motion" and all(r.get(k) == "free" for r in rows))]
    return columns, rows


def _convergence_columns(data: ReportInput, rows: list[dict], names: dict) -> None:
    for key, label in CONVERGENCE_KEYS.items():
        if key not in data.varied_keys:
            continue
        col = names[key]
        others = [names[k] for k in data.varied_keys if k != key]
        groups: dict[tuple, list[dict]] = {}
        for r in rows:
            if r.get(col) is None:
                continue
            groups.setdefault(tuple(str(r.get(o)) for o in others) + (r["body"],), []).append(r)
        for group in groups.values():
            # coarse to fine: h = 1/resolution or h = cfl, decreasing
            spacing = (lambda r: 1.0 / float(r[col])) if label == "resolution" else (lambda r: float(r[col]))
            group.sort(key=spacing, reverse=True)
            motion = group[0].get("motion", "free")
            # a 3-D body's height and vertical velocity are z_c and w_c (settling_columns)
            wanted = data.quantities or (("z_c", "w_c") if "z_c" in group[0] else DEFAULT_ORDERS.get(motion, ()))
            for q in (q for q in wanted if applies(q, motion)):
                for i, r in enumerate(group):
                    nxt = group[i + 1][q] if i + 1 < len(group) else math.nan
                    r[f"change_{q}"] = r[q] - nxt if i + 1 < len(group) else math.nan
                    r.setdefault(f"order_{q}", math.nan)
                if len(group) >= 3:
                    last = group[-3:]
                    group[-1][f"order_{q}"] = observed_order([spacing(r) for r in last], [r[q] for r in last])


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "" if not math.isfinite(value) else f"{value:.6g}"
    return str(value)


def table_csv(columns: list[str], rows: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow([_cell(r.get(c)) for c in columns])
    return buf.getvalue()


def write_csv(path: Path, columns, rows) -> Path:
    write_bytes_atomic(path, table_csv(columns, rows).encode("utf-8"))
    return path


# -------------------------------------------------------------------------------------------- figures

_FIGURES = (("y_c", "body_y", "centre height y_c (L)"), ("v_c", "body_v", "vertical velocity v_c (U)"),
            ("x_c", "body_x", "horizontal position x_c (L)"), ("omega", "body_omega", "angular velocity ω (U/L)"),
            ("theta", "body_theta", "orientation θ (rad)"))
_TABLE1_LABELS = {"y_c": "disc centre height y_c / D", "v_c": "vertical velocity v_c / √(gD)",
                  "x_c": "horizontal position x_c / D", "omega": "angular velocity ω / √(g/D)",
                  "theta": "orientation θ (rad)"}
_AXIS_LABELS = {label: text for label, _, text in _FIGURES} | {
    "u_c": "horizontal velocity u_c (U)", "f_x": "x-force f_x (ρ_f U² L)", "f_y": "y-force f_y (ρ_f U² L)",
    "torque": "torque (ρ_f U² L²)"}
# the panels of the generic series figures: file -> ((series, axis label), ...)
_PANELS = {
    "forces.png": (("body_fx", "x-force (ρ_f U² L)"), ("body_fy", "y-force (ρ_f U² L)"),
                   ("body_torque", "torque (ρ_f U² L²)")),
    "diagnostics.png": (("dt", "time step Δt (L/U)"), ("pressure_iterations", "pressure iterations"),
                        ("pressure_residual", "pressure residual"), ("viscous_iterations", "viscous iterations"),
                        ("max_divergence", "max |∇·u| (U/L)")),
}
_LOG_PANELS = ("pressure_residual", "max_divergence")


def _moves(data: ReportInput, name: str) -> bool:
    for c in data.cases:
        s = c.series.get(name)
        if s is None or s.size == 0:
            continue
        ref = s[0] if name == "body_x" else np.zeros_like(s[0])
        if np.nanmax(np.abs(s - ref)) > MOTION_THRESHOLD:
            return True
    return False


def _domain(config: dict) -> tuple[float, float, bool, bool] | None:
    d = config.get("domain") or {}
    try:
        return float(d["width"]), float(d["height"]), bool(d.get("periodic_x")), bool(d.get("periodic_y"))
    except (KeyError, TypeError, ValueError):
        return None


def _outline(body: dict, x: float, y: float, theta: float):
    """The body's outline at (x, y), turned by θ from its initial angle, as a matplotlib patch."""
    from matplotlib.patches import Ellipse

    d = float(body.get("diameter", 1.0))
    r = float(body.get("aspect_ratio", 1.0))
    angle = float(body.get("angle", 0.0)) + math.degrees(theta if math.isfinite(theta) else 0.0)
    return Ellipse((x, y), d, d / r, angle=angle, fill=False, lw=0.8)


def _path_figure(data: ReportInput, plt):
    """The paths of the bodies that translate (motion free), inside the domain's walls (the fluid region
    [0, width] × [0, height]; a periodic axis has none), at equal scale, with each body's outline at its last
    sample; None when no body translates."""
    lines = [(c, b, tag, colour, style) for c, b, tag, colour, style in body_lines(data.cases, plt, with_status=False)
             if body_motion(c, c.bodies[b]) == "free" and c.series.get("body_x") is not None
             and c.series.get("body_y") is not None]
    if not lines:
        return None
    drawn = list({id(c): c for c, *_ in lines}.values())
    domains = list(dict.fromkeys(d for d in (_domain(c.config) for c in drawn) if d is not None))
    xs = [c.series["body_x"][:, b] for c, b, *_ in lines]
    ys = [c.series["body_y"][:, b] for c, b, *_ in lines]
    lo_x, hi_x = float(np.nanmin([np.nanmin(v) for v in xs])), float(np.nanmax([np.nanmax(v) for v in xs]))
    lo_y, hi_y = float(np.nanmin([np.nanmin(v) for v in ys])), float(np.nanmax([np.nanmax(v) for v in ys]))
    for w, h, _, _ in domains:
        lo_x, hi_x, lo_y, hi_y = min(lo_x, 0.0), max(hi_x, w), min(lo_y, 0.0), max(hi_y, h)
    span_x, span_y = max(hi_x - lo_x, 1e-9), max(hi_y - lo_y, 1e-9)
    height = 7.0
    width = min(14.0, max(4.0, height * span_x / span_y + 1.5))
    fig, ax = plt.subplots(figsize=(width, height), dpi=120)
    walls = False
    for w, h, px, py in domains:
        if not px:
            for x in (0.0, w):
                ax.plot([x, x], [0.0, h], color="0.25", lw=2.0, label=None if walls else "walls")
                walls = True
        if not py:
            for y in (0.0, h):
                ax.plot([0.0, w], [y, y], color="0.25", lw=2.0, label=None if walls else "walls")
                walls = True
    bodies = {}
    for c, b, tag, colour, style in lines:
        x, y = c.series["body_x"][:, b], c.series["body_y"][:, b]
        ax.plot(x, y, color=colour, ls=style, lw=1.2, label=tag)
        ax.plot(x[0], y[0], "o", color=colour, ms=3)
        bodies = {str(v.get("name")): v for v in c.config.get("bodies") or [] if isinstance(v, dict)}
        spec = bodies.get(c.bodies[b])
        ok = np.nonzero(np.isfinite(x) & np.isfinite(y))[0]
        if spec is not None and ok.size:
            k = int(ok[-1])
            theta = c.series.get("body_theta")
            patch = _outline(spec, float(x[k]), float(y[k]), float(theta[k, b]) if theta is not None else 0.0)
            patch.set_edgecolor(colour)
            ax.add_patch(patch)
    pad = 0.02 * max(span_x, span_y)
    ax.set_xlim(lo_x - pad, hi_x + pad)
    ax.set_ylim(lo_y - pad, hi_y + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x (L)")
    ax.set_ylabel("y (L)")
    finish(fig, ax, "body paths (dots: start; outlines: the last sample)")
    return fig


def _parameter_figures(data: ReportInput, rows: list[dict], plt) -> list:
    """For a grid study, each quantity at the sample time against each varied numeric parameter: one figure
    per parameter, a panel per quantity, one line per value of the other varied keys (and per body), the
    published value beside each point where the row has one (``paper_<q>``, Table 1)."""
    if data.sample is not None or len(data.cases) < 2:
        return []
    names = parameter_names(data.varied_keys)
    quantities = data.quantities or [q for q in ("y_c", "v_c", "omega", "theta")
                                     if any(applies(q, r.get("motion", "free")) and
                                            (q in ("y_c", "v_c") or r.get("motion") == "rotating") for r in rows)]
    figures = []
    for key in data.varied_keys:
        col = names[key]
        values = [r.get(col) for r in rows]
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values) \
                or len(set(values)) < 2:
            continue
        panels = [q for q in quantities if any(isinstance(r.get(q), float) and math.isfinite(r[q]) for r in rows)]
        if not panels:
            continue
        others = [names[k] for k in data.varied_keys if k != key]
        groups: dict[tuple, list[dict]] = {}
        for r in rows:
            groups.setdefault(tuple(str(r.get(o)) for o in others) + (r["body"],), []).append(r)
        many_bodies = len({r["body"] for r in rows}) > 1
        fig, axes = plt.subplots(len(panels), 1, figsize=(7, 2.6 * len(panels) + 0.8), dpi=120, sharex=True,
                                 squeeze=False)
        at = f"t = {data.sample_time:g}" if data.sample_time is not None else "the last sample"
        cmap = plt.get_cmap("tab10")
        positive = all(float(v) > 0 for v in values)
        log = positive and max(values) / min(values) >= 10.0
        for ax, q in zip(axes[:, 0], panels):
            marked = False
            for i, (group, members) in enumerate(groups.items()):
                members = sorted(members, key=lambda r: float(r[col]))
                x = [float(r[col]) for r in members]
                y = [r[q] if isinstance(r.get(q), float) else math.nan for r in members]
                if not any(math.isfinite(v) for v in y):
                    continue
                label = ", ".join(f"{o} = {g}" for o, g in zip(others, group[:-1])) or "isph"
                if many_bodies:
                    label += f" {group[-1]}"
                colour = cmap(i % 10)
                ax.plot(x, y, "o-", color=colour, ms=4, lw=1.2, label=label)
                paper = [r.get(f"paper_{q}") for r in members]
                if any(isinstance(v, float) and math.isfinite(v) for v in paper):
                    ax.plot(x, [v if isinstance(v, float) else math.nan for v in paper], "s", mfc="none", mec=colour,
                            ms=7, mew=1.5, ls="none", label=None if marked else "published")
                    marked = True
            if log:
                ax.set_xscale("log")
            ax.set_ylabel(f"{(_TABLE1_LABELS if data.reference == 'table1' else _AXIS_LABELS).get(q, q)} at {at}",
                          fontsize=8)
            ax.grid(True, alpha=0.3, which="both")
            ax.legend(fontsize=6)
        axes[-1, 0].set_xlabel(f"{col} ({key})")
        axes[0, 0].set_title(f"at {at}, against {col}" + (" (squares: the paper's Table 1)"
                                                         if data.reference == "table1" else ""), fontsize=10)
        fig.tight_layout()
        figures.append((fig, f"against_{col}.png"))
    return figures


def _series_figures(data: ReportInput, plt, flat: ReportInput | None = None) -> list:
    """The x–y path of every body (of ``flat``'s cases, the 2-D ones), its force and torque, and the solver's
    diagnostics against time."""
    figures = []
    path = _path_figure(flat if flat is not None else data, plt)
    if path is not None:
        figures.append((path, "path.png"))
    cmap = plt.get_cmap("tab10")
    for name, panels in _PANELS.items():
        present = [(s, label) for s, label in panels if any(c.series.get(s) is not None for c in data.cases)]
        if not present:
            continue
        fig, axes = plt.subplots(len(present), 1, figsize=(8, 2.2 * len(present) + 0.6), dpi=120, sharex=True,
                                 squeeze=False)
        for ax, (series, label) in zip(axes[:, 0], present):
            for i, c in enumerate(data.cases):  # a per-sample series: one line per case
                s = c.series.get(series)
                if s is not None and s.size and s.ndim == 1:
                    ax.plot(c.time, s, color=cmap(i % 10), lw=1.0, label=c.case_id)
            for c, b, tag, colour, style in body_lines(data.cases, plt, with_status=False):  # per body
                s = c.series.get(series)
                if s is not None and s.size and s.ndim == 2:
                    ax.plot(c.time, s[:, b], color=colour, ls=style, lw=1.0, label=tag)
            if series in _LOG_PANELS:
                ax.set_yscale("log")
            ax.set_ylabel(label, fontsize=8)
            ax.grid(True, alpha=0.3)
        axes[0, 0].legend(fontsize=6, ncol=2)
        axes[-1, 0].set_xlabel("time (L/U)")
        fig.tight_layout()
        figures.append((fig, name))
    return figures


def write_figures(data: ReportInput, out_dir: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir.mkdir(parents=True, exist_ok=True)
    table1 = data.reference == "table1"
    written = []
    # a 3-D case's y is across the box and its height is z: its trajectory has a figure of its own (settling.png)
    flat = ReportInput([c for c in data.cases if not is_3d(c.config)], data.varied_keys, data.sample_time,
                       data.reference, data.sample, data.quantities)
    for label, name, ylabel in _FIGURES:
        if label in ("x_c", "omega", "theta") and not _moves(flat, name):
            continue
        lines = [line for line in body_lines(flat.cases, plt) if line[0].series.get(name) is not None
                 and applies(label, body_motion(line[0], line[0].bodies[line[1]]))]
        if not lines:
            continue  # no case recorded this quantity for a body it applies to: no empty figure
        fig, ax = plt.subplots(figsize=(8, 5), dpi=120)
        marked = False
        for c, b, tag, colour, style in lines:
            s = c.series.get(name)
            ax.plot(c.time, s[:, b], color=colour, lw=1.4, ls=style, label=tag)
            if b == 0 and table1 and label in ("y_c", "v_c") and data.sample_time is not None:
                ref = table1_reference(c)
                if ref is not None:
                    ax.plot([data.sample_time], [ref.y_c if label == "y_c" else ref.v_c], marker="o", ms=7,
                            mfc="none", mec=colour, mew=1.8, ls="none",
                            label="paper, Table 1" if not marked else None)
                    marked = True
        ax.set_xlabel("time t / √(D/g)" if table1 else "time (L/U)")
        ax.set_ylabel(_TABLE1_LABELS[label] if table1 else ylabel)
        if data.sample_time is not None:
            ax.axvline(data.sample_time, color="0.6", lw=0.8, ls=":")
        finish(fig, ax, f"{ylabel} of every case" + (" (circles: Table 1 at the sample time)" if marked else ""),
               ncol=2 if len(data.cases) > 6 else 1, loc="best")
        buf = io.BytesIO()
        fig.savefig(buf, format="png")
        plt.close(fig)
        path = out_dir / f"{label}.png"
        write_bytes_atomic(path, buf.getvalue())
        written.append(path)
    if data.sample is not None:
        _, rows = build_table(data)
        written += uq.write_figures(rows, data.sample, data.varied_keys, out_dir, sample_time=data.sample_time)
    figures = _series_figures(data, plt, flat)
    _, rows = build_table(data)
    figures += _parameter_figures(data, rows, plt)
    figures += settling_figures(data, rows, plt)
    extra = BENCHMARK_FIGURES.get(data.reference)
    if extra is not None:
        figures += extra(data, rows, plt)
    if figures:
        for fig, name in figures:
            buf = io.BytesIO()
            fig.savefig(buf, format="png")
            plt.close(fig)
            path = out_dir / name
            write_bytes_atomic(path, buf.getvalue())
            written.append(path)
    return written


def uq_tables(data: ReportInput, rows: list[dict]):
    """A sampled study's (statistics columns, rows, index columns, rows); None for any other input."""
    if data.sample is None:
        return None
    return uq.tables(rows, data.sample, data.varied_keys)


def uq_csv_paths(csv_path: Path) -> tuple[Path, Path]:
    """Where the statistics and the indices go beside the table ``csv_path``: ``<stem>_uq.csv`` and
    ``<stem>_sensitivity.csv``."""
    return (csv_path.with_name(f"{csv_path.stem}_uq.csv"), csv_path.with_name(f"{csv_path.stem}_sensitivity.csv"))


def text_table(columns: list[str], rows: list[dict], width: int | None = None,
               keys: tuple | list = ("case", "body")) -> str:
    """A readable fixed-width rendering of every column for the terminal: columns that do not fit beside each
    other go into further blocks below, each block repeating the ``keys`` columns (case and body)."""
    if width is None:
        width = shutil.get_terminal_size((120, 24)).columns
    shown = [c for c in columns if c not in ("sample_time", "t_last")]
    keys = [c for c in keys if c in shown]
    rest = [c for c in shown if c not in keys]

    def col_width(c):
        return max(len(c), *(len(_cell(r.get(c))) for r in rows)) if rows else len(c)

    widths = {c: col_width(c) for c in shown}
    key_width = sum(widths[c] + 2 for c in keys)
    blocks, block, used = [], [], key_width
    for c in rest:
        if block and used + widths[c] + 2 > width:
            blocks.append(block)
            block, used = [], key_width
        block.append(c)
        used += widths[c] + 2
    if block or not blocks:
        blocks.append(block)
    out = []
    for cols in blocks:
        wanted = keys + cols
        lines = ["  ".join(c.ljust(widths[c]) for c in wanted).rstrip()]
        lines += ["  ".join(_cell(r.get(c)).ljust(widths[c]) for c in wanted).rstrip() for r in rows]
        out.append("\n".join(lines))
    return "\n\n".join(out)


def settling_text(data: ReportInput, rows_shown: int = 25) -> str | None:
    """The settling-speed series of the 3-D cases, at most ``rows_shown`` samples of each body spread over the run,
    for the terminal; None without a 3-D case."""
    columns, rows = settling_table(data.cases)
    if not rows:
        return None
    shown = []
    for key in dict.fromkeys((r["case"], r["body"]) for r in rows):
        mine = [r for r in rows if (r["case"], r["body"]) == key]
        picks = sorted(set(np.linspace(0, len(mine) - 1, min(rows_shown, len(mine))).round().astype(int)))
        shown += [mine[k] for k in picks]
    wanted = [c for c in columns if any(isinstance(r.get(c), str) or
                                        (isinstance(r.get(c), float) and math.isfinite(r[c])) for r in shown)]
    return text_table(wanted, shown)


def settling_csv_path(csv_path: Path) -> Path:
    """Where the 3-D cases' settling series go beside the table ``csv_path``: ``<stem>_settling.csv``."""
    return csv_path.with_name(f"{csv_path.stem}_settling.csv")


__all__ = ["settling_text", "settling_csv_path", "settling_table", "read_inputs", "build_table", "write_csv",
           "write_figures", "uq_tables", "uq_csv_paths", "observed_order", "crossing_time", "value_at", "ReportError",
           "table_csv", "text_table", "quantity_columns", "QUANTITIES"]
