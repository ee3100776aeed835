"""The run file: one simulation's body series, solver diagnostics and particle snapshots as NetCDF-4.

The layout is the one docs/outputs.md documents ("Run file"). ``write_run_file`` writes a record that holds its
frames in one go, under a temporary name in the target directory, renamed when complete, so a crash or a
full disk never leaves a half-written file under the final name, and an older file of the same name survives
until the new one is whole. ``output/stream.py`` writes the same layout as the run goes.
"""

from __future__ import annotations

import datetime as _dt
import os
from pathlib import Path

import numpy as np

from .. import __version__
from ..config.identity import config_hash, resolved_yaml
from ..config.models import CaseConfig
from ..record import RunRecord
from .atomic import atomic_path

from .series import PARTICLE_FIELDS, SERIES, particle_fields

# What a reader may rely on (docs/outputs.md, "Run file"); read_run_file checks these. A 3-D run file has
# particle_z and particle_w besides (series.PARTICLE_FIELDS_3D).
REQUIRED_VARIABLES = ("time", "body", *(name for name, s in SERIES.items() if s.required), "frame_time",
                      *PARTICLE_FIELDS, "particle_phase", "particle_body")
REQUIRED_ATTRIBUTES = ("case", "config", "isph_version", "created", "status", "steps", "wall_time_s", "particles")


# variable attributes besides the series table's (shared with the streaming writer, output/stream.py)
TIME_ATTRS = {"units": "L/U", "long_name": "dimensionless time of the sample"}
BODY_ATTRS = {"long_name": "body name"}
FRAME_TIME_ATTRS = {"units": "L/U", "long_name": "time of the particle snapshot"}
PHASE_ATTRS = {"long_name": "phase", "flag_values": np.array([0, 1, 2], dtype=np.int8),
               "flag_meanings": "fluid solid wall"}
PARTICLE_BODY_ATTRS = {"long_name": "index into body, -1 for fluid and wall"}


class RunFileError(Exception):
    """A file that is missing, unreadable, truncated or not an isph run file; the message names it."""


def _series(values: list, n: int, width: int | None, dtype) -> np.ndarray:
    shape = (n,) if width is None else (n, width)
    if n == 0:
        return np.zeros(shape, dtype=dtype)
    return np.asarray(values[:n], dtype=dtype).reshape(shape)


def _attr_value(value):
    """NetCDF attributes hold text, numbers and flat numeric arrays; anything else goes in as text."""
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, (int, float, str, np.integer, np.floating)):
        return value
    if isinstance(value, (list, tuple, np.ndarray)) and all(isinstance(v, (int, float, np.number)) for v in value):
        return np.asarray(value)
    return str(value)


def complete_samples(record: RunRecord) -> int:
    """Samples every required series has: a run stopped in the middle of taking a sample may have some
    series one entry longer than the others."""
    return min(len(record.time), *(len(getattr(record, n)) for n, spec in SERIES.items() if spec.required))


def kept_series(record: RunRecord, n_time: int) -> list[str]:
    """The series the run file holds: the required ones and the extras the solver filled."""
    return [name for name, spec in SERIES.items() if spec.required or len(getattr(record, name)) >= n_time]


def build_dataset(record: RunRecord, config: CaseConfig):
    """The run file's content as an ``xarray.Dataset`` (nothing written)."""
    import xarray as xr

    n_body = len(record.body_names)
    n_particle = record.particles
    n_time = complete_samples(record)
    keep_frames = config.output.particle_frames
    fields = particle_fields(config.dimension)
    n_frame = min(len(record.frame_time), *(len(getattr(record, n)) for n in fields)) if keep_frames else 0

    data_vars = {}
    for name in kept_series(record, n_time):
        spec, values = SERIES[name], getattr(record, name)
        dims = ("time", "body") if spec.per_body else ("time",)
        data_vars[name] = (dims, _series(values, n_time, n_body if spec.per_body else None, spec.dtype),
                           {"units": spec.units, "long_name": spec.long_name})
    for name, (units, long_name) in fields.items():
        data_vars[name] = (("frame", "particle"), _series(getattr(record, name), n_frame, n_particle, np.float64),
                           {"units": units, "long_name": long_name})
    data_vars["particle_phase"] = (("particle",), np.asarray(record.particle_phase, dtype=np.int8),
                                   dict(PHASE_ATTRS))
    data_vars["particle_body"] = (("particle",), np.asarray(record.particle_body, dtype=np.int32),
                                  dict(PARTICLE_BODY_ATTRS))

    coords = {
        "time": ("time", _series(record.time, n_time, None, np.float64), dict(TIME_ATTRS)),
        "body": ("body", np.array(record.body_names, dtype=object), dict(BODY_ATTRS)),
        "frame_time": ("frame", _series(record.frame_time, n_frame, None, np.float64), dict(FRAME_TIME_ATTRS)),
    }
    return xr.Dataset(data_vars=data_vars, coords=coords, attrs=run_attributes(record, config))


def run_attributes(record: RunRecord, config: CaseConfig) -> dict:
    """The run file's global attributes for ``record`` (docs/outputs.md, "Run file")."""
    n_body = len(record.body_names)
    n_particle = record.particles
    wall = float(record.wall_time_s)
    attrs = {
        "case": config.case or "",  # the label, empty when the config gives none
        "title": config.title,
        "config": resolved_yaml(config),
        "config_hash": config_hash(config),
        "isph_version": __version__,
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "status": record.status,
        "steps": int(record.steps),
        "wall_time_s": wall,
        "compile_time_s": float(record.compile_time_s),
        "particles": int(n_particle),
        "bodies": n_body,
    }
    for name, value in config.dimensionless_groups().items():
        attrs[name] = float(value)
    for phase, seconds in (record.phase_times_s or {}).items():
        attrs[f"phase_time_s_{phase}"] = float(seconds)
    # What the solver adds (settings it derived, counters) goes in beside; the values above come from
    # the config and the record and win, a differing solver value is kept under a prefixed name.
    for key, value in record.attrs.items():
        if value is None:
            continue
        value = _attr_value(value)
        if key not in attrs:
            attrs[key] = value
        elif key not in ("config", "case") and str(attrs[key]) != str(value):
            attrs[f"solver_{key}"] = value
    stepping = wall - float(record.compile_time_s)
    if record.steps and stepping > 0:
        attrs.setdefault("particle_steps_per_s", n_particle * record.steps / stepping)
    return attrs


def _encoding(ds, compress: bool) -> dict:
    encoding = {}
    for name, var in ds.variables.items():
        if var.dtype.kind in "fiu" and var.size > 0 and compress:
            encoding[name] = {"zlib": True, "complevel": 4}
        if var.dtype.kind == "i" or name in ("particle_phase", "particle_body"):
            encoding.setdefault(name, {})["_FillValue"] = None
    return encoding


def write_run_file(record: RunRecord, config: CaseConfig, path: str | os.PathLike) -> Path:
    """Write ``record`` as a run file at ``path``, atomically; returns the path.

    Zero samples or zero frames still give a valid file (dimensions of length 0).
    """
    path = Path(path)
    ds = build_dataset(record, config)
    with atomic_path(path, suffix=".nc.tmp") as tmp:
        ds.to_netcdf(tmp, mode="w", format="NETCDF4", engine="netcdf4",
                     encoding=_encoding(ds, config.output.compression))
    return path


def read_run_file(path: str | os.PathLike):
    """Open a run file as an ``xarray.Dataset`` (lazily); ``RunFileError`` naming the file if it is not one."""
    import xarray as xr

    path = Path(path)
    if not path.exists():
        raise RunFileError(f"{path}: no such file")
    if path.is_dir():
        raise RunFileError(f"{path}: is a directory, not a run file")
    try:
        ds = xr.open_dataset(path, engine="netcdf4")
    except Exception as exc:  # netCDF4/HDF5 raise OSError, ValueError or RuntimeError for bad files
        raise RunFileError(f"{path}: not a readable NetCDF-4 file (corrupt or truncated?): {exc}") from None
    missing_vars = [v for v in REQUIRED_VARIABLES if v not in ds.variables]
    missing_attrs = [a for a in REQUIRED_ATTRIBUTES if a not in ds.attrs]
    if missing_vars or missing_attrs:
        ds.close()
        what = ", ".join(missing_vars + [f"attribute {a}" for a in missing_attrs])
        raise RunFileError(f"{path}: not an isph run file (missing {what})")
    return ds
