"""The creeping settling on frozen particles (numerics.particle_motion 'frozen'): the discrete steady settling
speed of the initial configuration, and how it moves with the time step.

    python benchmarks/frozen_settling.py [--resolution 10] [--dt 0.0125 0.00625 ...] [--set KEY=VALUE ...]
                                         [--tolerance 1e-7] [--max-steps 1500] [--json]
    python benchmarks/frozen_settling.py --krylov --dt 0.0125 [--restart 400] [--cycles 5] [--set ...]

configs/sdd_creeping.yaml (the disc on the axis of the closed 8 × 32 box, Re = 0.1, λ_μ = 100) with the
particles frozen. The first step size runs from rest until the speed is steady; each later one continues from the
steady state of the one before (the flow is already steady, so only the discrete fixed point moves), until the
speed changes by less than ``--tolerance`` (relative) over 50 steps. Prints, per step size, the steps taken, the
fixed point's error against the exact Stokes speed of the box (isphcli/creeping_flow.py) and r = νΔt/Δx², the
step over the fluid's viscous time across one particle spacing (docs/results.md, SDD in creeping flow: frozen
particles).

``--krylov`` finds the fixed point of one step size without stepping to it: on frozen particles a step is an
affine map of its state (velocities, pressures, the bodies' U and Ω; every operator is fixed), x ↦ A x + c, so
its fixed point solves (I − A) x = c, which restarted GMRES (scipy) solves with one step per product; the
linear solves run at tolerances of 1e-11 (pressure) and 1e-12 (viscous) so that the map is affine to round-off.
After each restart cycle the speed of the iterate is printed; at the end, the relative residual of the map,
‖F(x) − x‖/‖x‖, and the speed after one more step. A fixed point that the stepping reaches only after many
thousand steps (the rough pressure modes that Eq. (24) as written carries with ``carried_pressure: whole``)
shows here as iterates that keep moving between cycles at a small residual: an ill-conditioned fixed point.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from isphcli.cases.builders import build  # noqa: E402
from isphcli.config.validation import config_from_mapping  # noqa: E402
from isphcli.step import StepSolver  # noqa: E402
from isphcli.studies.comparisons.settling import stokes_settling_speed  # noqa: E402

WINDOW = 50


def fixed_points(resolution: float, steps: list[float], overrides: dict, tolerance: float, max_steps: int):
    raw = yaml.safe_load((ROOT / "configs" / "sdd_creeping.yaml").read_text())
    settings = {"numerics.resolution": resolution, "numerics.viscous_form": "body_relative",
                "numerics.carried_pressure": "filtered", "numerics.particle_motion": "frozen", **overrides}
    config = config_from_mapping(raw, settings, file="configs/sdd_creeping.yaml")
    stokes = stokes_settling_speed(config.model_dump(mode="json"))
    solver = StepSolver(config, build(config))
    nu = 1.0 / config.physics.reynolds  # the fluid's μ_f/(ρ_f Re), with ρ_f = μ_f = 1
    rows = []
    for dt in steps:
        started = time.perf_counter()
        history = []
        for n in range(max_steps):
            solver.advance(dt)
            history.append(-float(solver.bodies.v[0]))
            if n >= WINDOW and abs(history[-1] - history[-1 - WINDOW]) < tolerance * abs(history[-1]):
                break
        rows.append(dict(dt=dt, r=nu * dt / config.numerics.dx ** 2, steps=len(history),
                         converged=len(history) < max_steps, error_percent=100.0 * (history[-1] / stokes - 1.0),
                         wall_s=round(time.perf_counter() - started, 1)))
        print(json.dumps(rows[-1]), flush=True)
    return dict(particles=solver.n, resolution=resolution, overrides=overrides, rows=rows)


def krylov_fixed_point(resolution: float, dt: float, overrides: dict, restart: int, cycles: int, rtol: float,
                       prepare=None, warm_steps: int = 20):
    from scipy.sparse.linalg import LinearOperator, gmres

    raw = yaml.safe_load((ROOT / "configs" / "sdd_creeping.yaml").read_text())
    settings = {"numerics.resolution": resolution, "numerics.viscous_form": "body_relative",
                "numerics.carried_pressure": "filtered", "numerics.particle_motion": "frozen",
                "numerics.pressure_tolerance": 1e-11, "numerics.viscous_tolerance": 1e-12, **overrides}
    config = config_from_mapping(raw, settings, file="configs/sdd_creeping.yaml")
    stokes = stokes_settling_speed(config.model_dump(mode="json"))
    solver = StepSolver(config, build(config))
    if prepare is not None:  # a change to the step under study (benchmarks/stabilised_fixed_point.py)
        prepare(solver)
    for _ in range(warm_steps):  # past the first steps, whose pressure solves start from nothing
        solver.advance(dt)
    state = solver.restart_state()
    floats = {k: v.copy() for k, v in state.items() if isinstance(v, np.ndarray) and v.dtype == np.float64}
    solver.advance(dt)
    keys = [k for k, v in floats.items() if not np.array_equal(v, state[k])]  # what a step changes
    sizes = [state[k].size for k in keys]

    def get():
        return np.concatenate([state[k].ravel() for k in keys])

    def put(x):
        offset = 0
        for k, size in zip(keys, sizes):
            state[k].reshape(-1)[:] = x[offset:offset + size]
            offset += size

    def step_map(x):
        put(x)
        solver.advance(dt)
        return get()

    def speed(x):
        put(x)
        return -float(solver.bodies.v[0])

    started = time.perf_counter()
    products = [0]
    constant = step_map(np.zeros(sum(sizes)))

    def residual_map(v):
        products[0] += 1
        return v - (step_map(v) - constant)

    cycles_out = []

    def after_cycle(x):
        cycles_out.append(dict(products=products[0], error_percent=100.0 * (speed(x) / stokes - 1.0),
                               wall_s=round(time.perf_counter() - started, 1)))
        print(json.dumps(cycles_out[-1]), flush=True)

    n = constant.size
    x, _ = gmres(LinearOperator((n, n), matvec=residual_map), constant, x0=get(), rtol=rtol, restart=restart,
                 maxiter=cycles, callback=after_cycle, callback_type="x")
    fixed = speed(x)
    map_residual = float(np.linalg.norm(step_map(x) - x) / np.linalg.norm(x))
    return dict(particles=solver.n, resolution=resolution, dt=dt, overrides=overrides, cycles=cycles_out,
                error_percent=100.0 * (fixed / stokes - 1.0),
                error_after_one_step=100.0 * (-float(solver.bodies.v[0]) / stokes - 1.0),
                map_residual=map_residual, products=products[0], wall_s=round(time.perf_counter() - started, 1))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--resolution", type=float, default=10.0)
    parser.add_argument("--dt", type=float, nargs="+", default=[0.0125, 0.00625, 0.003125, 0.0015625])
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--tolerance", type=float, default=1e-7)
    parser.add_argument("--max-steps", type=int, default=1500)
    parser.add_argument("--threads", type=int, default=None)
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--krylov", action="store_true", help="the fixed point of the first --dt by GMRES")
    parser.add_argument("--restart", type=int, default=400)
    parser.add_argument("--cycles", type=int, default=5)
    parser.add_argument("--rtol", type=float, default=1e-8)
    args = parser.parse_args()
    if args.threads:
        import numba

        numba.set_num_threads(args.threads)
    overrides = {}
    for item in args.set:
        key, value = item.split("=", 1)
        overrides[key] = yaml.safe_load(value)
    if args.krylov:
        result = krylov_fixed_point(args.resolution, args.dt[0], overrides, args.restart, args.cycles, args.rtol)
        print(f"particles {result['particles']}, D/Δx = {args.resolution:g}, Δt = {result['dt']:g}: "
              f"{result['error_percent']:+.4f} % after {result['products']} steps' products "
              f"(map residual {result['map_residual']:.2g}; one step more: {result['error_after_one_step']:+.4f} %)")
        if args.json:
            print(json.dumps(result))
        return
    result = fixed_points(args.resolution, args.dt, overrides, args.tolerance, args.max_steps)
    print(f"particles {result['particles']}, D/Δx = {args.resolution:g}")
    print("| Δt | r = νΔt/Δx² | steps | error of the fixed point | wall (s) |")
    print("|---|---|---|---|---|")
    for row in result["rows"]:
        mark = "" if row["converged"] else " (not steady)"
        print(f"| {row['dt']:g} | {row['r']:.3g} | {row['steps']} | {row['error_percent']:+.4f} %{mark} | "
              f"{row['wall_s']} |")
    if args.json:
        print(json.dumps(result))


if __name__ == "__main__":
    main()
