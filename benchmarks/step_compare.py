"""The SDD step of two source trees, back to back, in pass equivalents (each tree in a process of its own).

    python benchmarks/step_compare.py OLD_TREE [NEW_TREE] [--resolution 18] [--viscous implicit] [--threads 1]
                                      [--steps 15] [--warm-steps 4] [--repeat 3]

For each tree and repetition: the tree's ``StepSolver.advance`` timed over ``--steps`` steps after
``--warm-steps`` untimed ones, then the fused pass and the density pass of ``step_cost.py`` on the same
particles in the same process. Prints wall time per step, the step in passes, the solvers' iterations and the
phase shares. Alternating the trees and repeating is what makes a comparison on a shared machine readable.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def child(tree: str, resolution: float, viscous: str, threads: int, steps: int, warm: int) -> None:
    import time

    import numba
    import numpy as np
    import yaml

    sys.path.insert(0, tree)
    sys.path.insert(1, str(HERE))
    from isphcli.cases.builders import build
    from isphcli.config.models import CaseConfig
    from isphcli.step import StepSolver
    from step_cost import density_pass, fused_pass, seconds_per_call

    numba.set_num_threads(threads)
    raw = yaml.safe_load((Path(tree) / "configs" / "sdd.yaml").read_text())
    raw["numerics"].update(resolution=resolution, viscous=viscous)
    config = CaseConfig.model_validate(raw)
    solver = StepSolver(config, build(config))
    for _ in range(warm):
        solver.advance(solver.time_step())
    solver.timer.totals.clear()
    t0 = time.perf_counter()
    for _ in range(steps):
        solver.advance(solver.time_step())
    per_step = (time.perf_counter() - t0) / steps
    # the trees before and after the step became stages name the particles, settings and statistics apart
    P = getattr(solver, "particles", None) or solver.p
    h = solver.settings.h if hasattr(solver, "settings") else solver.s.h
    viscous_iterations = solver.viscous.iterations if hasattr(solver, "viscous") else solver.viscous_iterations
    pressure_iterations = (solver.projection.iterations if hasattr(solver, "projection")
                           else solver.pressure_iterations)
    work = (np.zeros(solver.n), np.zeros(solver.n), np.zeros(solver.n))

    fused = seconds_per_call(
        lambda: fused_pass(P.x, P.y, solver.box, solver.nl.start, solver.nl.index, h, *work), reps=30)
    density = seconds_per_call(
        lambda: density_pass(P.x, P.y, solver.box, solver.nl.start, solver.nl.index, h, work[0]), reps=30)
    totals = solver.timer.totals
    total = sum(totals.values())
    shares = ", ".join(f"{k} {100 * v / total:.0f}%" for k, v in sorted(totals.items(), key=lambda kv: -kv[1])[:6])
    print(f"{Path(tree).name:>12s}  {viscous:8s} {threads} thread(s)  {solver.n:,d} particles  "
          f"{1e3 * per_step:7.1f} ms/step  fused pass {1e3 * fused:6.2f} ms ({per_step / fused:4.1f} passes)  "
          f"density pass {1e3 * density:6.2f} ms ({per_step / density:4.1f})  viscous iterations "
          f"{viscous_iterations}, pressure {pressure_iterations}  [{shares}]", flush=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("trees", nargs="+", help="source trees (a checkout each); default second: this one")
    ap.add_argument("--resolution", type=float, default=18.0)
    ap.add_argument("--viscous", default="implicit", choices=["explicit", "implicit"])
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--steps", type=int, default=15)
    ap.add_argument("--warm-steps", type=int, default=4)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        child(args.trees[0], args.resolution, args.viscous, args.threads, args.steps, args.warm_steps)
        return 0
    trees = [str(Path(t).resolve()) for t in args.trees]
    if len(trees) == 1:
        trees.append(str(HERE.parent))
    for _ in range(args.repeat):
        for tree in trees:
            subprocess.run([sys.executable, __file__, "--child", tree, "--resolution", str(args.resolution),
                            "--viscous", args.viscous, "--threads", str(args.threads), "--steps", str(args.steps),
                            "--warm-steps", str(args.warm_steps)], check=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
