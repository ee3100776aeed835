"""Creeping-flow rotation rate of a free cylinder at the centreline of plane Couette flow (isphcli/creeping_flow.py)
against the confinement D/W, with its convergence check, as a markdown table.

    python benchmarks/creeping_flow_table.py [--period L/W]

Columns: ω/γ̇ at the default resolution and with the sources on the cylinder and on the walls doubled, their
relative difference, the change when the walls are lengthened by half, the largest boundary-velocity residual
between collocation points (cylinder in γ̇a, walls in ΔU/2), the condition number, and the time per call. With
``--period``, also the rate of a row of cylinders L apart (a periodic domain of length L, as in configs/sdr.yaml).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from isphcli import creeping_flow as sr  # noqa: E402

CONFINEMENTS = (0.05, 0.1, 0.125, 0.2, 0.25, 0.3, 0.4, 0.5, 0.6)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--period", type=float, default=None, help="also give the rate of a row of cylinders L/W apart")
    args = parser.parse_args(argv)

    header = ("| D/W | ω/γ̇ | ω/γ̇, sources ×2 | relative difference | X ×1.5 | residual cylinder (γ̇a) "
              "| residual walls (ΔU/2) | condition number | s per call |")
    if args.period is not None:
        header += f" ω/γ̇, row L = {args.period:g} W |"
    print(header)
    print("|" + "---|" * (header.count("|") - 1))
    for confinement in CONFINEMENTS:
        start = time.perf_counter()
        solution = sr.solve(confinement)
        seconds = time.perf_counter() - start
        doubled = sr.confined_rotation_rate(confinement, cylinder_sources=2 * sr.DEFAULT_CYLINDER_SOURCES,
                                            wall_sources_per_width=2 * sr.DEFAULT_WALL_SOURCES_PER_WIDTH)
        longer = sr.confined_rotation_rate(confinement, wall_half_length=1.5 * sr.DEFAULT_WALL_HALF_LENGTH)
        cylinder, walls = solution.boundary_residual()
        omega = solution.rotation_rate
        row = (f"| {confinement:g} | {omega:.10f} | {doubled:.10f} | {doubled / omega - 1:.1e} | "
               f"{longer / omega - 1:.1e} | {cylinder:.1e} | {walls / solution.wall_speed:.1e} | "
               f"{solution.condition_number:.1e} | {seconds:.3f} |")
        if args.period is not None:
            row += f" {sr.confined_rotation_rate(confinement, period_over_width=args.period):.10f} |"
        print(row)
    print(f"\nunbounded: ω/γ̇ = {sr.unbounded_rotation_rate():.16f}; small-confinement law "
          f"ω/γ̇ = −1/2 + K (D/W)² + …, K = {sr.small_confinement_coefficient():.10f} (first wall reflection)")


if __name__ == "__main__":
    main()
