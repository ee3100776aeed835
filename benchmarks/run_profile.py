"""Where a whole run's time went: the profile of one or more stored run files, from t = 0 to their end.

    python benchmarks/run_profile.py RUN.nc [RUN.nc ...] [--fused-pass-ms MS]

For each run file (``isph run`` or a sweep's ``runs/<case>/run.nc``) it prints particles, steps, wall time, the
mean step, particle-steps per second, each phase's share of the stepping time, the pressure and viscous
iterations per solve (mean, median, 90th percentile and largest) and per stretch of the run, the pressure
preconditioner's set-ups and the neighbour-list builds. With ``--fused-pass-ms`` (the fused pass that
``benchmarks/step_cost.py`` times on the same particles and threads, in the same sitting) the mean step and
the whole run are also given in fused-pass equivalents, the unit in which runs compare across machines.
Nothing is run: the figures are the ones the run recorded.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from isphcli.output.runfile import read_run_file  # noqa: E402

PHASE_PREFIX = "phase_time_s_"


def profile(path: Path, stretches: int = 4) -> dict:
    """The run's recorded totals and solver series, summarised."""
    with read_run_file(path) as ds:
        attrs = dict(ds.attrs)
        series = {name: np.asarray(ds[name].values, float) for name in ("pressure_iterations", "viscous_iterations",
                                                                         "dt") if name in ds}
        time = np.asarray(ds["time"].values, float)
    phases = {k[len(PHASE_PREFIX):]: float(v) for k, v in attrs.items() if k.startswith(PHASE_PREFIX)}
    stepping = sum(phases.values())
    steps = int(attrs["steps"])
    wall = float(attrs["wall_time_s"])
    compile_s = float(attrs.get("compile_time_s", 0.0))
    out = {
        "path": str(path), "status": attrs.get("status"), "particles": int(attrs["particles"]), "steps": steps,
        "threads": attrs.get("threads"), "wall_time_s": wall, "compile_time_s": compile_s,
        "stepping_s": stepping, "ms_per_step": 1e3 * stepping / steps if steps else float("nan"),
        "particle_steps_per_s": float(attrs.get("particle_steps_per_s", float("nan"))),
        "phases": {k: v / stepping for k, v in sorted(phases.items(), key=lambda kv: -kv[1])} if stepping else {},
        "pressure_setups": int(attrs.get("pressure_preconditioner_setups", 0)),
        "pressure_fallbacks": int(attrs.get("pressure_full_matrix_fallbacks", 0)),
        "neighbour_builds": int(attrs.get("neighbour_builds", 0)), "final_time": float(attrs.get("final_time", 0.0)),
    }
    # the series are sampled (one value per output interval, the last step's), not one per step
    for name in ("pressure_iterations", "viscous_iterations"):
        values = series.get(name)
        if values is None or values.size < 2:
            continue
        v = values[1:]  # the t = 0 sample precedes any solve
        out[name] = {"mean": float(v.mean()), "median": float(np.median(v)), "p90": float(np.percentile(v, 90)),
                     "max": float(v.max()),
                     "by_stretch": [(float(time[1:][c[0]]), float(time[1:][c[-1]]), float(values[1:][c].mean()))
                                    for c in np.array_split(np.arange(v.size), stretches) if c.size]}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", type=Path, help="run files")
    ap.add_argument("--fused-pass-ms", type=float, default=None,
                    help="the fused pass of benchmarks/step_cost.py on the same particles, threads and sitting")
    ap.add_argument("--stretches", type=int, default=4, help="parts of the run the iterations are averaged over")
    args = ap.parse_args(argv)
    for path in args.runs:
        r = profile(path, args.stretches)
        print(f"{r['path']}  ({r['status']}, t = {r['final_time']:g}, {r['threads']} thread(s))")
        print(f"  particles                {r['particles']:>12,d}")
        print(f"  steps                    {r['steps']:>12,d}")
        print(f"  wall time                {r['wall_time_s']:>12.1f} s  (compile {r['compile_time_s']:.1f} s)")
        print(f"  per step                 {r['ms_per_step']:>12.1f} ms  (the phases' total over the steps)")
        print(f"  particle-steps / s       {r['particle_steps_per_s']:>12.3e}")
        if args.fused_pass_ms:
            per_step = r["ms_per_step"] / args.fused_pass_ms
            print(f"  step / fused pass        {per_step:>12.1f}")
            print(f"  run / fused pass         {r['stepping_s'] * 1e3 / args.fused_pass_ms:>12.0f}")
        print(f"  pressure set-ups         {r['pressure_setups']:>12d}  ({r['pressure_fallbacks']} full-matrix "
              f"fallbacks)")
        print(f"  neighbour builds         {r['neighbour_builds']:>12d}")
        for name in ("pressure_iterations", "viscous_iterations"):
            if name in r:
                s = r[name]
                print(f"  {name.replace('_', ' '):<24s} mean {s['mean']:.1f}, median {s['median']:.0f}, "
                      f"p90 {s['p90']:.0f}, max {s['max']:.0f} (per solve, sampled)")
                print("    " + "; ".join(f"t {a:g}–{b:g}: {m:.1f}" for a, b, m in s["by_stretch"]))
        print("  phase shares:")
        for k, v in r["phases"].items():
            print(f"    {k:<22s} {100 * v:6.1f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
