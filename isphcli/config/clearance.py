"""Clearance of bodies by their outlines: from the walls, from each other, and particles across them.

A body is an ellipse (a disc has equal semi-axes a = b) of centre c and major-axis angle φ. Its extent along
a unit vector n is the support function h(n) = sqrt(a² (n·e₁)² + b² (n·e₂)²), e₁ = (cos φ, sin φ),
e₂ = (−sin φ, cos φ): the distance from a wall of normal n is exact in closed form. Between two convex
bodies the signed distance of their outlines is max over unit n of n·(c_i − c_j) − h_i(n) − h_j(n): the gap
of the closest points when they are apart, minus the depth of the overlap when they are not (the separating
axis theorem). One smooth function of one angle, sampled and then refined at each sampled maximum.
"""

from __future__ import annotations

import math

import numpy as np

MIN_PARTICLES_ACROSS = 4  # particles across a body's smallest dimension (its minor axis)
_SAMPLES = 720  # directions of the coarse search: a local maximum of the signed distance lies within one step
_REFINE_ITERATIONS = 80  # golden-section steps: the bracket 2 · 2π/720 shrinks below 1e-16 rad


def support(a: float, b: float, phi: float, nx, ny):
    """Extent of the centred ellipse (semi-axes a, b, major axis at φ rad) along the unit vector(s) (nx, ny)."""
    along = nx * math.cos(phi) + ny * math.sin(phi)
    across = -nx * math.sin(phi) + ny * math.cos(phi)
    return np.sqrt((a * along) ** 2 + (b * across) ** 2)


def outline_distance(ci, ai, bi, phii, cj, aj, bj, phij) -> float:
    """Signed distance between the outlines of two ellipses (centre, semi-axes, angle in rad): the gap between
    their closest points, or minus the depth of their overlap; exact for two discs."""
    dx, dy = ci[0] - cj[0], ci[1] - cj[1]
    if ai == bi and aj == bj:
        return math.hypot(dx, dy) - ai - aj

    def f(theta):
        nx, ny = np.cos(theta), np.sin(theta)
        return nx * dx + ny * dy - support(ai, bi, phii, nx, ny) - support(aj, bj, phij, nx, ny)

    step = 2.0 * math.pi / _SAMPLES
    theta = np.arange(_SAMPLES) * step
    values = f(theta)
    peaks = np.flatnonzero((values >= np.roll(values, 1)) & (values >= np.roll(values, -1)))
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    best = float(values.max())
    for k in peaks:
        lo, hi = theta[k] - step, theta[k] + step
        for _ in range(_REFINE_ITERATIONS):
            m1, m2 = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
            if f(m1) < f(m2):
                lo = m1
            else:
                hi = m2
        best = max(best, float(f(0.5 * (lo + hi))))
    return best


def _fmt(value: float) -> str:
    return f"{value:.4g}"


def _wall_problem(k: int, body, domain, dx: float) -> str | None:
    a, b = body.semi_axes
    phi = math.radians(body.angle)
    extent = {"x": float(support(a, b, phi, 1.0, 0.0)), "y": float(support(a, b, phi, 0.0, 1.0))}
    box = f"[0, {domain.width:g}] × [0, {domain.height:g}]"
    rule = (f"a body must lie inside the domain {box} and clear of the walls by at least one particle spacing, "
            f"Δx = {_fmt(dx)}")
    for axis, i, length, periodic, walls in (("x", 0, domain.width, domain.periodic_x, ("left", "right")),
                                             ("y", 1, domain.height, domain.periodic_y, ("bottom", "top"))):
        c = body.center[i]
        key = "domain.width" if axis == "x" else "domain.height"
        if periodic:
            # the body against its own periodic image, one domain length away
            own = length - 2.0 * extent[axis]
            if own < dx:
                return (f"bodies.{k} ({body.name}): its outline comes {_fmt(own)} from its own periodic image "
                        f"across {key} = {length:g} (its extent along {axis} is {_fmt(2 * extent[axis])}); the "
                        f"smallest allowed distance is one particle spacing, Δx = {_fmt(dx)}: {key} ≥ "
                        f"{_fmt(2 * extent[axis] + dx)}")
            continue
        for name, gap, position in ((walls[0], c - extent[axis], 0.0), (walls[1], length - c - extent[axis], length)):
            if gap >= dx - 1e-12 * max(1.0, length):
                continue
            where = f"{_fmt(gap)} from" if gap >= 0 else f"{_fmt(-gap)} beyond"
            lo, hi = extent[axis] + dx, length - extent[axis] - dx
            fix = (f"here, centre {axis} from {_fmt(lo)} to {_fmt(hi)}" if lo <= hi else
                   f"here no centre fits: {key} ≥ {_fmt(2 * (extent[axis] + dx))} is needed")
            return (f"bodies.{k} ({body.name}): centre {tuple(body.center)} puts its outline {where} the {name} wall "
                    f"({axis} = {position:g}); {rule}: {fix}")
    return None


def _minimum_image(ci, cj, domain):
    """``cj`` moved to its periodic image nearest ``ci``."""
    x, y = cj
    if domain.periodic_x:
        x += domain.width * round((ci[0] - x) / domain.width)
    if domain.periodic_y:
        y += domain.height * round((ci[1] - y) / domain.height)
    return x, y


def body_problems(config) -> str | None:
    """The first problem of the bodies' placement and resolution, as a message naming the keys; None if none."""
    dx = config.numerics.dx
    for k, body in enumerate(config.bodies):
        problem = _wall_problem(k, body, config.domain, dx)
        if problem:
            return problem
        a, b = body.semi_axes
        across = 2.0 * b / dx
        if across < MIN_PARTICLES_ACROSS - 1e-9:
            what = (f"diameter ({_fmt(2 * b)}" if a == b else
                    f"minor axis, its smallest dimension (diameter / aspect_ratio = {_fmt(2 * b)}")
            return (f"bodies.{k} ({body.name}): {across:.3g} particles across its {what} × numerics.resolution "
                    f"{config.numerics.resolution:g}); at least {MIN_PARTICLES_ACROSS} particles across it are "
                    f"needed: numerics.resolution ≥ {_fmt(MIN_PARTICLES_ACROSS / (2.0 * b))}")
    for i, bi in enumerate(config.bodies):
        for j in range(i + 1, len(config.bodies)):
            bj = config.bodies[j]
            cj = _minimum_image(bi.center, bj.center, config.domain)
            gap = outline_distance(bi.center, *bi.semi_axes, math.radians(bi.angle),
                                   cj, *bj.semi_axes, math.radians(bj.angle))
            if gap >= dx - 1e-12:
                continue
            pair = f"bodies.{i} ({bi.name}) and bodies.{j} ({bj.name})"
            centres = f"centre distance {_fmt(math.dist(bi.center, cj))}"
            allowed = f"the smallest allowed distance between their outlines is one particle spacing, Δx = {_fmt(dx)}"
            if gap < 0:
                return f"{pair} overlap: their outlines cross by {_fmt(-gap)} ({centres}); {allowed}"
            return f"{pair} are too close: their outlines are {_fmt(gap)} apart ({centres}); {allowed}"
    return None
