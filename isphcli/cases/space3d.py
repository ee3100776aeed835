"""The 3-D particle set-up of one sphere in a closed box, as arrays: the ten Cate box (ten Cate et al. 2002,
``studies/comparisons/ten_cate.py``, docs/space3d_reference.md) in units of the sphere's diameter (issue #37,
item 3, groundwork; docs/space3d.md, The ten Cate set-up).

The 3-D time step (``step/space3d``) runs it; ``setup_from_config`` builds it from a 3-D case config
(``domain.depth`` set: docs/cases.md, ten Cate). ``closed_box`` is the same box without a body;
``periodic_cube`` a cube of fluid periodic along every axis, no walls and no body (the decaying Beltrami flow of
tests/step3d/test_beltrami.py: the step's stages run on it as they are).

What it builds, as ``cases/builders.py::build`` builds the 2-D ``Setup``:

- the fluid's simple cubic lattice, ((i+½)Δx, (j+½)Δx, (k+½)Δx), n_a = round(L_a/Δx) sites along each axis, and
  ``layers`` wall layers behind every one of its six planes (``space3d/walls.py::walled_lattice``; default
  ⌈3h/Δx⌉, the 2-D ``numerics.layers``, 3 at h = Δx), the box reaching (layers + 1)Δx past the planes;
- the sphere's shells (``cases/sphere_fill.py::sphere_shells``) about its centre;
- the fluid sites strictly inside the sphere removed, no margin (``outside_sphere``, the 2-D rule
  ``inside_shape(..., margin=0)``); wall sites are never removed.

Decision: the fluid box is the lattice's, n_a Δx, which is the paper's box (100/15, 100/15, 160/15 d) only where
L_a/Δx is an integer (d/Δx = 6, 12, …); elsewhere it is off by at most Δx/2 (d/Δx = 8: 53 × 53 × 85 sites,
6.625 × 6.625 × 10.625 d). The sphere's centre sits in the middle of the fluid box across (n_x Δx/2, n_y Δx/2)
so that the set-up keeps the box's mirror symmetries, and at the paper's height, 127.5/15 = 8.5 d above the
bottom plane (the gap below it 8 d). ``box_size`` holds the paper's box, ``fluid_box`` the built one.

The arrays are SoA: fluid particles first (the lattice's order, walls interleaved as ``walled_lattice`` gives
them), then the sphere's. Phase codes are the 2-D ones (``particles.FLUID``, ``WALL``, ``SOLID``); the body is in
the CSR of ``sph/rigid.py`` (``body_start``, ``body_particles``) with its reference point (the centre) in
``ref`` (bodies × 3) and each particle's body-frame offset (zero off the body) for ``space3d/rigid.py::place_rigid``.
``volume`` is Δx³ at lattice particles and the fill's V_k/n_k at the sphere's, so Σ over the sphere is πd³/6.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..particles import FLUID, SOLID, WALL
from ..sph.space3d.kernels import QUINTIC_SUPPORT
from ..sph.space3d.neighbors import Box3
from ..sph.space3d.walls import walled_lattice
from .sphere_fill import outside_sphere, sphere_shells

# ten Cate et al. (2002) in units of d = 15 mm (the same numbers as ``studies/comparisons/ten_cate.py``, which a
# support module may not import; tests/cases/test_space3d.py checks that they agree)
TEN_CATE_BOX = (100.0 / 15.0, 100.0 / 15.0, 160.0 / 15.0)  # width, depth, height (gravity along z)
TEN_CATE_CENTRE_HEIGHT = 127.5 / 15.0  # the sphere's centre above the bottom at release


@dataclass(frozen=True)
class Setup3:
    """A sphere in a closed box as particle arrays (module docstring), or a box of fluid alone, closed or
    periodic. Lengths in the sphere's diameter."""

    x: np.ndarray  # float64, all particles: fluid and wall lattice first, then the sphere
    y: np.ndarray
    z: np.ndarray
    phase: np.ndarray  # int8: FLUID, WALL, SOLID (particles.py)
    body: np.ndarray  # int32: body index, −1 off the bodies
    volume: np.ndarray  # float64: Δx³ on the lattice, the fill's V_k/n_k on the sphere
    offset_x: np.ndarray  # body-frame offset from the body's reference point (0 off the bodies)
    offset_y: np.ndarray
    offset_z: np.ndarray
    wall_axis: np.ndarray  # int8: the axis (0, 1, 2) normal to the wall plane a wall particle lies behind, −1 off walls
    wall_plane: np.ndarray  # float64: that plane's position (0 off walls)
    body_start: np.ndarray  # int64 (bodies + 1,): CSR of the bodies' particles
    body_particles: np.ndarray  # int64
    ref: np.ndarray  # float64 (bodies, 3): each body's reference point, the sphere's centre
    diameter: float
    box: Box3
    dx: float
    h: float
    layers: int
    counts: tuple[int, int, int]  # fluid lattice sites per axis (before the cut)
    box_size: tuple[float, float, float]  # the box asked for
    fluid_box: tuple[float, float, float]  # the box built, counts × Δx
    walls: tuple[tuple[int, float], ...]  # (axis, position) of each of the six wall planes

    @property
    def n(self) -> int:
        return int(self.x.shape[0])

    def counts_by_phase(self) -> dict[str, int]:
        return {"fluid": int(np.sum(self.phase == FLUID)), "wall": int(np.sum(self.phase == WALL)),
                "solid": int(np.sum(self.phase == SOLID))}

    def array_bytes(self) -> int:
        """Bytes held by the per-particle and per-body arrays."""
        return sum(a.nbytes for a in (self.x, self.y, self.z, self.phase, self.body, self.volume, self.offset_x,
                                      self.offset_y, self.offset_z, self.wall_axis, self.wall_plane,
                                      self.body_start, self.body_particles, self.ref))


def sphere_in_box(resolution: float, box_size=TEN_CATE_BOX, centre_height: float = TEN_CATE_CENTRE_HEIGHT,
                  h_ratio: float = 1.0, layers: int | None = None, diameter: float = 1.0,
                  across=(0.5, 0.5)) -> Setup3:
    """The set-up of a sphere of ``diameter`` in a closed box of ``box_size`` at d/Δx = ``resolution``: its
    centre at the fractions ``across`` of the fluid box's width and depth (default its middle) and
    ``centre_height`` above its bottom (module docstring). ``layers`` of wall particles, default ⌈3h/Δx⌉ with
    h = ``h_ratio`` Δx (the 2-D ``numerics.layers``)."""
    dx = diameter / float(resolution)
    h = h_ratio * dx
    if layers is None:
        layers = int(math.ceil(QUINTIC_SUPPORT * h_ratio - 1e-9))
    counts = tuple(max(1, int(round(length / dx))) for length in box_size)
    fluid_box = tuple(c * dx for c in counts)
    centre = np.array([across[0] * fluid_box[0], across[1] * fluid_box[1], float(centre_height)])
    radius = 0.5 * diameter
    if np.any(centre - radius < 0.0) or np.any(centre + radius > np.asarray(fluid_box)):
        raise ValueError(f"the sphere at {centre.tolist()} (d = {diameter}) does not fit in the box {fluid_box}")

    lattice = walled_lattice(counts, dx, layers)
    keep = lattice.is_wall | outside_sphere(lattice.x, lattice.y, lattice.z, centre, diameter)
    x, y, z = lattice.x[keep], lattice.y[keep], lattice.z[keep]
    wall_axis = lattice.wall_axis[keep]
    wall_plane = lattice.wall_plane[keep]
    n_plain = x.shape[0]

    points, body_volume = sphere_shells(diameter, dx)
    n_body = points.shape[0]
    zeros = np.zeros(n_plain)
    x = np.concatenate([x, centre[0] + points[:, 0]])
    y = np.concatenate([y, centre[1] + points[:, 1]])
    z = np.concatenate([z, centre[2] + points[:, 2]])
    phase = np.concatenate([np.where(wall_axis >= 0, WALL, FLUID).astype(np.int8), np.full(n_body, SOLID, np.int8)])
    body = np.concatenate([np.full(n_plain, -1, np.int32), np.zeros(n_body, np.int32)])
    volume = np.concatenate([np.full(n_plain, dx ** 3), body_volume])
    walls = tuple((a, p) for a in range(3) for p in (0.0, fluid_box[a]))
    return Setup3(
        x=np.ascontiguousarray(x, np.float64), y=np.ascontiguousarray(y, np.float64),
        z=np.ascontiguousarray(z, np.float64), phase=phase, body=body, volume=np.ascontiguousarray(volume),
        offset_x=np.concatenate([zeros, points[:, 0]]), offset_y=np.concatenate([zeros, points[:, 1]]),
        offset_z=np.concatenate([zeros, points[:, 2]]),
        wall_axis=np.concatenate([wall_axis, np.full(n_body, -1, np.int8)]),
        wall_plane=np.concatenate([wall_plane, np.zeros(n_body)]),
        body_start=np.array([0, n_body], np.int64),
        body_particles=np.arange(n_plain, n_plain + n_body, dtype=np.int64),
        ref=centre[None, :].copy(), diameter=float(diameter), box=lattice.box, dx=dx, h=h, layers=int(layers),
        counts=counts, box_size=tuple(float(b) for b in box_size), fluid_box=fluid_box, walls=walls,
    )


def closed_box(resolution: float, box_size, h_ratio: float = 1.0, layers: int | None = None,
               diameter: float = 1.0) -> Setup3:
    """A closed box of fluid with no body, as ``sphere_in_box`` builds it (same lattice, walls and units, Δx =
    ``diameter``/``resolution``): the hydrostatic box of the 3-D step's tests."""
    dx = diameter / float(resolution)
    h = h_ratio * dx
    if layers is None:
        layers = int(math.ceil(QUINTIC_SUPPORT * h_ratio - 1e-9))
    counts = tuple(max(1, int(round(length / dx))) for length in box_size)
    fluid_box = tuple(c * dx for c in counts)
    lattice = walled_lattice(counts, dx, layers)
    n = lattice.n
    zeros = np.zeros(n)
    return Setup3(
        x=lattice.x, y=lattice.y, z=lattice.z, phase=np.where(lattice.is_wall, WALL, FLUID).astype(np.int8),
        body=np.full(n, -1, np.int32), volume=np.full(n, dx ** 3), offset_x=zeros, offset_y=zeros.copy(),
        offset_z=zeros.copy(), wall_axis=lattice.wall_axis, wall_plane=lattice.wall_plane,
        body_start=np.zeros(1, np.int64), body_particles=np.zeros(0, np.int64), ref=np.zeros((0, 3)),
        diameter=float(diameter), box=lattice.box, dx=dx, h=h, layers=int(layers), counts=counts,
        box_size=tuple(float(b) for b in box_size), fluid_box=fluid_box,
        walls=tuple((a, p) for a in range(3) for p in (0.0, fluid_box[a])))


def cubic_lattice(across: int, dx: float, jitter: float = 0.0, seed: int = 0, periodic: bool = False):
    """x, y, z of the ``across``³ simple cubic lattice ((i+½)Δx, (j+½)Δx, (k+½)Δx) on [0, across Δx)³, each
    coordinate moved by up to ``jitter`` Δx (uniform, from ``seed``, x then y then z) and, if ``periodic``,
    wrapped into the cube."""
    sites = (np.arange(across) + 0.5) * dx
    x, y, z = (a.ravel().copy() for a in np.meshgrid(sites, sites, sites, indexing="ij"))
    if jitter:
        rng = np.random.default_rng(seed)
        for a in (x, y, z):
            a += jitter * dx * rng.uniform(-1.0, 1.0, a.size)
    if periodic:
        for a in (x, y, z):
            a %= across * dx
    return x, y, z


def periodic_cube(across: int, length: float = 1.0, jitter: float = 0.0, seed: int = 0) -> Setup3:
    """Fluid filling the cube [0, ``length``)³, periodic along every axis: the simple cubic lattice
    ((i+½)Δx, (j+½)Δx, (k+½)Δx), Δx = ``length``/``across``, h = Δx, each coordinate moved by up to
    ``jitter`` Δx (uniform, from ``seed``) and wrapped into the cube. No walls (``walls`` empty, ``layers`` 0) and
    no body."""
    if across < 1 or not 0.0 <= jitter < 0.5:
        raise ValueError(f"periodic_cube: across must be ≥ 1 and jitter in [0, 0.5), got {across} and {jitter}")
    dx = length / across
    x, y, z = cubic_lattice(across, dx, jitter, seed, periodic=bool(jitter))
    n = x.size
    zeros = np.zeros(n)
    side = (float(length),) * 3
    return Setup3(
        x=x, y=y, z=z, phase=np.full(n, FLUID, np.int8), body=np.full(n, -1, np.int32), volume=np.full(n, dx ** 3),
        offset_x=zeros, offset_y=zeros.copy(), offset_z=zeros.copy(), wall_axis=np.full(n, -1, np.int8),
        wall_plane=zeros.copy(), body_start=np.zeros(1, np.int64), body_particles=np.zeros(0, np.int64),
        ref=np.zeros((0, 3)), diameter=1.0, box=Box3(0.0, 0.0, 0.0, *side, True, True, True), dx=dx, h=dx,
        layers=0, counts=(across,) * 3, box_size=side, fluid_box=side, walls=())


def setup_from_config(config) -> Setup3:
    """The set-up of a 3-D case config (``CaseConfig.dimension == 3``): its box width × depth × height, and its
    sphere, if any, at d/Δx = ``numerics.resolution``. The sphere's centre keeps its place across the box as
    fractions of the width and depth, which the lattice's rounding of each side to whole sites would otherwise
    move off the middle, and its height above the bottom, the quantity the benchmark's gap measures."""
    dom, n = config.domain, config.numerics
    box = (dom.width, dom.depth, dom.height)
    if not config.bodies:
        return closed_box(n.resolution, box, h_ratio=n.h_ratio, layers=n.wall_layers)
    body = config.bodies[0]
    # Δx = 1/resolution in the config's length unit (docs/method.md, Scaling), whatever the sphere's diameter
    x, y, z = body.center
    return sphere_in_box(n.resolution * body.diameter, box, centre_height=z, h_ratio=n.h_ratio,
                         layers=n.wall_layers, diameter=body.diameter, across=(x / dom.width, y / dom.depth))
