"""Tiny studies for the sweep, report and restart tests: the SDD case at D/Δx = 8, a few steps."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import yaml

from tests.isph_testing import REPO

TINY_SET = {
    "numerics.resolution": 8,
    "numerics.viscous": "implicit",
    "time.end": 0.3,
    "output.particle_frames": False,
}


def write_study(directory: Path, *, vary=None, cases=None, set_=None, name="tiny", sample_time=0.2,
                reference="table1") -> Path:
    doc = {"base": str(REPO / "configs" / "sdd.yaml"), "name": name,
           "vary": vary if vary is not None else {"numerics.viscosity_ratio": [10, 100]},
           "set": {**TINY_SET, **(set_ or {})}, "sample_time": sample_time}
    if cases:
        doc["cases"] = cases
    if reference:
        doc["reference"] = reference
    path = directory / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def isph_env() -> dict:
    return dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))


def start_isph(*args, cwd: Path, env: dict | None = None) -> subprocess.Popen:
    """``isph`` in its own session (process group), so that it can signal its group (the sweep's test hook,
    ``isphcli.studies.sweep.TEST_SIGNAL_ENV``) without reaching pytest; ``env``: variables to add."""
    return subprocess.Popen([sys.executable, "-m", "isphcli.cli", *map(str, args)], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**isph_env(), **(env or {})}, start_new_session=True)


def kill_group(proc: subprocess.Popen, sig=signal.SIGKILL) -> None:
    try:
        os.killpg(proc.pid, sig)
    except ProcessLookupError:
        pass


def body_series(path: Path) -> dict:
    import xarray as xr

    with xr.open_dataset(path) as ds:
        out = {v: np.asarray(ds[v].values) for v in ("time", "body_x", "body_y", "body_u", "body_v", "body_omega",
                                                     "body_theta")}
        out["config"] = ds.attrs["config"]
        out["status"] = ds.attrs["status"]
    return out
