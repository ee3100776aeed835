"""The decaying Beltrami (ABC) flow on the triply periodic unit cube (isphcli/analytic.py::beltrami), the tables of
docs/results.md (3-D: the decaying Beltrami flow) and the measured values of tests/step3d/test_beltrami.py.

    python benchmarks/beltrami3d.py [--across 8 12 16 24] [--steps 200] [--jitter 0.1] [--seed 11]

The 3-D step's stages at the fixed lattice positions (k = 2π, Re = 1, h = Δx, the step's default numerics with
the solvers' tolerances at 10⁻¹²): the viscous predictor alone for ``--steps`` backward-Euler steps to νk²T = 0.2,
on the lattice and jittered, with the relative L2 error, the decay's own error (the least-squares amplitude of
the exact field, less 1) and the rest (the error orthogonal to the exact field); its time error at 16 per
wavelength from runs of 10, 20 and 40 steps; one pressure projection of u* = u − Δt (u·∇)u (Δt = 10⁻³) against
p = −|u|²/2, and what of Δt (u·∇)u the corrected velocity keeps.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from isphcli import analytic  # noqa: E402
from isphcli.cases.space3d import periodic_cube  # noqa: E402
from isphcli.step.space3d import StepSolver3  # noqa: E402
from isphcli.step.space3d.settings import default_numerics  # noqa: E402
from isphcli.step.timer import PhaseTimer  # noqa: E402

K = 2.0 * math.pi
RE = 1.0
DECAY = 0.2  # νk²T


def solver_on(across, jitter, seed):
    return StepSolver3(periodic_cube(across, jitter=jitter, seed=seed), reynolds=RE, gravity=(0.0, 0.0, 0.0),
                       numerics=default_numerics(viscous="implicit", shifting=0.0, viscous_tolerance=1e-12,
                                                 pressure_tolerance=1e-12))


def decayed(solver, steps):
    """The velocity after ``steps`` predictor steps to T = DECAY/(νk²), and the exact one, components stacked."""
    P, V = solver.particles, solver.viscous
    end = DECAY * RE / (K * K)
    dt = end / steps
    P.u[:], P.v[:], P.w[:] = analytic.beltrami(P.x, P.y, P.z, 0.0, K, RE)
    for _ in range(steps):
        V.begin(dt)
        V.predict(P.x, P.y, P.z, dt)
        P.u[:], P.v[:], P.w[:] = V.us, V.vs, V.ws
    return np.concatenate([P.u, P.v, P.w]), np.concatenate(analytic.beltrami(P.x, P.y, P.z, end, K, RE))


def decay_row(across, jitter, seed, steps):
    numeric, exact = decayed(solver_on(across, jitter, seed), steps)
    scale = float(np.dot(numeric, exact) / np.dot(exact, exact))
    rest = float(np.linalg.norm(numeric - scale * exact) / np.linalg.norm(exact))
    return analytic.relative_l2(numeric, exact), scale - 1.0, rest


def projection_row(across, jitter, seed, dt=1e-3):
    solver = solver_on(across, jitter, seed)
    P = solver.particles
    u = analytic.beltrami(P.x, P.y, P.z, 0.0, K, RE)
    advection = analytic.beltrami_advection(P.x, P.y, P.z, 0.0, K, RE)
    us, vs, ws = (np.ascontiguousarray(a - dt * b) for a, b in zip(u, advection))
    solver.projection.project(P.x, P.y, P.z, us, vs, ws, us, vs, ws, dt, PhaseTimer())
    exact = analytic.beltrami_pressure(P.x, P.y, P.z, 0.0, K, RE)
    step = dt * np.concatenate(advection)
    kept = float(np.linalg.norm(np.concatenate([P.u, P.v, P.w]) - np.concatenate(u)) / np.linalg.norm(step))
    return analytic.relative_l2(P.p - P.p.mean(), exact - exact.mean()), kept, solver.projection.iterations


def orders(values, across):
    return "  ".join(f"{p:.2f}" for p in analytic.observed_order([abs(v) for v in values], across))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--across", type=int, nargs="+", default=[8, 12, 16, 24])
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--jitter", type=float, default=0.1)
    ap.add_argument("--seed", type=int, default=11)
    args = ap.parse_args(argv)
    for jitter in (0.0, args.jitter):
        rows = []
        for n in args.across:
            t0 = time.perf_counter()
            rows.append(decay_row(n, jitter, args.seed, args.steps))
            e, a, r = rows[-1]
            print(f"decay jitter={jitter:g} across={n:3d} steps={args.steps}  error {e:.4e}  amplitude {a:+.4e}  "
                  f"rest {r:.4e}  wall {time.perf_counter() - t0:.1f}s", flush=True)
        rest = f"  rest {orders([r[2] for r in rows], args.across)}" if jitter else ""  # round-off on the lattice
        print(f"decay jitter={jitter:g} orders: error {orders([r[0] for r in rows], args.across)}  amplitude "
              f"{orders([r[1] for r in rows], args.across)}{rest}")
    runs = [decayed(solver_on(16, 0.0, args.seed), steps) for steps in (10, 20, 40)]
    exact = runs[0][1]
    for (a, _), (b, _), steps in zip(runs, runs[1:], (10, 20)):
        d = float(np.linalg.norm(a - b) / np.linalg.norm(exact))
        x = DECAY / steps
        print(f"time across=16 steps {steps} against {2 * steps}: difference {d:.4e}, "
              f"of (νk²)²TΔt/4 {d / (DECAY * x / 4):.4f}")
    for jitter in (0.0, args.jitter):
        rows = [projection_row(n, jitter, args.seed) for n in args.across]
        for n, (e, kept, it) in zip(args.across, rows):
            print(f"pressure jitter={jitter:g} across={n:3d}  error {e:.4e}  kept {kept:.4e}  iterations {it}")
        print(f"pressure jitter={jitter:g} orders: error {orders([r[0] for r in rows], args.across)}  kept "
              f"{orders([r[1] for r in rows], args.across)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
