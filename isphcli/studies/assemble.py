"""``study.nc``: the run files of a sweep's cases, their body series stacked along a ``case`` dimension.

Rebuilt from whatever run files exist under ``DIR/runs/*/run.nc``, so a partial study (some cases not
run yet, failed or interrupted) is still reportable. Layout::

    case          (case)              case ids, in the study's order
    time          (time)              the union of all cases' sample times
    body          (body)              body names (the union over cases)
    body_x, body_y, body_u, body_v, body_omega, body_theta,
    body_fx, body_fy, body_torque                            (case, time, body)
    dt, pressure_iterations, pressure_residual, ...          (case, time)  where every case has them
    <param>       (case)              one coordinate per varied parameter: the last part of its dotted key
                                      (`scheme`, `viscosity_ratio`, `resolution`, `cfl`, ...), the whole key
                                      with dots as `__` where two keys share a last part
    status, steps, wall_time_s, particles, config_hash, config   (case)
    attributes: study, sample_time, reference, varied_keys (dotted, comma-separated), missing_cases,
                sample (a sampled study's `sample:` section as JSON), ...

Cases sampled at different times are aligned on the union of their times, NaN where a case has no
sample. Times closer than 1e-9 (relative) are taken as one (the loop accumulates sample times).
"""

from __future__ import annotations

import datetime as _dt
import json
import os
from pathlib import Path

import numpy as np
import yaml

from .. import __version__
from ..config.overrides import dotted_value
from ..config.study import short_names
from ..output.atomic import atomic_path
from ..output.runfile import RunFileError, read_run_file
from ..output.series import BODY_SERIES, TIME_SERIES
from .layout import STUDY_FILE, read_summary
TIME_TOLERANCE = 1e-9


def parameter_names(keys: list[str]) -> dict[str, str]:
    """Coordinate name of each varied key: its last part, or the whole key (dots as ``__``) on a clash."""
    return short_names(keys, dot="__")


def union_times(series: list[np.ndarray]) -> np.ndarray:
    """Sorted union of sample times, times within TIME_TOLERANCE (relative) merged into the first."""
    if not series:
        return np.zeros(0)
    allt = np.sort(np.concatenate([np.asarray(s, float) for s in series]))
    if allt.size == 0:
        return allt
    keep = [allt[0]]
    for t in allt[1:]:
        if t - keep[-1] > TIME_TOLERANCE * max(1.0, abs(t)):
            keep.append(t)
    return np.asarray(keep)


def time_index(union: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Index into ``union`` of each of ``times`` (nearest; all are members within the tolerance)."""
    idx = np.clip(np.searchsorted(union, times), 0, max(0, union.size - 1))
    left = np.clip(idx - 1, 0, None)
    choose_left = np.abs(union[left] - times) < np.abs(union[idx] - times)
    return np.where(choose_left, left, idx)


def _varied_parameter_values(configs: list[dict], keys: list[str]) -> dict[str, list]:
    return {k: [dotted_value(c, k) for c in configs] for k in keys}


def differing_keys(configs: list[dict]) -> list[str]:
    """Dotted keys whose values differ among configs (output and title left out): the varied parameters
    of a set of run files given without their study."""

    def flat(node, prefix=""):
        if isinstance(node, dict):
            for k, v in node.items():
                yield from flat(v, f"{prefix}{k}.")
        elif isinstance(node, list) and node and all(isinstance(v, dict) for v in node):
            for i, v in enumerate(node):
                yield from flat(v, f"{prefix}{i}.")
        else:
            yield prefix[:-1], node

    flats = [dict(flat(c)) for c in configs]
    keys = list(dict.fromkeys(k for f in flats for k in f))
    out = []
    for k in keys:
        if k.startswith("output.") or k == "title":
            continue
        vals = [json.dumps(f.get(k), sort_keys=True) for f in flats]
        if len(set(vals)) > 1:
            out.append(k)
    return out


def _coordinate(values: list):
    if all(isinstance(v, bool) for v in values if v is not None):
        return np.asarray([int(v) if v is not None else -1 for v in values], dtype=np.int32)
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values if v is not None):
        return np.asarray([float(v) if v is not None else np.nan for v in values], dtype=np.float64)
    return np.asarray([json.dumps(v) if isinstance(v, (list, dict)) else str(v) for v in values], dtype=object)


def build_study_dataset(runs: list[tuple[str, "object"]], *, varied_keys: list[str] | None = None,
                        attrs: dict | None = None):
    """Stack opened run files ``[(case_id, dataset), ...]`` into the study dataset (nothing written)."""
    import xarray as xr

    configs = [yaml.safe_load(ds.attrs["config"]) or {} for _, ds in runs]
    if varied_keys is None:
        varied_keys = differing_keys(configs)
    names = parameter_names(varied_keys)
    times = union_times([ds["time"].values for _, ds in runs])
    bodies = list(dict.fromkeys(str(b) for _, ds in runs for b in ds["body"].values))
    n_case, n_time, n_body = len(runs), times.size, len(bodies)

    data_vars = {}
    for name in BODY_SERIES:
        if not any(name in ds for _, ds in runs):  # a series of the other dimension (body_z in 2-D)
            continue
        arr = np.full((n_case, n_time, n_body), np.nan)
        for c, (_, ds) in enumerate(runs):
            if name not in ds or ds.sizes.get("time", 0) == 0:
                continue
            ti = time_index(times, ds["time"].values)
            for b, body in enumerate(str(v) for v in ds["body"].values):
                arr[c, ti, bodies.index(body)] = ds[name].values[:, b]
        units = runs[0][1][name].attrs.get("units", "") if name in runs[0][1] else ""
        data_vars[name] = (("case", "time", "body"), arr, {"units": units})
    for name in TIME_SERIES:
        if not all(name in ds for _, ds in runs):
            continue
        arr = np.full((n_case, n_time), np.nan)
        for c, (_, ds) in enumerate(runs):
            if ds.sizes.get("time", 0):
                arr[c, time_index(times, ds["time"].values)] = ds[name].values.astype(float)
        data_vars[name] = (("case", "time"), arr)

    per_case = {
        "status": [str(ds.attrs.get("status", "")) for _, ds in runs],
        "config_hash": [str(ds.attrs.get("config_hash", "")) for _, ds in runs],
        "config": [str(ds.attrs.get("config", "")) for _, ds in runs],
    }
    for key, values in per_case.items():
        data_vars[key] = (("case",), np.asarray(values, dtype=object))
    for key, dtype in (("steps", np.int64), ("particles", np.int64), ("wall_time_s", np.float64)):
        data_vars[key] = (("case",), np.asarray([ds.attrs.get(key, -1) for _, ds in runs], dtype=dtype))

    coords = {
        "case": ("case", np.asarray([cid for cid, _ in runs], dtype=object)),
        "time": ("time", times, {"units": "L/U", "long_name": "union of the cases' sample times"}),
        "body": ("body", np.asarray(bodies, dtype=object)),
    }
    for key, values in _varied_parameter_values(configs, varied_keys).items():
        coords[names[key]] = ("case", _coordinate(values), {"config_key": key})
    out_attrs = {
        "isph_version": __version__,
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "varied_keys": ",".join(varied_keys),
        "time_alignment": "union of the cases' sample times, NaN where a case has no sample",
    }
    out_attrs.update({k: v for k, v in (attrs or {}).items() if v is not None})
    return xr.Dataset(data_vars=data_vars, coords=coords, attrs=out_attrs)


def write_dataset_atomic(ds, path: Path) -> Path:
    path = Path(path)
    encoding = {name: {"zlib": True, "complevel": 4} for name, v in ds.data_vars.items()
                if v.dtype.kind == "f" and v.size}
    with atomic_path(path, suffix=".nc.tmp") as tmp:
        ds.to_netcdf(tmp, mode="w", format="NETCDF4", engine="netcdf4", encoding=encoding)
    return path


def sample_metadata(study) -> dict | None:
    """A sampled study's ``sample:`` section, every default filled in, as plain data; None for a grid."""
    sample = study.config.sample
    return sample.model_dump(mode="json") if sample is not None else None


def assemble_study(out_dir: str | os.PathLike, *, study=None, warn=None) -> Path | None:
    """Write ``out_dir/study.nc`` from the run files under ``out_dir/runs``; None when there are none.

    The case order, the varied keys, ``sample_time`` and ``reference`` come from ``study`` when given,
    else from ``out_dir/sweep.json``; unreadable run files are skipped (``warn`` is told which).
    """
    out_dir = Path(out_dir)
    summary = read_summary(out_dir)
    if study is not None:
        order = [c.case_id for c in study.cases]
        varied = study.varied_keys
        attrs = {"study": study.name, "study_file": str(study.path), "sample_time": study.config.sample_time,
                 "reference": study.config.reference}
        sample = sample_metadata(study)
    else:
        order = summary.get("case_order") or []
        varied = summary.get("varied_keys")
        attrs = {"study": summary.get("study", out_dir.name), "sample_time": summary.get("sample_time"),
                 "reference": summary.get("reference")}
        sample = summary.get("sample")
    if sample:
        attrs["sample"] = json.dumps(sample)
    found = sorted(p.parent.name for p in (out_dir / "runs").glob("*/run.nc"))
    ids = [cid for cid in order if cid in found] + [cid for cid in found if cid not in order]
    runs, opened = [], []
    for cid in ids:
        path = out_dir / "runs" / cid / "run.nc"
        try:
            ds = read_run_file(path)
        except RunFileError as exc:
            if warn:
                warn(str(exc))
            continue
        opened.append(ds)
        runs.append((cid, ds))
    missing = [cid for cid in order if cid not in {c for c, _ in runs}]
    attrs["missing_cases"] = ",".join(missing)
    try:
        if not runs:
            return None
        ds = build_study_dataset(runs, varied_keys=varied, attrs=attrs)
        ds.load()
    finally:
        for d in opened:
            d.close()
    return write_dataset_atomic(ds, out_dir / STUDY_FILE)


__all__ = ["assemble_study", "build_study_dataset", "union_times", "parameter_names", "dotted_value",
           "differing_keys", "STUDY_FILE"]
