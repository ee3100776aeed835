"""How well the shell fill of a sphere (``cases/sphere_fill.py``, docs/space3d_bodies.md) stands for the sphere,
at uniform density: particles, Σ V/V₀ − 1, the centroid's offset from the centre (in d), the inertia tensor's
largest entry off (2/5) M (d/2)² 𝟙 (relative), the nearest-neighbour distance (least, mean, in Δx) and the
number density n Δx³/V₀; and, with the sphere in the middle of a 3 d cube of the simple cubic lattice cut
by ``outside_sphere`` (no clearance, the 2-D rule), the lattice sites removed (in V₀/Δx³) and the least
distance from a kept site to a body particle, in Δx. A second table does the same for the fill at mid-radii
(k − ½)δ, the choice the RMS radii replace.

    python benchmarks/sphere_fill.py [--resolutions 6 8 10 15] [--markdown]
"""

from __future__ import annotations

import argparse

import numpy as np

from isphcli.cases import sphere_fill as fill

HEAD = ("d/Δx", "shells", "particles", "nΔx³/V₀", "ΣV/V₀ − 1", "centroid/d", "max|I/I₀ − 𝟙|", "nn min/Δx",
        "nn mean/Δx", "removed", "fluid gap/Δx")


def mid_radius_fill(diameter: float, dx: float):
    """The same shells and counts, each at its slab's mid-radius (k − ½)δ."""
    points, volumes = fill.sphere_shells(diameter, dx)
    shells = fill.shell_count(diameter, dx)
    delta = 0.5 * diameter / shells
    radius = np.linalg.norm(points, axis=1)
    k = np.floor(radius / delta) + 1.0
    scale = np.where(radius > 0.0, (k - 0.5) * delta / np.where(radius > 0.0, radius, 1.0), 0.0)
    return points * scale[:, None], volumes


def lattice_gap(points: np.ndarray, resolution: float) -> tuple[float, float]:
    """Removed sites over V₀/Δx³, and the least distance (Δx) from a kept site near the sphere to a body particle."""
    dx = 1.0 / resolution
    n = int(round(3.0 / dx))
    x, y, z = fill.cubic_lattice(n, n, n, dx)
    centre = np.array([1.5, 1.5, 1.5])
    keep = fill.outside_sphere(x, y, z, centre, 1.0)
    sites = np.c_[x, y, z][keep]
    near = sites[np.linalg.norm(sites - centre, axis=1) < 0.5 + 2.0 * dx]
    gap = min(float(np.sqrt(((near[:, None, :] - (points + centre)[None, lo:lo + 256, :]) ** 2).sum(2)).min())
              for lo in range(0, points.shape[0], 256))
    return (~keep).sum() * dx ** 3 / (np.pi / 6.0), gap / dx


def row(resolution: float, mid: bool = False) -> tuple[str, ...]:
    dx = 1.0 / resolution
    points, volumes = (mid_radius_fill if mid else fill.sphere_shells)(1.0, dx)
    m = fill.measure_fill(points, volumes, 1.0, dx)
    return (f"{resolution:g}", str(fill.shell_count(1.0, dx)), str(m["particles"]), f"{m['number_density']:.4f}",
            f"{m['volume_error']:.1e}", f"{m['centroid_offset']:.1e}", f"{m['inertia_error']:.2e}",
            f"{m['nn_min']:.3f}", f"{m['nn_mean']:.3f}", *(f"{g:.3f}" for g in lattice_gap(points, resolution)))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--resolutions", type=float, nargs="+", default=[6, 8, 10, 15])
    ap.add_argument("--markdown", action="store_true", help="print Markdown tables")
    args = ap.parse_args(argv)
    for title, mid in (("shells at the RMS radii (the fill)", False), ("shells at mid-radii (k − ½)δ", True)):
        print(title)
        if args.markdown:
            print("| " + " | ".join(HEAD) + " |")
            print("|" + "---|" * len(HEAD))
        else:
            print("  ".join(f"{h:>13}" for h in HEAD))
        for res in args.resolutions:
            cells = row(res, mid)
            print(("| " + " | ".join(cells) + " |") if args.markdown else "  ".join(f"{c:>13}" for c in cells))
        print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
