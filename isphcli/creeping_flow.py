"""Creeping-flow references: for SDR the torque-free rotation rate of a cylinder at the centreline of plane Couette
flow; for a disc settling in creeping flow the drag of a cylinder translating along the axis of a closed box
(:func:`confined_translation_drag`, at the end of this docstring).

A circular cylinder of radius a (diameter D = 2a) is held with its centre fixed midway between two plane walls a
distance W apart that move along x at ±ΔU/2, so that the undisturbed flow is u∞ = (γ̇ y, 0) with γ̇ = ΔU/W (origin
at the cylinder's centre, walls at y = ±W/2). In Stokes flow the cylinder turns at the rate ω that makes the torque
on it vanish. The fluid's vorticity is −γ̇ and in unbounded shear ω/γ̇ = −1/2 exactly; the walls slow the rotation.
:func:`confined_rotation_rate` gives ω/γ̇ against the confinement D/W (counter-clockwise positive, so the value is
negative: the sign of ``body_omega / γ̇`` in a run of ``configs/sdr.yaml``).

Method: fundamental solutions, least squares
--------------------------------------------
Units a = 1, γ̇ = 1, μ = 1. The flow is u∞ + u′, the disturbance u′ a sum of 2-D Stokeslets,

    u′_i(x) = Σ_k G_ij(x − x_k) f_kj / (4π),    G_ij(r) = −δ_ij ln|r| + r_i r_j / |r|²,

at points x_k outside the fluid: on the circle r = ρa inside the cylinder (:data:`CYLINDER_SOURCE_RADIUS`) and on
two lines :data:`WALL_SOURCE_OFFSET` × W beyond the walls, over |x| ≤ X. Every such sum is an exact Stokes flow in
the fluid; only the boundary conditions are met approximately, at collocation points (twice as many as the sources,
on each boundary):

* walls (|x| ≤ X): u′ = 0, so that the fluid moves with the wall;
* cylinder: u∞ + u′ = ω ẑ × x, a rigid rotation about the fixed centre (by symmetry no force acts, so none is
  needed to hold it);
* torque: the Stokeslets inside the body carry its load. The disturbance stress integrated over any contour round
  the cylinder alone is −Σ f_k over the sources inside it, and its moment is −Σ x_k × f_k; the Couette stress is
  uniform and symmetric and exerts no torque, and the wall sources lie outside the contour. So the torque on the
  cylinder is T = −Σ_(k inside) x_k × f_k, and T = 0 is imposed exactly (a linear constraint on the f_k).

ω is one more unknown. The over-determined system is solved in least squares (SVD, numpy.linalg.lstsq) with each
row weighted by the square root of the boundary length its collocation point stands for (so that the sum minimised
approximates the L² norm of the boundary residual whatever the sampling on each boundary) and each column scaled to
unit norm; the torque constraint is eliminated exactly with a Householder reflection.

The disturbance of a cylinder in a channel decays along it as exp(−4.21 |x|/W) (the slowest Papkovich–Fadle mode of
this flow's symmetry), so walls cut at X = 6 W leave ω unchanged to round-off. Two checks of that: ω does not move
when X grows by half, and it equals, to ~1e-13, the rate of a row of cylinders spaced L = 8 W apart computed with
periodic Stokeslets, whose walls are enforced over a whole period with no ends (``period_over_width``). The periodic
box of ``configs/sdr.yaml``, L = 2 W, turns faster than the single cylinder by 3e-4 (relative) at D/W = 0.25.

The flow has two mirror symmetries: u_x is even in x and odd in y, u_y odd in x and even in y. Each source in the
quarter x > 0, y > 0 comes with its three mirror images, the force (f_x, f_y) at (x, y) mirrored to (f_x, −f_y) at
(−x, y), (−f_x, f_y) at (x, −y) and (−f_x, −f_y) at (−x, −y), and collocation is in that quarter only: the system is
16 times smaller and its least-squares solution the same. The images also make the total force of the sources
vanish, so the logarithmic far fields of the Stokeslets cancel.

Accuracy (default resolution; tests/test_creeping_flow.py, benchmarks/creeping_flow_table.py)
-------------------------------------------------------------------------------------------------
* Unbounded: ω/γ̇ = −1/2 to round-off, and the torque on a cylinder turning at ω is −4πμa²(ω + γ̇/2) to round-off.
* 0.05 ≤ D/W ≤ 0.6: ω/γ̇ changes by < 1e-12 (relative) when the sources on the cylinder and on the walls are
  doubled or the walls lengthened by half. Between collocation points the velocity misses the boundary's by
  < 1e-10 γ̇a on the cylinder and < 2e-7 ΔU/2 on the walls (largest at the walls' cut ends, where the true
  disturbance has fallen to ~1e-11 of its size near the cylinder).
* Small confinement: ω/γ̇ = −1/2 + K (D/W)² + O((D/W)⁴), and K fitted to these values agrees to 1e-8 with the
  first-reflection coefficient :func:`small_confinement_coefficient` (K = 0.27350…), found by a different route
  (a Fourier integral for the walls' reflection of the cylinder's stresslet).

Translation in a closed box
---------------------------
:func:`confined_translation_drag`: the cylinder moves at U along the centreline of a closed box of width W, midway
between its ends, all walls at rest. The same Stokeslets, on the same source circle and lines beyond the side walls
and the end walls, with the mirror symmetry of this flow (u_x even in x and y, u_y odd in both). Its drag at D/W =
0.05–0.25 in a box 4 W long is within 3.3e-5 of Faxén's series for an unbounded channel
(:func:`faxen_translation_drag`), and does not move (< 1e-10) when the sources are doubled or the box lengthened by
half; ends one width from the cylinder add 1.6e-6 of the drag at D/W = 1/8.

Only numpy (and threadpoolctl, where installed, to keep BLAS on one thread); a call at the default resolution takes
a few hundredths of a second.
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass

import numpy as np

try:
    from threadpoolctl import threadpool_limits
except ImportError:  # numpy alone gives the same numbers
    threadpool_limits = None

CYLINDER_SOURCE_RADIUS = 0.6
"""ρ: the cylinder's sources lie on r = ρa. The continuation of the confined disturbance into the cylinder is
singular only near its centre (images of the wall images, r ≲ a·(D/W)/2 ≤ 0.3a for D/W ≤ 0.6). The velocity between
collocation points misses the boundary's by about ρ^N for N sources (a discrete ring's ripple): ~1e-14 at N = 64."""

WALL_SOURCE_OFFSET = 0.25
"""Distance of the wall sources beyond each wall, in channel widths W. The continuation of the disturbance across a
wall is first singular about W/2 beyond it (the cylinder's mirror image), so the lines lie well inside that; a line
of sources spaced h at a distance δ leaves a ripple ~exp(−2πδ/h) between collocation points (~1e-22 at the default
32 sources per width), and a larger δ only makes the columns more nearly dependent."""

COLLOCATION_PER_SOURCE = 2

DEFAULT_CYLINDER_SOURCES = 64
DEFAULT_WALL_SOURCES_PER_WIDTH = 32
DEFAULT_WALL_HALF_LENGTH = 6.0

# Mirror images of a source at (x, y) > 0: position signs (s_x, s_y); the image's force is (s_y f_x, s_x f_y).
_MIRRORS = ((1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0))


@dataclass(frozen=True)
class StokesSolution:
    """One least-squares solution, in units a = γ̇ = μ = 1. ``width`` is W (None: unbounded shear); ``period`` the
    spacing L of a periodic row of cylinders (None: one cylinder, walls over |x| ≤ ``wall_half_length``).

    ``sources`` and ``forces`` are all the Stokeslets, mirror images included, the cylinder's first
    (``cylinder_sources`` of them); with a period, each stands for its periodic row. ``torque`` is the torque on the
    cylinder, −Σ x_k × f_k over its sources (round-off when ω is free).
    """

    width: float | None
    period: float | None
    wall_half_length: float
    rotation_rate: float
    torque: float
    sources: np.ndarray
    forces: np.ndarray
    cylinder_sources: int
    cylinder_collocation: int
    wall_collocation_spacing: float
    condition_number: float

    @property
    def wall_speed(self) -> float:
        """ΔU/2 = γ̇W/2, the walls' speed (inf for unbounded shear)."""
        return math.inf if self.width is None else 0.5 * self.width

    def disturbance_velocity(self, points: np.ndarray) -> np.ndarray:
        """u′ at ``points`` (shape (m, 2)), shape (m, 2)."""
        gxx, gxy, gyy = _stokeslet(np.asarray(points, dtype=float), self.sources, self.period)
        fx, fy = self.forces[:, 0], self.forces[:, 1]
        return np.stack([gxx @ fx + gxy @ fy, gxy @ fx + gyy @ fy], axis=1)

    def velocity(self, points: np.ndarray) -> np.ndarray:
        """u∞ + u′ at ``points`` (shape (m, 2)), shape (m, 2)."""
        points = np.asarray(points, dtype=float)
        u = self.disturbance_velocity(points)
        u[:, 0] += points[:, 1]
        return u

    def boundary_residual(self) -> tuple[float, float]:
        """Largest velocity error |u − u_boundary| (in γ̇a) on the cylinder and on the walls (0 unbounded), sampled
        midway between neighbouring collocation points all round the cylinder and along both walls over |x| ≤ X
        (a whole period for a periodic row), mirror images included."""
        n = 4 * self.cylinder_collocation
        theta = 2.0 * np.pi * np.arange(n) / n
        rim = np.stack([np.cos(theta), np.sin(theta)], axis=1)
        rigid = self.rotation_rate * np.stack([-rim[:, 1], rim[:, 0]], axis=1)
        cylinder = float(np.max(np.hypot(*(self.velocity(rim) - rigid).T)))
        if self.width is None:
            return cylinder, 0.0
        steps = int(round(self.wall_half_length / self.wall_collocation_spacing))
        x = self.wall_collocation_spacing * np.arange(-steps, steps + 1)
        walls = 0.0
        for side in (1.0, -1.0):
            line = np.stack([x, np.full_like(x, side * 0.5 * self.width)], axis=1)
            error = self.velocity(line) - np.array([side * 0.5 * self.width, 0.0])
            walls = max(walls, float(np.max(np.hypot(*error.T))))
        return cylinder, walls


def confined_rotation_rate(diameter_over_width: float, *, cylinder_sources: int = DEFAULT_CYLINDER_SOURCES,
                           wall_sources_per_width: int = DEFAULT_WALL_SOURCES_PER_WIDTH,
                           wall_half_length: float = DEFAULT_WALL_HALF_LENGTH,
                           period_over_width: float | None = None) -> float:
    """ω/γ̇ of a torque-free cylinder at the centreline of plane Couette flow in Stokes flow (−1/2 unbounded).

    ``cylinder_sources``: Stokeslets on the cylinder's source circle (a multiple of 4); ``wall_sources_per_width``:
    Stokeslets per channel width W along each wall; ``wall_half_length``: the walls' half-length X in widths W;
    ``period_over_width``: L/W for a row of cylinders spaced L along the channel (a periodic domain of length L),
    in place of one cylinder and walls cut at ±X (``wall_half_length`` is then unused).
    """
    return solve(diameter_over_width, cylinder_sources=cylinder_sources,
                 wall_sources_per_width=wall_sources_per_width, wall_half_length=wall_half_length,
                 period_over_width=period_over_width).rotation_rate


def unbounded_rotation_rate(*, cylinder_sources: int = DEFAULT_CYLINDER_SOURCES) -> float:
    """ω/γ̇ by the same method without walls: −1/2 to round-off (a check of the method, not a new number)."""
    return solve(None, cylinder_sources=cylinder_sources).rotation_rate


def solve(diameter_over_width: float | None, *, rotation_rate: float | None = None,
          cylinder_sources: int = DEFAULT_CYLINDER_SOURCES,
          wall_sources_per_width: int = DEFAULT_WALL_SOURCES_PER_WIDTH,
          wall_half_length: float = DEFAULT_WALL_HALF_LENGTH,
          period_over_width: float | None = None) -> StokesSolution:
    """The least-squares solution at confinement D/W (None: unbounded shear); arguments as
    :func:`confined_rotation_rate`.

    ``rotation_rate`` None: the cylinder turns freely (zero torque, ω an unknown); a number: it turns at that ω/γ̇,
    and the solution's ``torque`` is the torque this takes (in μγ̇a²): the resistance form of the same problem.
    """
    if cylinder_sources % 4 or cylinder_sources < 4:
        raise ValueError(f"cylinder_sources must be a positive multiple of 4, got {cylinder_sources}")
    if diameter_over_width is not None and not 0.0 < diameter_over_width < 1.0:
        raise ValueError(f"D/W must lie in (0, 1), got {diameter_over_width}")
    if period_over_width is not None and (diameter_over_width is None or period_over_width <= diameter_over_width):
        raise ValueError("a period needs walls and must exceed D/W (cylinders apart)")

    # Quarter-plane sources and collocation points; the mirror images supply the rest.
    n_cyl, cyl_sources, m_cyl, cyl_points, cyl_weight = _cylinder_quarter(cylinder_sources)

    width = period = None
    half_length, spacing = 0.0, math.inf
    sources, points, weights = cyl_sources, cyl_points, np.full(m_cyl, cyl_weight)
    if diameter_over_width is not None:
        width = 2.0 / diameter_over_width
        if period_over_width is None:
            half_length = wall_half_length * width
        else:
            period = period_over_width * width
            half_length = 0.5 * period
        # The spacing is rounded so that the sources tile [0, X] (with a period: half a period) exactly.
        n_wall = max(1, int(round(half_length * wall_sources_per_width / width)))
        source_spacing = half_length / n_wall
        xs = (np.arange(n_wall) + 0.5) * source_spacing
        wall_sources = np.stack([xs, np.full(n_wall, (0.5 + WALL_SOURCE_OFFSET) * width)], axis=1)
        spacing = source_spacing / COLLOCATION_PER_SOURCE
        xc = (np.arange(COLLOCATION_PER_SOURCE * n_wall) + 0.5) * spacing
        wall_points = np.stack([xc, np.full(xc.size, 0.5 * width)], axis=1)
        sources = np.vstack([cyl_sources, wall_sources])
        points = np.vstack([cyl_points, wall_points])
        weights = np.concatenate([weights, np.full(xc.size, math.sqrt(spacing))])

    # Rows (u_x, u_y) per collocation point, columns (f_x, f_y) per quarter-plane source.
    matrix = _symmetric_stokeslet_matrix(points, sources, period)
    rhs = np.zeros(2 * len(points))
    on_cylinder = slice(0, 2 * m_cyl)
    rhs[on_cylinder][0::2] = -cyl_points[:, 1]  # u′ = ω ẑ × x − u∞ on the cylinder, 0 on the walls
    # Σ x_k × f_k over the cylinder's sources and their mirror images (all four contribute alike).
    moment = np.zeros(matrix.shape[1])
    moment[0:2 * n_cyl:2] = -4.0 * cyl_sources[:, 1]
    moment[1:2 * n_cyl:2] = 4.0 * cyl_sources[:, 0]
    if rotation_rate is None:
        spin = np.zeros(2 * len(points))
        spin[on_cylinder][0::2] = cyl_points[:, 1]  # −ẑ × x: the unknown ω taken to the left-hand side
        spin[on_cylinder][1::2] = -cyl_points[:, 0]
        matrix = np.column_stack([matrix, spin])
        moment = np.append(moment, 0.0)
    else:
        rhs[on_cylinder][0::2] -= rotation_rate * cyl_points[:, 1]
        rhs[on_cylinder][1::2] += rotation_rate * cyl_points[:, 0]

    row_weight = np.repeat(weights, 2)
    matrix = matrix * row_weight[:, None]
    rhs = rhs * row_weight
    column_norm = np.linalg.norm(matrix, axis=0)
    matrix = matrix / column_norm
    with _one_blas_thread():
        if rotation_rate is None:
            unknowns, singular = _least_squares_with_constraint(matrix, rhs, moment / column_norm)
        else:
            unknowns, _, _, singular = np.linalg.lstsq(matrix, rhs, rcond=None)
    unknowns = unknowns / column_norm

    forces = unknowns[:2 * len(sources)]
    all_sources, all_forces = _mirror(sources, forces.reshape(-1, 2), n_cyl)
    return StokesSolution(width=width, period=period, wall_half_length=half_length,
                          rotation_rate=float(unknowns[-1]) if rotation_rate is None else float(rotation_rate),
                          torque=-float(moment[:forces.size] @ forces), sources=all_sources, forces=all_forces,
                          cylinder_sources=cylinder_sources, cylinder_collocation=m_cyl,
                          wall_collocation_spacing=spacing, condition_number=float(singular[0] / singular[-1]))


FAXEN_COEFFICIENTS = (-0.9157, 1.7244, -1.7302, 2.4056, -4.5913)
"""Faxén's series for a cylinder translating midway between two plane walls (as quoted by Happel & Brenner, *Low
Reynolds number hydrodynamics*, 1983): F/(μU) = 4π / (ln(1/k) + c₀ + c₁k² + c₂k⁴ + c₃k⁶ + c₄k⁸), k = D/W."""


def faxen_translation_drag(diameter_over_width: float) -> float:
    """F/(μU) of a cylinder translating along the centreline of a channel of width W (walls at rest, fluid at rest
    far along it), from Faxén's series; accurate for small D/W (its last term is 1e-5 of the sum at D/W = 0.25)."""
    k = diameter_over_width
    c0, *rest = FAXEN_COEFFICIENTS
    return 4.0 * math.pi / (math.log(1.0 / k) + c0 + sum(c * k ** (2 * (n + 1)) for n, c in enumerate(rest)))


DEFAULT_BOX_HALF_LENGTH = 2.0


def confined_translation_drag(diameter_over_width: float, *, box_half_length: float = DEFAULT_BOX_HALF_LENGTH,
                              cylinder_sources: int = DEFAULT_CYLINDER_SOURCES,
                              wall_sources_per_width: int = DEFAULT_WALL_SOURCES_PER_WIDTH) -> float:
    """F/(μU) of a cylinder translating at U along the centreline of a closed rectangular box of width W and length
    2 ``box_half_length`` W, midway between its ends, all walls at rest, in Stokes flow: the drag of a disc settling
    on the axis of ``configs/sdd.yaml``'s box (centred), whose terminal speed in creeping flow is
    (ρ_s − ρ_f) g A / (μ F/(μU))).

    Units a = U = μ = 1; the same fundamental solutions as :func:`solve`, with sources beyond the two side walls
    and the two end walls. The flow is u = (1, 0) on the cylinder and 0 on the walls, even in x and y along the
    box (u_x) and odd in both across it (u_y), so a source's mirror images at (±x, ±y) carry (f_x, ±f_y). The drag
    is the total force of the cylinder's sources, Σ f_x: the force the cylinder exerts on the fluid. The disturbance
    decays along the box as exp(−4.21 |x|/W), so at the default half-length 2 W the ends change the drag by less
    than 1e-4 against an unbounded channel, whose drag is Faxén's series (:func:`faxen_translation_drag`;
    tests/test_creeping_flow.py).
    """
    if cylinder_sources % 4 or cylinder_sources < 4:
        raise ValueError(f"cylinder_sources must be a positive multiple of 4, got {cylinder_sources}")
    if not 0.0 < diameter_over_width < 1.0:
        raise ValueError(f"D/W must lie in (0, 1), got {diameter_over_width}")
    if box_half_length * 2.0 <= diameter_over_width:
        raise ValueError("the box must be longer than the cylinder")
    n_cyl, cyl_sources, m_cyl, cyl_points, cyl_weight = _cylinder_quarter(cylinder_sources)
    width = 2.0 / diameter_over_width
    half_length = box_half_length * width
    offset = WALL_SOURCE_OFFSET * width

    def wall(length, place):
        """Sources (beyond the wall by ``offset``) and collocation points along one quarter-plane wall."""
        n = max(1, int(round(length * wall_sources_per_width / width)))
        s = (np.arange(n) + 0.5) * (length / n)
        c = (np.arange(COLLOCATION_PER_SOURCE * n) + 0.5) * (length / n / COLLOCATION_PER_SOURCE)
        return place(s, offset), place(c, 0.0), math.sqrt(length / n / COLLOCATION_PER_SOURCE), c.size

    side = wall(half_length + offset, lambda t, d: np.stack([t, np.full(t.size, 0.5 * width + d)], axis=1))
    end = wall(0.5 * width + offset, lambda t, d: np.stack([np.full(t.size, half_length + d), t], axis=1))
    keep_side = side[1][:, 0] <= half_length  # collocation on the walls themselves, not their continuation
    keep_end = end[1][:, 1] <= 0.5 * width
    sources = np.vstack([cyl_sources, side[0], end[0]])
    points = np.vstack([cyl_points, side[1][keep_side], end[1][keep_end]])
    weights = np.concatenate([np.full(m_cyl, cyl_weight), np.full(keep_side.sum(), side[2]),
                              np.full(keep_end.sum(), end[2])])

    matrix = np.zeros((2 * len(points), 2 * len(sources)))
    for sx, sy in _MIRRORS:
        gxx, gxy, gyy = _stokeslet(points, sources * np.array([sx, sy]), None)
        matrix[0::2, 0::2] += gxx
        matrix[1::2, 0::2] += gxy
        matrix[0::2, 1::2] += sx * sy * gxy
        matrix[1::2, 1::2] += sx * sy * gyy
    rhs = np.zeros(2 * len(points))
    rhs[0:2 * m_cyl:2] = 1.0
    row_weight = np.repeat(weights, 2)
    matrix = matrix * row_weight[:, None]
    rhs = rhs * row_weight
    column_norm = np.linalg.norm(matrix, axis=0)
    with _one_blas_thread():
        unknowns, _, _, _ = np.linalg.lstsq(matrix / column_norm, rhs, rcond=None)
    forces = (unknowns / column_norm).reshape(-1, 2)
    return float(4.0 * forces[:n_cyl, 0].sum())


def small_confinement_coefficient(quadrature_points: int = 200) -> float:
    """K in ω/γ̇ = −1/2 + K (D/W)² + O((D/W)⁴): the walls' first reflection of the cylinder's stresslet.

    In unbounded shear the cylinder turns with the fluid and feels only the strain (E_xy = γ̇/2); its disturbance is
    ψ′ = γ̇a²/2 · (1 − a²/2r²) cos 2θ (stream function: u = ∂ψ/∂y, v = −∂ψ/∂x), whose far part ψ_S = γ̇a²/2 · cos 2θ
    (a stresslet) does not vanish on the walls y = ±h = ±W/2. The reflected flow ψ_R, biharmonic in the strip with
    ψ_R = −ψ_S (up to a constant) and ∂ψ_R/∂y = −∂ψ_S/∂y on the walls, is a cosine transform in x of
    A(k) cosh ky + B(k) ky sinh ky; its vorticity at the centre is −∫ 2k²B dk, and a torque-free cylinder turns at
    half the vorticity of a regular ambient Stokes flow at its centre (2-D Faxén law; the vorticity is harmonic).
    With t = kh,

        K = −∫_0^∞ e^{−t} t [(1 − t) cosh t − t sinh t] / (sinh t cosh t + t) dt = 0.27350037935…

    (the a⁴/r² part of ψ′ and the reflected strain enter at O((D/W)⁴)). The integrand falls as t² e^{−2t}, so
    Gauss–Legendre on [0, 40] gives K to round-off.
    """
    nodes, weights = np.polynomial.legendre.leggauss(quadrature_points)
    t = 20.0 * (nodes + 1.0)
    integrand = np.exp(-t) * t * ((1.0 - t) * np.cosh(t) - t * np.sinh(t)) / (np.sinh(t) * np.cosh(t) + t)
    return float(-20.0 * np.sum(weights * integrand))


def _cylinder_quarter(cylinder_sources: int):
    """The cylinder's sources (on r = ρa) and collocation points (on r = a) in the quarter x, y > 0, and the
    collocation weight √(arc per point): (n sources, sources, m points, points, weight)."""
    n = cylinder_sources // 4
    theta = (np.arange(n) + 0.5) * (0.5 * np.pi / n)
    sources = CYLINDER_SOURCE_RADIUS * np.stack([np.cos(theta), np.sin(theta)], axis=1)
    m = COLLOCATION_PER_SOURCE * n
    theta = (np.arange(m) + 0.5) * (0.5 * np.pi / m)
    points = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    return n, sources, m, points, math.sqrt(0.5 * np.pi / m)


def _stokeslet(points: np.ndarray, sources: np.ndarray, period: float | None = None):
    """G_xx, G_xy, G_yy / 4π, each (len(points), len(sources)); with a period, summed over the periodic row.

    Writing G_xx = −ln r + 1 − y ∂_y ln r, G_xy = y ∂_x ln r, G_yy = −ln r + y ∂_y ln r, the row sum replaces ln r by
    A = ½ ln[2 cosh ky − 2 cos kx] (k = 2π/L) up to constants; the constants drop out because the mirror images
    make the sources' total force zero.
    """
    rx = points[:, 0:1] - sources[None, :, 0]
    ry = points[:, 1:2] - sources[None, :, 1]
    scale = 1.0 / (4.0 * np.pi)
    if period is None:
        r2 = rx * rx + ry * ry
        log_r = 0.5 * np.log(r2)
        return scale * (rx * rx / r2 - log_r), scale * (rx * ry / r2), scale * (ry * ry / r2 - log_r)
    k = 2.0 * np.pi / period
    # cosh ky − cos kx written without the cancellation near the sources
    half = 2.0 * (np.sinh(0.5 * k * ry) ** 2 + np.sin(0.5 * k * rx) ** 2)
    a = 0.5 * np.log(2.0 * half)
    a_x = 0.5 * k * np.sin(k * rx) / half
    a_y = 0.5 * k * np.sinh(k * ry) / half
    return scale * (-a - ry * a_y), scale * (ry * a_x), scale * (ry * a_y - a)


def _symmetric_stokeslet_matrix(points: np.ndarray, sources: np.ndarray, period: float | None) -> np.ndarray:
    """Velocity at ``points`` (rows u_x, u_y interleaved) of unit forces (columns f_x, f_y interleaved) at ``sources``
    together with their mirror images."""
    matrix = np.zeros((2 * len(points), 2 * len(sources)))
    for sx, sy in _MIRRORS:
        gxx, gxy, gyy = _stokeslet(points, sources * np.array([sx, sy]), period)
        matrix[0::2, 0::2] += sy * gxx
        matrix[1::2, 0::2] += sy * gxy
        matrix[0::2, 1::2] += sx * gxy
        matrix[1::2, 1::2] += sx * gyy
    return matrix


def _mirror(sources: np.ndarray, forces: np.ndarray, n_cylinder: int) -> tuple[np.ndarray, np.ndarray]:
    """All Stokeslets from the quarter-plane ones, the cylinder's first."""
    positions, strengths = [], []
    for part in (slice(0, n_cylinder), slice(n_cylinder, None)):
        for sx, sy in _MIRRORS:
            positions.append(sources[part] * np.array([sx, sy]))
            strengths.append(forces[part] * np.array([sy, sx]))
    return np.vstack(positions), np.vstack(strengths)


def _least_squares_with_constraint(matrix: np.ndarray, rhs: np.ndarray, constraint: np.ndarray):
    """min |matrix z − rhs| subject to constraint · z = 0; also the singular values of the reduced matrix.

    A Householder reflection H maps ``constraint`` onto one coordinate axis; with z = H y the constraint says that
    coordinate of y is 0, and the rest is an ordinary least-squares problem.
    """
    pivot = int(np.argmax(np.abs(constraint)))
    v = constraint.copy()
    v[pivot] += math.copysign(float(np.linalg.norm(constraint)), constraint[pivot])
    beta = 2.0 / float(v @ v)
    reflected = matrix - np.outer(matrix @ v, beta * v)
    keep = np.arange(matrix.shape[1]) != pivot
    y = np.zeros(matrix.shape[1])
    y[keep], _, _, singular = np.linalg.lstsq(reflected[:, keep], rhs, rcond=None)
    return y - v * (beta * float(v @ y)), singular


def _one_blas_thread():
    # A least-squares problem of a few hundred unknowns gains nothing from BLAS threads, and on a loaded 2-core
    # machine two of them made a 0.03 s solve take 2–10 s.
    return threadpool_limits(1, user_api="blas") if threadpool_limits is not None else contextlib.nullcontext()
