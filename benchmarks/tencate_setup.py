"""The 3-D set-up of the ten Cate box (``cases/space3d.py::sphere_in_box``, docs/space3d.md, The ten Cate set-up) at
several d/Δx: particles (fluid, wall, sphere, all), the bytes the set-up's arrays hold (and per particle), the
build's peak of Python allocations (tracemalloc, a second build), the build time (untraced), the least distance
between a fluid and a sphere particle in Δx, and the peak memory projected at 4 kB per particle (issue #37's
budget, 4,000 B).

    python benchmarks/tencate_setup.py [--resolutions 6 8 10 12] [--markdown]
"""

from __future__ import annotations

import argparse
import time
import tracemalloc

import numpy as np

from isphcli.cases.space3d import sphere_in_box
from isphcli.particles import FLUID, SOLID

BUDGET = 4000.0  # bytes per particle
HEAD = ("d/Δx", "fluid sites", "fluid", "wall", "sphere", "all", "arrays [MB]", "B/particle", "build peak [MB]",
        "build [s]", "fluid–sphere min/Δx", "at 4 kB/particle [GB]")


def fluid_sphere_gap(setup) -> float:
    """The least distance from a fluid particle to a sphere particle, in Δx (brute force near the sphere)."""
    c = setup.ref[0]
    r = np.c_[setup.x, setup.y, setup.z]
    fluid = r[(setup.phase == FLUID) & (np.linalg.norm(r - c, axis=1) < 0.5 * setup.diameter + 2.0 * setup.dx)]
    solid = r[setup.phase == SOLID]
    best = np.inf
    for lo in range(0, fluid.shape[0], 256):
        d2 = ((fluid[lo:lo + 256, None, :] - solid[None, :, :]) ** 2).sum(axis=2)
        best = min(best, float(d2.min()))
    return float(np.sqrt(best)) / setup.dx


def row(resolution: int) -> tuple:
    t = time.perf_counter()
    setup = sphere_in_box(resolution)
    elapsed = time.perf_counter() - t
    tracemalloc.start()  # a second build, traced (tracemalloc slows it)
    sphere_in_box(resolution)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    c = setup.counts_by_phase()
    nbytes = setup.array_bytes()
    sites = setup.counts[0] * setup.counts[1] * setup.counts[2]
    return (resolution, f"{setup.counts[0]}×{setup.counts[1]}×{setup.counts[2]} = {sites:,}", f"{c['fluid']:,}",
            f"{c['wall']:,}", f"{c['solid']:,}", f"{setup.n:,}", f"{nbytes / 1e6:.1f}", f"{nbytes / setup.n:.1f}",
            f"{peak / 1e6:.1f}", f"{elapsed:.2f}", f"{fluid_sphere_gap(setup):.3f}", f"{BUDGET * setup.n / 1e9:.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolutions", type=int, nargs="+", default=[6, 8, 10, 12])
    parser.add_argument("--markdown", action="store_true")
    args = parser.parse_args()
    rows = [row(r) for r in args.resolutions]
    if args.markdown:
        print("| " + " | ".join(HEAD) + " |")
        print("|" + "---|" * len(HEAD))
        for r in rows:
            print("| " + " | ".join(str(v) for v in r) + " |")
    else:
        print("  ".join(HEAD))
        for r in rows:
            print("  ".join(str(v) for v in r))


if __name__ == "__main__":
    main()
