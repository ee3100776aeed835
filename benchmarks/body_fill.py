"""How well a body's particles stand for its shape, with the two fills of ``numerics.body_fill``
(docs/method.md, Body geometry): discs and ellipses of aspect 1, 2, 3, 4 at D/Δx = 10, 18, 24, 36
(D the major axis), each alone in the middle of a 3 D × 3 D box (walls more than a kernel support away).

    python benchmarks/body_fill.py [--resolutions 10 18 24 36] [--aspects 1 2 3 4] [--angle 0] [--markdown]

ψ⁰_i = Σ_j W_ij is the number density at set-up over all particles (fluid and walls included), taken from
the solver itself: the masses m_i = ρ_i/ψ_i⁰ that ``StepSolver`` sets at its start (``body_mass:
particles``), so 1/ψ⁰_i = m_i/ρ_i, and ``body_volume_ratio`` = Σ_body 1/ψ⁰_i / A. Printed per shape,
resolution and fill:

* n: the body's particles, and n Δx²/A (1 at the fluid lattice's number density);
* V/A = Σ 1/ψ⁰_i / (π a b), the discrete body's area (hence its weight) against the shape's;
* I/I₀ = Σ (1/ψ⁰_i)|r_i − X|² / (π a b (a² + b²)/4), the moment of inertia against the shape's (X the centre);
* ψ_s/ψ_f: the mean of the body particles' ψ⁰ over the fluid bulk's (a particle farther than a kernel
  support from the body and the walls), and their spread (standard deviation, same unit);
* nn: the least nearest-neighbour distance among the body's particles, in Δx.
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

BOX = 3.0  # the box's side, in D


def measure(aspect: float, resolution: float, fill: str, angle: float = 0.0) -> dict:
    from scipy.spatial import cKDTree

    from isphcli.config.models import CaseConfig
    from isphcli.particles import FLUID, SOLID
    from isphcli.simulation import build_setup
    from isphcli.step import StepSolver

    shape = "disc" if aspect == 1 else "ellipse"
    config = CaseConfig.model_validate({
        "case": "sed",
        "domain": {"width": BOX, "height": BOX},
        "bodies": [{"name": "body", "shape": shape, "diameter": 1.0, "aspect_ratio": aspect,
                    "center": [0.5 * BOX, 0.5 * BOX], "angle": angle}],
        "numerics": {"resolution": resolution, "body_fill": fill, "body_mass": "particles"},
        "output": {"particle_frames": False},
    })
    setup = build_setup(config)
    solver = StepSolver(config, setup)
    p, B = setup.particles, setup.bodies
    on = B.particles[B.start[0]:B.start[1]]
    vol = solver.fields.mass / p.rest_density  # 1/ψ⁰_i
    psi = 1.0 / vol
    a, b = config.bodies[0].semi_axes
    area = math.pi * a * b
    cx, cy = config.bodies[0].center
    r2 = (p.x[on] - cx) ** 2 + (p.y[on] - cy) ** 2
    inertia = float(np.sum(vol[on] * r2)) / (math.pi * a * b * (a * a + b * b) / 4.0)
    reach = solver.settings.support
    dist_body = np.hypot(p.x - cx, p.y - cy) - a
    dist_wall = np.minimum.reduce([p.x, BOX - p.x, p.y, BOX - p.y])
    bulk = (p.phase == FLUID) & (dist_body > reach + 1e-9) & (dist_wall > reach + 1e-9)
    psi_f = float(np.median(psi[bulk]))
    pts = np.c_[p.x[on], p.y[on]]
    nn = cKDTree(pts).query(pts, 2)[0][:, 1].min() / config.numerics.dx
    assert np.all(p.phase[on] == SOLID)
    return {
        "aspect": aspect, "resolution": resolution, "fill": fill, "angle": angle, "n": int(on.size),
        "density": on.size * config.numerics.dx ** 2 / area,
        "volume_ratio": float(np.sum(vol[on])) / area, "solver_volume_ratio": float(solver.fields.body_volume_ratio[0]),
        "inertia_ratio": inertia, "psi_mean": float(np.mean(psi[on])) / psi_f,
        "psi_spread": float(np.std(psi[on])) / psi_f, "nn": float(nn),
    }


HEAD = ("shape", "D/Δx", "n old", "n new", "nΔx²/A old", "new", "V/A old", "new", "I/I₀ old", "new",
        "ψ_s/ψ_f old", "new", "spread old", "new", "nn old", "new")


def rows(aspects, resolutions, angle):
    for aspect in aspects:
        for res in resolutions:
            old = measure(aspect, res, "rings", angle)
            new = measure(aspect, res, "offset", angle)
            assert abs(old["volume_ratio"] - old["solver_volume_ratio"]) < 1e-12
            assert abs(new["volume_ratio"] - new["solver_volume_ratio"]) < 1e-12
            shape = "disc" if aspect == 1 else f"ellipse {aspect:g}:1"
            yield (shape, f"{res:g}", str(old["n"]), str(new["n"]),
                   f"{old['density']:.3f}", f"{new['density']:.3f}",
                   f"{old['volume_ratio']:.4f}", f"{new['volume_ratio']:.4f}",
                   f"{old['inertia_ratio']:.4f}", f"{new['inertia_ratio']:.4f}",
                   f"{old['psi_mean']:.3f}", f"{new['psi_mean']:.3f}",
                   f"{old['psi_spread']:.3f}", f"{new['psi_spread']:.3f}",
                   f"{old['nn']:.2f}", f"{new['nn']:.2f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--resolutions", type=float, nargs="+", default=[10, 18, 24, 36])
    ap.add_argument("--aspects", type=float, nargs="+", default=[1, 2, 3, 4])
    ap.add_argument("--angle", type=float, default=0.0, help="the major axis' angle to the lattice, degrees")
    ap.add_argument("--markdown", action="store_true", help="print a Markdown table")
    args = ap.parse_args(argv)
    print(f"body fill: old = rings, new = offset; the body at {args.angle:g}° to the lattice", file=sys.stderr)
    if args.markdown:
        print("| " + " | ".join(HEAD) + " |")
        print("|" + "---|" * len(HEAD))
    else:
        print("  ".join(f"{h:>11}" for h in HEAD))
    for row in rows(args.aspects, args.resolutions, args.angle):
        print(("| " + " | ".join(row) + " |") if args.markdown else "  ".join(f"{c:>11}" for c in row), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
