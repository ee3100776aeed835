"""Peak resident memory of the 3-D step against particle count: the ten Cate set-up (``cases/space3d.py::
sphere_in_box``, implicit viscous predictor, λ_μ = 100, geometric body mass), each resolution in a process of its own.

    NUMBA_NUM_THREADS=1 python benchmarks/peak_memory3d.py [--resolutions 4 5 6] [--steps 3]

Each process prints ``ru_maxrss`` (the whole process: the interpreter, numba and scipy included) after the set-up,
after the solver's construction and after each step; the table gives each resolution's peak, the peak per particle
and, from the second resolution on, the peak per particle added since the one before (the fixed cost cancels).
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def peak_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def child(resolution: float, steps: int) -> None:
    sys.path.insert(0, str(ROOT))
    from isphcli.cases.space3d import sphere_in_box
    from isphcli.step.space3d import StepSolver3
    from isphcli.step.space3d.settings import default_numerics

    print(f"imports {peak_mib():.1f}", flush=True)
    setup = sphere_in_box(resolution)
    print(f"set-up {peak_mib():.1f} particles {setup.x.size}", flush=True)
    solver = StepSolver3(setup, reynolds=1.5, density_ratio=1.14,
                         numerics=default_numerics(viscous="implicit", viscosity_ratio=100.0,
                                                   body_mass="geometric"))
    print(f"solver {peak_mib():.1f}", flush=True)
    for k in range(steps):
        solver.advance(solver.time_step())
        print(f"step {k} {peak_mib():.1f}", flush=True)
    print(f"result {setup.x.size} {peak_mib():.1f}", flush=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolutions", type=float, nargs="+", default=[4.0, 5.0, 6.0])
    parser.add_argument("--steps", type=int, default=3)
    parser.add_argument("--child", type=float)
    args = parser.parse_args()
    if args.child is not None:
        child(args.child, args.steps)
        return 0
    rows = []
    for resolution in args.resolutions:
        out = subprocess.run([sys.executable, __file__, "--child", str(resolution), "--steps", str(args.steps)],
                             check=True, capture_output=True, text=True).stdout
        print(f"d/Δx = {resolution:g}: " + "; ".join(out.strip().splitlines()[:-1]), flush=True)
        _, particles, peak = out.strip().splitlines()[-1].split()
        rows.append((resolution, int(particles), float(peak)))
    print("| d/Δx | particles | peak [MiB] | peak / particle [B] | per added particle [B] |")
    print("|---|---|---|---|---|")
    for k, (resolution, particles, peak) in enumerate(rows):
        added = "" if k == 0 else (f"{(peak - rows[k - 1][2]) * 2 ** 20 / (particles - rows[k - 1][1]):,.0f}"
                                   if particles != rows[k - 1][1] else "")
        print(f"| {resolution:g} | {particles:,} | {peak:.1f} | {peak * 2 ** 20 / particles:,.0f} | {added} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
