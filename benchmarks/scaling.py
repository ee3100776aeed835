"""Step cost against particle count on the SDD box (implicit viscous predictor by default).

    python benchmarks/scaling.py [--resolutions 8 12 18 24 36] [--steps 20] [--viscous implicit] [--threads N]

For each resolution, in a process of its own (so that its peak memory is its own), prints particles, steps,
wall time per step, particle-steps per second, the step in fused-pass equivalents (``step_cost.fused_pass`` on
the same particles), the peak resident memory per particle, the viscous and pressure solves' iterations per step
and the phase shares; then the exponent b of a
least-squares fit  time per step ∝ particles^b. Peak memory per particle counts the whole process (Python,
numba, the set-up) over the particles: it falls with size towards what the arrays themselves take.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--resolutions", type=float, nargs="+", default=[8, 12, 18, 24, 36])
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--viscous", default="implicit", choices=["explicit", "implicit"])
    ap.add_argument("--viscous-preconditioner", default="stiff_block", choices=["stiff_block", "diagonal", "amg"])
    ap.add_argument("--warm-steps", type=int, default=3, help="untimed steps first (compile, moving disc)")
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if not args.child:
        return _parent(args)
    import resource

    import numba

    from step_cost import fused_pass, seconds_per_call
    if args.threads:
        numba.set_num_threads(args.threads)

    from isphcli.cases.builders import build
    from isphcli.config.models import CaseConfig
    from isphcli.step import StepSolver

    for res in args.resolutions:
        raw = yaml.safe_load((ROOT / "configs" / "sdd.yaml").read_text())
        raw["numerics"].update(resolution=res, viscous=args.viscous,
                               viscous_preconditioner=args.viscous_preconditioner)
        solver = StepSolver(CaseConfig.model_validate(raw), build(CaseConfig.model_validate(raw)))
        for _ in range(args.warm_steps):
            solver.advance(solver.time_step())
        solver.timer.totals.clear()
        t0 = time.perf_counter()
        viscous_its = pressure_its = 0
        for _ in range(args.steps):
            solver.advance(solver.time_step())
            viscous_its += solver.viscous.iterations
            pressure_its += solver.projection.iterations
        per_step = (time.perf_counter() - t0) / args.steps
        totals = solver.timer.totals
        total = sum(totals.values())
        shares = ", ".join(f"{k} {100 * v / total:.0f}%" for k, v in sorted(totals.items(), key=lambda kv: -kv[1])[:5])
        P = solver.particles
        work = (np.zeros(solver.n), np.zeros(solver.n), np.zeros(solver.n))
        pass_s = seconds_per_call(
            lambda: fused_pass(P.x, P.y, solver.box, solver.nl.start, solver.nl.index, solver.settings.h, *work),
            reps=5)
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
        print(f"ROW {solver.n} {per_step} {pass_s} {rss}")
        print(f"D/dx {res:5.1f}  particles {solver.n:9,d}  steps {args.steps}  {1e3 * per_step:9.1f} ms/step  "
              f"{solver.n / per_step:.3e} particle-steps/s  {per_step / pass_s:5.1f} passes  "
              f"{rss / solver.n:6.0f} B/particle  iterations per step: viscous {viscous_its / args.steps:.1f}, "
              f"pressure {pressure_its / args.steps:.1f}  [{shares}]", flush=True)
    return 0


def _parent(args) -> int:
    import subprocess

    rows = []
    for res in args.resolutions:
        cmd = [sys.executable, __file__, "--child", "--resolutions", str(res), "--steps", str(args.steps),
               "--viscous", args.viscous, "--viscous-preconditioner", args.viscous_preconditioner,
               "--warm-steps", str(args.warm_steps)] + (["--threads", str(args.threads)] if args.threads else [])
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
        for line in out.splitlines():
            if line.startswith("ROW "):
                rows.append(tuple(float(v) for v in line.split()[1:3]))
            else:
                print(line, flush=True)
    if len(rows) >= 2:
        n, t = np.array(rows).T
        b = np.polyfit(np.log(n), np.log(t), 1)[0]
        print(f"cost exponent: time per step ∝ particles^{b:.3f}")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    sys.path.insert(0, str(ROOT / "benchmarks"))
    sys.exit(main())
