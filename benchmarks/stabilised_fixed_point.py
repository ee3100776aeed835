"""The steady state of the step-independent stabilised projection (docs/method.md, Divergence relaxation: what a
step-independent stabilisation needs), computed on frozen particles before that projection is built.

    python benchmarks/stabilised_fixed_point.py --resolution 10 --tau 0.0125 --dt 0.05 [--restart 400]
                                                [--cycles 3] [--set KEY=VALUE ...] [--json]

The 2-D step with ``pressure_projection: incremental`` and ``carried_pressure: whole`` (the predictor carries the
whole ∇pⁿ/ρ), whose pressure-increment equation gets the explicit stabilisation on the right side:
L φ = D u*/Δt − (τ/Δt)(L pⁿ − D(∇pⁿ/ρ)), in the matrix's symmetric scaling (rows weighted by V_i tr a_i / 2d), on
every row, the carried acceleration taken as zero where the velocity is given (walls, held bodies). Stepped,
this converges only for τ < 2Δt; its fixed point, found here by GMRES on the
affine frozen step map (``frozen_settling.py --krylov``), does not need it to: it is {ν L_v u − ∇p/ρ + g = 0,
D u = τ (L − D G/ρ) p} at any Δt, the steady state the implicit form of the projection would reach. With
``--rough`` the stabilised pressure is (I − S)² pⁿ, its part rough on the particle scale (S the kernel average of
``carried_pressure: filtered``): D u = τ (L − D G/ρ)(I − S)² p, the r → 0 limit of ``filtered`` with the divergence
relaxation τ. With τ = Δt
the right side is ``incremental_total``'s, which the script's own check (``--tau`` equal to ``--dt``) compares with.
The case is frozen_settling's: configs/sdd_creeping.yaml, body-relative form, λ_μ = 100.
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

from benchmarks.frozen_settling import krylov_fixed_point  # noqa: E402
from isphcli.sph import pairs as pv  # noqa: E402
from isphcli.sph.operators import DIM  # noqa: E402
from isphcli.step.projection import PressureProjection  # noqa: E402


class StabilisedIncrement(PressureProjection):
    """The incremental projection with −(τ/Δt)(L pⁿ − D(∇pⁿ/ρ)) on the right side of the increment's equation."""

    tau = 0.0
    rough_only = False  # stabilise (I − S)² pⁿ, the part of pⁿ rough on the particle scale, instead of pⁿ

    def stabilised_pressure(self, px, py):
        F, P = self.fields, self.fields.particles
        if not self.rough_only:
            return P.p
        C = F.pairs
        rough, averaged = np.array(P.p), np.empty(F.count)
        for _ in range(2):
            pv.kernel_average(px, py, F.box, C.first, C.count, C.neighbour, self.settings.h, F.vol, rough, averaged)
            rough -= averaged
        return rough

    def assemble(self, px, py, us, vs, u_old, v_old, dt):
        matrix = super().assemble(px, py, us, vs, u_old, v_old, dt)
        F = self.fields
        C = F.pairs
        p = self.stabilised_pressure(px, py)
        grad_x, grad_y = np.empty(self.fields.count), np.empty(self.fields.count)
        pv.gradient(px, py, F.box, C.first, C.count, C.neighbour, C.dwr, F.vol, F.a_inv, p, grad_x, grad_y)
        grad_x /= F.rho
        grad_y /= F.rho
        # walls and held bodies keep their given velocity: the carried acceleration does not act there
        grad_x[F.roles.dirichlet] = 0.0
        grad_y[F.roles.dirichlet] = 0.0
        div_grad = np.empty(self.fields.count)
        pv.divergence(px, py, F.box, C.first, C.count, C.neighbour, C.dwr, F.vol, F.a_inv, grad_x, grad_y, div_grad)
        # the symmetric scaling: M p = −w L p and b = −w D u*/Δt, w = V tr a / 2d
        weight = F.vol * F.a_tr / (2.0 * DIM)
        stabilisation = (self.tau / dt) * (matrix @ p + weight * div_grad)
        self.rhs -= stabilisation
        return matrix


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--resolution", type=float, default=10.0)
    parser.add_argument("--tau", type=float, required=True)
    parser.add_argument("--dt", type=float, required=True)
    parser.add_argument("--restart", type=int, default=400)
    parser.add_argument("--cycles", type=int, default=3)
    parser.add_argument("--rtol", type=float, default=1e-8)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--rough", action="store_true", help="stabilise only (I − S)² pⁿ, the rough part")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    overrides = {"numerics.pressure_projection": "incremental", "numerics.carried_pressure": "whole"}
    for item in args.set:
        key, value = item.split("=", 1)
        overrides[key] = yaml.safe_load(value)
    StabilisedIncrement.tau = args.tau
    StabilisedIncrement.rough_only = args.rough

    def stabilised(solver):
        if overrides["numerics.pressure_projection"] == "incremental":
            solver.projection.__class__ = StabilisedIncrement

    # stepped, the explicit form diverges for τ ≥ 2Δt: no steps are taken before the solve there
    warm = 20 if args.tau < 2.0 * args.dt else 0
    result = krylov_fixed_point(args.resolution, args.dt, overrides, args.restart, args.cycles, args.rtol,
                                prepare=stabilised, warm_steps=warm)
    result["tau"], result["rough_only"] = args.tau, args.rough
    print(f"particles {result['particles']}, D/Δx = {args.resolution:g}, τ = {args.tau:g}, Δt = {args.dt:g}: "
          f"{result['error_percent']:+.4f} % after {result['products']} products (map residual "
          f"{result['map_residual']:.2g}; one step more: {result['error_after_one_step']:+.4f} %)")
    if args.json:
        print(json.dumps(result))


if __name__ == "__main__":
    main()
