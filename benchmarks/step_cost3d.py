"""Cost of one 3-D ISPH step on the ten Cate set-up (cases/space3d.py::sphere_in_box) at a given d/Δx: a sphere
of density ratio 1.14 (ten Cate's) released from rest in the closed box (docs/space3d_reference.md).

    python benchmarks/step_cost3d.py [--resolution 4] [--steps 10] [--warm-steps 2] [--viscous implicit]
                                     [--reynolds 1.5] [--threads N] [--json]

Prints particles, steps, wall time, particle-steps per second, ms per step, each phase's share (the step's
``PhaseTimer``), and, on the same particles and in the same process, the fused pass of benchmarks/step_cost.py in
3-D: one plain pass over the neighbour list that evaluates the kernel and its gradient for every listed pair and
sums ψ_i and ∇ψ_i. The step's cost in such passes ("pass equivalents") is comparable across machines and loads
where milliseconds are not.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit, prange

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from isphcli.sph.space3d.kernels import quintic_dwdr, quintic_w  # noqa: E402
from isphcli.sph.space3d.neighbors import displacement  # noqa: E402


@njit(cache=True, parallel=True)
def fused_pass(x, y, z, box, start, index, h, psi, gx, gy, gz):
    """The reference pass: for each particle, over its listed neighbours, r, W(r) and W'(r), summed into ψ_i
    and ∇ψ_i (no pair cache, no branch on the support beyond the kernel's own)."""
    for i in prange(x.shape[0]):
        s = 0.0
        sx = 0.0
        sy = 0.0
        sz = 0.0
        for k in range(start[i], start[i + 1]):
            dx, dy, dz = displacement(x, y, z, i, index[k], box)
            r = math.sqrt(dx * dx + dy * dy + dz * dz)
            s += quintic_w(r, h)
            if r > 0.0:
                f = quintic_dwdr(r, h) / r
                sx += f * dx
                sy += f * dy
                sz += f * dz
        psi[i] = s
        gx[i] = sx
        gy[i] = sy
        gz[i] = sz


def seconds_per_call(fn, reps=10) -> float:
    fn()
    t1 = time.perf_counter()
    for _ in range(reps):
        fn()
    return (time.perf_counter() - t1) / reps


def measure(resolution: float, steps: int, warm_steps: int, viscous: str, reynolds: float,
            threads: int | None) -> dict:
    import numba

    from isphcli.cases.space3d import sphere_in_box
    from isphcli.step.space3d import StepSolver3
    from isphcli.step.space3d.settings import default_numerics

    if threads:
        numba.set_num_threads(threads)
    t0 = time.perf_counter()
    setup = sphere_in_box(resolution)
    numerics = default_numerics(viscous=viscous, viscosity_ratio=100.0, body_mass="geometric")
    solver = StepSolver3(setup, reynolds=reynolds, density_ratio=1.14, numerics=numerics)
    build_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    for _ in range(warm_steps):  # compiles (or loads) every kernel; the sphere starts moving
        solver.advance(solver.time_step())
    warm_s = time.perf_counter() - t0
    solver.timer.totals.clear()
    pressure_its, viscous_its = [], []
    t0 = time.perf_counter()
    for _ in range(steps):
        solver.advance(solver.time_step())
        pressure_its.append(solver.projection.iterations)
        viscous_its.append(solver.viscous.iterations)
    wall = time.perf_counter() - t0
    per_step = wall / steps
    P, s, nl = solver.particles, solver.settings, solver.nl
    work = tuple(np.zeros(solver.n) for _ in range(4))
    pass_s = seconds_per_call(lambda: fused_pass(P.x, P.y, P.z, solver.box, nl.start, nl.index, s.h, *work))
    totals = dict(solver.timer.totals)
    total = sum(totals.values())
    return {
        "resolution": resolution, "viscous": viscous, "threads": numba.get_num_threads(), "particles": solver.n,
        "phases_count": P.counts_by_phase(), "listed_pairs": nl.pairs, "support_pairs": solver.pairs.pairs,
        "steps": steps, "wall_time_s": wall, "ms_per_step": 1e3 * per_step,
        "particle_steps_per_s": solver.n / per_step, "pressure_iterations_mean": float(np.mean(pressure_its)),
        "viscous_iterations_mean": float(np.mean(viscous_its)),
        "fused_pass_ms": 1e3 * pass_s, "pass_equivalents": per_step / pass_s, "build_s": build_s,
        "warm_up_s": warm_s, "sphere_w": float(solver.bodies.velocity[0, 2]),
        "phases": {k: v / total for k, v in sorted(totals.items(), key=lambda kv: -kv[1])},
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--resolution", type=float, default=4.0, help="particles per sphere diameter d/Δx")
    ap.add_argument("--steps", type=int, default=10, help="timed steps")
    ap.add_argument("--warm-steps", type=int, default=2, help="untimed steps first (compile, the sphere starting)")
    ap.add_argument("--viscous", default="implicit", choices=["explicit", "implicit"])
    ap.add_argument("--reynolds", type=float, default=1.5, help="Re = ρ_f √(g d) d/μ_f (ten Cate's E1 is 1.5)")
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    r = measure(args.resolution, args.steps, args.warm_steps, args.viscous, args.reynolds, args.threads)
    if args.json:
        print(json.dumps(r))
        return 0
    print(f"3-D step, ten Cate set-up at d/dx = {r['resolution']:g} (viscous {r['viscous']}, {r['threads']} threads)")
    print(f"  particles                {r['particles']:>12,d}  {r['phases_count']}")
    print(f"  neighbour pairs          {r['listed_pairs']:>12,d}  (listed, skin included)")
    print(f"  pairs in support         {r['support_pairs']:>12,d}  (cached)")
    print(f"  steps                    {r['steps']:>12d}")
    print(f"  wall time                {r['wall_time_s']:>12.2f} s")
    print(f"  per step                 {r['ms_per_step']:>12.1f} ms")
    print(f"  particle-steps / s       {r['particle_steps_per_s']:>12.3e}")
    print(f"  pressure iterations      {r['pressure_iterations_mean']:>12.1f}  (mean per step)")
    print(f"  viscous iterations       {r['viscous_iterations_mean']:>12.1f}  (mean per step, three components)")
    print(f"  fused pass               {r['fused_pass_ms']:>12.2f} ms  (the reference pass, same particles)")
    print(f"  step / fused pass        {r['pass_equivalents']:>12.1f}")
    print(f"  set-up build             {r['build_s']:>12.2f} s")
    print(f"  warm-up steps            {r['warm_up_s']:>12.2f} s  (compile or cache load included)")
    print("  phase shares:")
    for k, v in r["phases"].items():
        print(f"    {k:<22s} {100 * v:6.1f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
