"""A sphere's particles in three dimensions (docs/space3d_bodies.md): concentric shells at even radial spacing,
each carrying points of a spherical Fibonacci (golden-spiral) set, with the fluid's simple cubic lattice cut
around it. Not yet used by a case builder.

Decision. A sphere of radius R = d/2 gets N = ⌊R/Δx + ½⌋ shells (half-integers round up), each standing for
the slab of radii [a_k, b_k] = [(k − 1)δ, kδ], δ = R/N, k = 1..N, so that the slabs tile the ball exactly.
Shell k lies at the slab's root-mean-square radius r_k = √((3/5)(b_k⁵ − a_k⁵)/(b_k³ − a_k³)) (≈ (k − ½)δ +
0.21δ/(k − ½)), not at its mid-radius (k − ½)δ: a shell at r_k carries both the slab's volume and its second
moment ∫ r² dV, so the fill's moment of inertia is exact up to the anisotropy of the points on each shell.
At mid-radii the inertia falls short by about 0.69 (δ/R)²: measured 2.8 % at d/Δx = 10, 1.1 % at 15, against
1.9e-4 and 6.5e-5 at r_k. The price is the innermost gap: r_1 = 0.775δ, r_2 = 1.630δ, 0.855δ apart (later gaps
0.95δ and up). Shell k carries n_k = round(V_k/Δx³) points, V_k the slab's volume, one per Δx³ as the
fluid lattice (≈ 4π r_k²/Δx² where δ = Δx), and each point the volume V_k/n_k, so Σ V = πd³/6 to round-off.
Successive shells are turned by the golden angle about a fixed oblique axis, so that the spirals' poles and
seams do not line up from shell to shell.
"""

from __future__ import annotations

import math

import numpy as np

GOLDEN_ANGLE = math.pi * (3.0 - math.sqrt(5.0))
# the axis each shell is turned about, by k golden angles: oblique to the lattice and to the spirals' pole axis
_SHELL_AXIS = np.array([1.0, math.sqrt(2.0), math.sqrt(3.0)]) / math.sqrt(6.0)


def shell_count(diameter: float, dx: float) -> int:
    """N = ⌊R/Δx + ½⌋ (at least one): half-integer R/Δx, every odd d/Δx, rounds up."""
    return max(1, int(math.floor(0.5 * diameter / dx + 0.5 + 1e-9)))


def fibonacci_sphere(count: int) -> np.ndarray:
    """``count`` unit vectors of the spherical Fibonacci set: heights z_i = 1 − (2i + 1)/n, equal in area,
    azimuths i times the golden angle. One point sits at the centre (the zero vector)."""
    if count == 1:
        return np.zeros((1, 3))
    i = np.arange(count)
    zz = 1.0 - (2.0 * i + 1.0) / count
    rho = np.sqrt(1.0 - zz * zz)
    t = GOLDEN_ANGLE * i
    return np.c_[rho * np.cos(t), rho * np.sin(t), zz]


def _turn(angle: float) -> np.ndarray:
    n = _SHELL_AXIS
    k = np.array([[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]])
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)


def sphere_shells(diameter: float, dx: float) -> tuple[np.ndarray, np.ndarray]:
    """Body-frame positions (n, 3) about the centre and volumes (n,) of a sphere filled with shells (module
    docstring)."""
    radius = 0.5 * diameter
    shells = shell_count(diameter, dx)
    delta = radius / shells
    points = []
    volumes = []
    for k in range(1, shells + 1):
        a, b = (k - 1) * delta, k * delta
        slab = 4.0 / 3.0 * math.pi * (b ** 3 - a ** 3)
        r = math.sqrt(0.6 * (b ** 5 - a ** 5) / (b ** 3 - a ** 3))
        count = max(1, int(round(slab / dx ** 3)))
        points.append(r * fibonacci_sphere(count) @ _turn(k * GOLDEN_ANGLE).T)
        volumes.append(np.full(count, slab / count))
    return np.vstack(points), np.concatenate(volumes)


def nearest_neighbour_distances(points: np.ndarray, chunk: int = 512) -> np.ndarray:
    """Each point's distance to its nearest other point (brute force in blocks: a body's few thousand points)."""
    n = points.shape[0]
    out = np.full(n, math.inf)
    for lo in range(0, n, chunk):
        block = points[lo:lo + chunk]
        d2 = ((block[:, None, :] - points[None, :, :]) ** 2).sum(axis=2)
        d2[np.arange(block.shape[0]), lo + np.arange(block.shape[0])] = math.inf
        out[lo:lo + chunk] = np.sqrt(d2.min(axis=1))
    return out


def measure_fill(points: np.ndarray, volumes: np.ndarray, diameter: float, dx: float,
                 centre=(0.0, 0.0, 0.0)) -> dict:
    """The fill against the exact sphere at uniform density (ρ = 1): V₀ = πd³/6, I₀ = (2/5) V₀ (d/2)² 𝟙.

    ``volume_error`` Σ V/V₀ − 1; ``centroid_offset`` |r_c − centre|/d; ``inertia`` the tensor
    Σ V_i (|r_i'|² 𝟙 − r_i' ⊗ r_i') about r_c, over I₀; ``inertia_error`` its largest entry off 𝟙;
    ``nn_min``, ``nn_mean``, ``nn_max`` the nearest-neighbour distances in Δx; ``number_density`` n Δx³/V₀.
    """
    exact_volume = math.pi * diameter ** 3 / 6.0
    exact_inertia = 0.4 * exact_volume * (0.5 * diameter) ** 2
    total = float(volumes.sum())
    centroid = (volumes[:, None] * points).sum(axis=0) / total
    r = points - centroid
    inertia = (volumes * (r * r).sum(axis=1)).sum() * np.eye(3) - np.einsum("i,ij,ik->jk", volumes, r, r)
    inertia = inertia / exact_inertia
    nn = nearest_neighbour_distances(points) / dx
    return {
        "particles": int(points.shape[0]),
        "volume_error": total / exact_volume - 1.0,
        "centroid_offset": float(np.linalg.norm(centroid - np.asarray(centre, float))) / diameter,
        "inertia": inertia,
        "inertia_error": float(np.abs(inertia - np.eye(3)).max()),
        "nn_min": float(nn.min()), "nn_mean": float(nn.mean()), "nn_max": float(nn.max()),
        "number_density": points.shape[0] * dx ** 3 / exact_volume,
    }


# ---------------------------------------------------------------------------------- the fluid around it


def cubic_lattice(nx: int, ny: int, nz: int, dx: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sites ((i+½)Δx, (j+½)Δx, (k+½)Δx) of the simple cubic lattice in the box [0, nΔx]³ (no wall layers),
    as ``cases/geometry.py::lattice_sites`` in 2-D."""
    i, j, k = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij")
    return (i.ravel() + 0.5) * dx, (j.ravel() + 0.5) * dx, (k.ravel() + 0.5) * dx


def outside_sphere(x, y, z, centre, diameter: float, clearance: float = 0.0) -> np.ndarray:
    """Which lattice sites to keep around a sphere: those not strictly inside the sphere grown by ``clearance``,
    |r − c| < d/2 + clearance. The 2-D builder (``cases/builders.py::build``) removes the sites strictly inside
    the shape with no margin (``inside_shape(..., margin=0)``), so the default clearance is 0, the same rule."""
    reach = 0.5 * diameter + clearance
    r2 = (x - centre[0]) ** 2 + (y - centre[1]) ** 2 + (z - centre[2]) ** 2
    return ~(r2 < reach * reach)
