"""What a pressure solve's iterations are made of: the warm start against the matrix and its hierarchy.

    python benchmarks/pressure_start.py --checkpoint RUN.ckpt.npz [--from-rest] [--theta 0.2] [--steps 12]
                                        [--skip 2] [--json]

On the config of a run's checkpoint (``isph run --checkpoint-every``), either from the checkpoint or, with
``--from-rest``, from the config's initial state, every pressure solve of ``--steps`` steps is also run from a zero
start on the same matrix with the same AMG hierarchy (the solver's rebuild bookkeeping restored afterwards, so the
steps are those of the run), and the warm start's relative residual ‖b − A x₀‖/‖b‖ is recorded. ``--theta`` sets the
AMG filter of ``solvers/amg_cg.py::filtered_matrix`` (0: the hierarchy on the full matrix). Prints, over the steps
after ``--skip``, the mean iterations from the warm start and from zero, and the median warm-start residual: the
iteration counts do not depend on the machine's load (docs/results.md, Why the mid-run pressure solve takes more
iterations).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from isphcli.cases.builders import build  # noqa: E402
from isphcli.config.validation import config_from_mapping  # noqa: E402
from isphcli.output import checkpoint as ckpt  # noqa: E402
from isphcli.step import StepSolver  # noqa: E402


def measure(checkpoint: Path, from_rest: bool, theta: float | None, steps: int, skip: int) -> dict:
    state = ckpt.load_checkpoint(checkpoint)
    config = config_from_mapping(yaml.safe_load(state.config_yaml), {}, file=checkpoint)
    solver = StepSolver(config, build(config))
    if not from_rest:
        ckpt.restore_solver(solver, state)
    pressure = solver.projection.solver
    if theta is not None:
        pressure.filter_theta = theta
    own_solve = pressure.solve
    rows = []

    def solve_twice(matrix, rhss, unknowns):
        b, x = rhss[0], unknowns[0]
        start_residual = float(np.linalg.norm(b - matrix @ x) / np.linalg.norm(b))
        kept = (pressure._fewest_since_setup, pressure._excess_since_setup, pressure._cycle, pressure.setups)
        zero_start_iterations, _ = own_solve(matrix, (b.copy(),), (np.zeros_like(x),))
        pressure._fewest_since_setup, pressure._excess_since_setup, pressure._cycle, pressure.setups = kept
        iterations, residual = own_solve(matrix, rhss, unknowns)
        rows.append(dict(iterations=int(iterations), zero_start=int(zero_start_iterations),
                         start_residual=start_residual))
        return iterations, residual

    pressure.solve = solve_twice
    for _ in range(steps):
        solver.advance(solver.time_step())
    kept_rows = rows[skip:]
    return dict(checkpoint=str(checkpoint), from_rest=from_rest, theta=pressure.filter_theta, particles=solver.n,
                steps=len(kept_rows), iterations=float(np.mean([r["iterations"] for r in kept_rows])),
                zero_start=float(np.mean([r["zero_start"] for r in kept_rows])),
                start_residual=float(np.median([r["start_residual"] for r in kept_rows])), rows=kept_rows)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--checkpoint", type=Path, required=True)
    parser.add_argument("--from-rest", action="store_true", help="the checkpoint's config from its initial state")
    parser.add_argument("--theta", type=float, default=None, help="the AMG filter (default: the solver's)")
    parser.add_argument("--steps", type=int, default=12)
    parser.add_argument("--skip", type=int, default=2, help="first steps left out of the means")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    result = measure(args.checkpoint, args.from_rest, args.theta, args.steps, args.skip)
    where = "from rest" if result["from_rest"] else "from the checkpoint"
    print(f"{result['particles']} particles, {where}, θ = {result['theta']:g}, {result['steps']} solves: "
          f"{result['iterations']:.1f} iterations from the warm start, {result['zero_start']:.1f} from zero; "
          f"warm-start residual {result['start_residual']:.2g} (median)")
    if args.json:
        print(json.dumps(result))


if __name__ == "__main__":
    main()
