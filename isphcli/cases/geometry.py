"""Initial particle geometry (docs/method.md, Disc geometry and Body geometry): the fluid lattice with its wall
layers, and bodies filled with concentric rings or along the offset curves of their boundary.

Decision (docs/method.md): a disc of radius R gets N = round(R/Δx) rings at radii kδ, k = 0..N, with
δ = R/(N + ½) and round(2πk) particles on ring k. At D/Δx = 18 that is 284 particles (the paper: about
280), and the rings tile the disc's area exactly (each particle stands for δ² ≈ 0.9 Δx²), so the
discrete body has the weight and buoyancy of the real one. Fluid lattice sites inside the shape are
removed. ``ellipse_rings`` fills an ellipse with scaled ellipses, the number of rings set by its semi-major
axis (denser than the fluid across the flat sides); ``offset_fill`` along its inward offset curves at the
fluid's number density (``numerics.body_fill``).
"""

from __future__ import annotations

import math

import numpy as np


def lattice_sites(nx: int, ny: int, dx: float, pad_x: int, pad_y: int):
    """Sites ((i+½)Δx, (j+½)Δx) for i ∈ [−pad_x, nx+pad_x), j ∈ [−pad_y, ny+pad_y), with their (i, j)."""
    i = np.arange(-pad_x, nx + pad_x)
    j = np.arange(-pad_y, ny + pad_y)
    ii, jj = np.meshgrid(i, j, indexing="ij")
    ii = ii.ravel()
    jj = jj.ravel()
    return (ii + 0.5) * dx, (jj + 0.5) * dx, ii, jj


def disc_rings(radius: float, dx: float) -> tuple[np.ndarray, np.ndarray]:
    """Body-frame positions of a disc's particles: one at the centre, round(2πk) on ring k."""
    n = max(1, int(round(radius / dx)))
    delta = radius / (n + 0.5)
    xs = [0.0]
    ys = [0.0]
    for k in range(1, n + 1):
        count = int(round(2.0 * math.pi * k))
        # rings start at the top (and alternate rings half a spacing on) so that the disc is mirror
        # symmetric about its vertical axis, as the SDD set-up is
        phase = 0.5 * math.pi + (0.0 if k % 2 == 0 else math.pi / count)
        t = phase + 2.0 * math.pi * np.arange(count) / count
        xs.extend((k * delta * np.cos(t)).tolist())
        ys.extend((k * delta * np.sin(t)).tolist())
    return np.asarray(xs), np.asarray(ys)


def _ellipse_perimeter(a: float, b: float) -> float:
    h = ((a - b) / (a + b)) ** 2
    return math.pi * (a + b) * (1.0 + 3.0 * h / (10.0 + math.sqrt(4.0 - 3.0 * h)))


def ellipse_rings(semi_major: float, semi_minor: float, dx: float) -> tuple[np.ndarray, np.ndarray]:
    """Body-frame positions (major axis along x) on scaled concentric ellipses, equally spaced in arc length."""
    n = max(1, int(round(semi_major / dx)))
    xs = [0.0]
    ys = [0.0]
    for k in range(1, n + 1):
        s = k / (n + 0.5)
        a, b = semi_major * s, semi_minor * s
        count = max(6, int(round(_ellipse_perimeter(a, b) / (semi_major / (n + 0.5)))))
        # parameter values equally spaced in arc length
        t_fine = np.linspace(0.0, 2.0 * math.pi, 4096)
        ds = np.hypot(a * np.sin(t_fine), b * np.cos(t_fine))
        arc = np.concatenate(([0.0], np.cumsum(0.5 * (ds[1:] + ds[:-1]) * np.diff(t_fine))))
        offset = 0.0 if k % 2 == 0 else 0.5
        target = (np.arange(count) + offset) / count * arc[-1]
        t = np.interp(target, arc, t_fine)
        xs.extend((a * np.cos(t)).tolist())
        ys.extend((b * np.sin(t)).tolist())
    return np.asarray(xs), np.asarray(ys)


def inside_shape(x, y, center, semi_major, semi_minor, angle_rad, margin=0.0):
    """Whether points lie inside the (rotated) ellipse grown by ``margin``."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    rx = x - center[0]
    ry = y - center[1]
    bx = c * rx + s * ry
    by = -s * rx + c * ry
    a = semi_major + margin
    b = semi_minor + margin
    return (bx / a) ** 2 + (by / b) ** 2 < 1.0


# ---------------------------------------------------------------------------------- the offset fill

OFFSET_AXIS_GAP = 0.8  # in Δx: least distance of a ring's particle from the major axis, and along the axis line


def _bisect(f, lo: float, hi: float) -> float:
    """The root of f, increasing on [lo, hi] with f(lo) < 0 ≤ f(hi), to round-off."""
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if f(mid) < 0.0:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-15 * max(1.0, abs(hi)):
            break
    return hi


def _round_even(value: float) -> int:
    return max(2, 2 * int(round(0.5 * value)))


def _equal_arc(px: np.ndarray, py: np.ndarray, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points at the arc lengths ``targets`` along the dense polyline (px, py)."""
    arc = np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(px), np.diff(py)))))
    return np.interp(targets, arc, px), np.interp(targets, arc, py)


def offset_fill(semi_major: float, semi_minor: float, dx: float,
                samples: int = 8192) -> tuple[np.ndarray, np.ndarray]:
    """Body-frame positions (major axis along x) of an ellipse filled along its inward offset curves.

    Every interior point is p(t, d) = B(t) − d n(t): B(t) = (a cos t, b sin t) the boundary, n(t) its outward
    unit normal, d the depth. The normal from B(t) meets the major axis (the medial axis, |x| ≤ c²/a with
    c² = a² − b²) at depth d_max(t) = (b/a) √(b² cos² t + a² sin² t), between b²/a (the ends) and b.
    N = round(b/Δx) rings at depths d_j = (j + ½)δ, δ = b/(N + ½) (for a circle: the radii kδ of
    ``disc_rings``). Ring j is closed where d_j + g ≤ b²/a (g = OFFSET_AXIS_GAP·Δx: it clears the medial
    axis by g all round); otherwise it keeps the upper and lower branches of its offset curve that lie at
    least g from the major axis (|y| ≥ g; none where d_j > b − g). Ring j stands for the band of depths
    [jδ, (j + 1)δ], of area δ·L_j (L_j its length), and carries round(δ L_j/Δx²) particles (even on a closed
    ring, so that it is symmetric about both axes) equally spaced in arc length: one particle per Δx², the
    fluid lattice's number density.
    The rest of the area, A − Δx² Σ_j n_j, goes to a line of particles on the major axis, out to δ short of
    the innermost closed ring's crossing (a circle: the centre alone), no closer than g apart; then the holes
    left where branches end are filled (``_fill_holes``) up to round(A/Δx²) particles in all.
    """
    a, b = float(semi_major), float(semi_minor)
    n_rings = max(1, int(round(b / dx)))
    delta = b / (n_rings + 0.5)
    gap = OFFSET_AXIS_GAP * dx
    per_particle = dx * dx
    xs: list[float] = []
    ys: list[float] = []
    innermost_closed = -0.5 * delta  # depth of the innermost closed ring (none yet: the surface band's edge)
    for j in range(n_rings):
        d = (j + 0.5) * delta
        if d + gap <= b * b / a + 1e-12 * a:
            # closed: the whole offset curve, t ∈ [0, 2π), particles alternately on and between the ends
            t = np.linspace(0.0, 2.0 * math.pi, samples + 1)
            bx, by = a * np.cos(t), b * np.sin(t)
            nx, ny = b * np.cos(t), a * np.sin(t)
            nn = np.hypot(nx, ny)
            px, py = bx - d * nx / nn, by - d * ny / nn
            length = float(np.sum(np.hypot(np.diff(px), np.diff(py))))
            count = _round_even(delta * length / per_particle)
            phase = 0.0 if j % 2 == 0 else 0.5
            qx, qy = _equal_arc(px, py, (np.arange(count) + phase) / count * length)
            innermost_closed = d
        else:
            # two branches, t ∈ [t_j, π − t_j] and its mirror, where the curve is at least `gap` off the
            # major axis: y(t) = sin t (b − d a/|n(t)|) increases on [0, π/2]
            if b - d < gap:
                continue
            t0 = _bisect(lambda tt: math.sin(tt) * (b - d * a / math.hypot(b * math.cos(tt), a * math.sin(tt))) - gap,
                         0.0, 0.5 * math.pi)
            t = np.linspace(t0, math.pi - t0, samples + 1)
            bx, by = a * np.cos(t), b * np.sin(t)
            nx, ny = b * np.cos(t), a * np.sin(t)
            nn = np.hypot(nx, ny)
            px, py = bx - d * nx / nn, by - d * ny / nn
            length = float(np.sum(np.hypot(np.diff(px), np.diff(py))))
            count = max(1, int(round(delta * length / per_particle)))
            qx, qy = _equal_arc(px, py, (np.arange(count) + 0.5) / count * length)
            # the branch is mirror symmetric about the minor axis: make it exactly so, then mirror it below
            qx = 0.5 * (qx - qx[::-1])
            qy = 0.5 * (qy + qy[::-1])
            qx, qy = np.concatenate((qx, qx)), np.concatenate((qy, -qy))
        xs.extend(qx.tolist())
        ys.extend(qy.tolist())
    # the line on the major axis: out to one ring spacing short of the innermost closed ring's crossing
    end = max(0.0, a - innermost_closed - delta)
    rest = math.pi * a * b / per_particle - len(xs)
    count = max(1, int(round(rest)))
    if count > 1:
        count = min(count, 1 + int(math.floor(2.0 * end / (OFFSET_AXIS_GAP * dx) + 1e-9)))
    if count > 1:
        line = np.linspace(-end, end, count)
    else:
        line = np.zeros(1)
    line = 0.5 * (line - line[::-1])
    xs.extend(line.tolist())
    ys.extend([0.0] * line.size)
    return _fill_holes(np.asarray(xs), np.asarray(ys), a, b, dx)


OFFSET_HOLE_CLEARANCE = 0.85  # in Δx: the least distance of a hole-filling particle from the others


def _fill_holes(x: np.ndarray, y: np.ndarray, a: float, b: float, dx: float) -> tuple[np.ndarray, np.ndarray]:
    """Add particles, four mirror images at a time (two on an axis), at the points of the body farthest from
    every particle, while that distance is at least OFFSET_HOLE_CLEARANCE·Δx and the count stays within
    round(π a b/Δx²)."""
    from scipy.spatial import cKDTree

    target = int(round(math.pi * a * b / (dx * dx)))
    h = 0.125 * dx
    gx, gy = np.meshgrid(np.arange(0.0, a, h), np.arange(0.0, b, h), indexing="ij")
    gx, gy = gx.ravel(), gy.ravel()
    m = 0.5 * dx  # a particle at least about half a spacing inside the surface
    ok = (gx / max(a - m, 1e-300)) ** 2 + (gy / max(b - m, 1e-300)) ** 2 <= 1.0
    gx, gy = gx[ok], gy[ok]
    while gx.size:
        clear, _ = cKDTree(np.c_[x, y]).query(np.c_[gx, gy])
        k = int(np.argmax(clear))
        if clear[k] < OFFSET_HOLE_CLEARANCE * dx:
            break
        px, py = gx[k], gy[k]
        imgs = {(px, py), (-px, py), (px, -py), (-px, -py)}
        if x.size + len(imgs) > target:
            break
        x = np.concatenate((x, [p[0] for p in sorted(imgs)]))
        y = np.concatenate((y, [p[1] for p in sorted(imgs)]))
    return x, y
