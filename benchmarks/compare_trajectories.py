"""Body trajectories of two runs compared sample by sample (the explicit-against-implicit check of the
implicit-viscosity validation, or any pair of runs of one case).

    python benchmarks/compare_trajectories.py REFERENCE.nc OTHER.nc [--body disc] [--sample-time 30]
        [--csv F] [--label NAME]

The other run is interpolated linearly onto the reference's sample times inside both runs. Prints, for
the centre height and the vertical velocity: the values at the sample time and their relative difference,
and over the whole trajectory the largest difference of y_c in units of the diameter and relative to the
distance fallen, and of v_c relative to the reference's largest |v_c|; also each run's steps, mean Δt and
wall time.
"""

from __future__ import annotations

import argparse
import csv
import sys

import numpy as np
import xarray as xr
import yaml


def _series(path: str, body: str):
    ds = xr.open_dataset(path)
    k = [str(b) for b in ds["body"].values].index(body)
    t = ds["time"].values
    y = ds["body_y"].values[:, k]
    v = ds["body_v"].values[:, k]
    cfg = yaml.safe_load(ds.attrs["config"])
    diameter = next(b for b in cfg["bodies"] if b["name"] == body)["diameter"]
    info = {"steps": int(ds.attrs["steps"]), "wall_time_s": float(ds.attrs["wall_time_s"]),
            "mean_dt": float(np.mean(ds["dt"].values[1:])) if ds["dt"].size > 1 else float("nan"),
            "viscous": cfg["numerics"]["viscous"], "status": ds.attrs["status"]}
    ds.close()
    return t, y, v, diameter, info


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("reference")
    ap.add_argument("other")
    ap.add_argument("--body", default="disc")
    ap.add_argument("--sample-time", type=float, default=30.0)
    ap.add_argument("--csv", default=None, help="append one row to this CSV file")
    ap.add_argument("--label", default=None, help="name of the row (default: the two file names)")
    args = ap.parse_args(argv)
    t0, y0, v0, d, info0 = _series(args.reference, args.body)
    t1, y1, v1, _, info1 = _series(args.other, args.body)
    end = min(t0[-1], t1[-1], args.sample_time)
    m = t0 <= end + 1e-9
    t, y_ref, v_ref = t0[m], y0[m], v0[m]
    y_oth = np.interp(t, t1, y1)
    v_oth = np.interp(t, t1, v1)
    fallen = np.abs(y_ref - y_ref[0])
    moving = fallen > 0.5 * d  # relative-to-distance figures once the body has fallen half a diameter
    row = {
        "comparison": args.label or f"{args.reference} vs {args.other}", "t": float(t[-1]),
        "y_ref": float(y_ref[-1]), "y_other": float(y_oth[-1]),
        "rel_diff_y": float((y_oth[-1] - y_ref[-1]) / abs(y_ref[-1])),
        "v_ref": float(v_ref[-1]), "v_other": float(v_oth[-1]),
        "rel_diff_v": float((v_oth[-1] - v_ref[-1]) / abs(v_ref[-1])),
        "max_abs_dy_over_D": float(np.max(np.abs(y_oth - y_ref)) / d),
        "max_dy_over_fallen": (float(np.max(np.abs(y_oth - y_ref)[moving] / fallen[moving])) if moving.any()
                               else float("nan")),
        "max_dv_over_vmax": float(np.max(np.abs(v_oth - v_ref)) / np.max(np.abs(v_ref))),
        "steps_ref": info0["steps"], "steps_other": info1["steps"],
        "mean_dt_ref": info0["mean_dt"], "mean_dt_other": info1["mean_dt"],
        "wall_s_ref": info0["wall_time_s"], "wall_s_other": info1["wall_time_s"],
    }
    for k, v in row.items():
        print(f"{k:20s} {v:.6g}" if isinstance(v, float) else f"{k:20s} {v}")
    if args.csv:
        new = True
        try:
            new = open(args.csv).read().strip() == ""
        except FileNotFoundError:
            pass
        with open(args.csv, "a", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(row))
            if new:
                w.writeheader()
            w.writerow(row)
    return 0


if __name__ == "__main__":
    sys.exit(main())
