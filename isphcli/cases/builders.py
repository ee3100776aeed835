"""Case builders: a resolved config → initial particles, walls and bodies.

Every case shares one builder; what differs between cases is in the config (domain, walls, bodies, and the
initial fluid velocity, ``initial_flow.kind``); the case's name selects nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..config.models import BodyFill, BodyShape, CaseConfig, InitialFlowKind
from ..particles import FLUID, SOLID, WALL, Bodies, ParticleSet
from ..sph.neighbors import Box
from .geometry import disc_rings, ellipse_rings, inside_shape, lattice_sites, offset_fill


@dataclass
class Setup:
    particles: ParticleSet
    bodies: Bodies
    box: Box
    fluid_bounds: tuple[float, float, float, float]  # x0, x1, y0, y1 of the fluid region
    walls: list[tuple[int, float]]  # (axis, position) of each solid wall, for the contact force
    wall_axis: np.ndarray  # per particle: axis normal to the wall plane it lies behind, -1 off walls
    wall_plane: np.ndarray  # per particle: position of that plane


def initial_fluid_velocity(config: CaseConfig, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The fluid's velocity at t = 0 (``initial_flow``; docs/config.md)."""
    flow = config.initial_flow
    kind = flow.kind
    if kind is InitialFlowKind.case:  # a validated config names the benchmark's own flow (config/models.py)
        raise ValueError("initial_flow.kind 'case' reached the builder unresolved: validate the config first")
    u = np.zeros_like(x)
    v = np.zeros_like(x)
    ub = config.physics.wall_velocity_bottom
    ut = config.physics.wall_velocity_top
    height = config.domain.height
    if kind is InitialFlowKind.taylor_green:
        kx = 2.0 * math.pi / config.domain.width
        ky = 2.0 * math.pi / height
        u = -np.cos(kx * x) * np.sin(ky * y)
        v = np.sin(kx * x) * np.cos(ky * y)
    elif kind is InitialFlowKind.uniform:
        u = np.full_like(x, flow.velocity[0])
        v = np.full_like(x, flow.velocity[1])
    elif kind is InitialFlowKind.linear_shear:
        u = ub + (ut - ub) * y / height
    elif kind is InitialFlowKind.channel_steady:
        # Re u'' = −f x-force per unit mass f, u(0) = ub, u(H) = ut
        f = config.physics.gravity[0]
        u = ub + (ut - ub) * y / height + 0.5 * config.physics.reynolds * f * y * (height - y)
    elif kind is InitialFlowKind.rigid_rotation:
        cx, cy = flow.center
        u = -flow.angular_velocity * (y - cy)
        v = flow.angular_velocity * (x - cx)
    return u, v


def body_particles(shape: BodyShape, semi_major: float, semi_minor: float, dx: float,
                   fill: BodyFill = BodyFill.auto) -> tuple[np.ndarray, np.ndarray]:
    """Body-frame particle positions of a shape (major axis along x) under ``numerics.body_fill``:
    'auto' keeps the paper's rings for a disc and fills an ellipse along its offset curves."""
    if fill is BodyFill.auto:
        fill = BodyFill.rings if shape is BodyShape.disc else BodyFill.offset
    if fill is BodyFill.offset:
        return offset_fill(semi_major, semi_minor, dx)
    if shape is BodyShape.disc:
        return disc_rings(semi_major, dx)
    return ellipse_rings(semi_major, semi_minor, dx)


def build(config: CaseConfig) -> Setup:
    num = config.numerics
    dom = config.domain
    dx = num.dx
    nx = int(round(dom.width / dx))
    ny = int(round(dom.height / dx))
    layers = num.layers
    pad_x = 0 if dom.periodic_x else layers
    pad_y = 0 if dom.periodic_y else layers
    x, y, ii, jj = lattice_sites(nx, ny, dx, pad_x, pad_y)
    is_wall = (ii < 0) | (ii >= nx) | (jj < 0) | (jj >= ny)

    keep = np.ones(x.shape[0], bool)
    for b in config.bodies:
        a, c = b.semi_axes
        keep &= ~(~is_wall & inside_shape(x, y, b.center, a, c, math.radians(b.angle)))
    x, y, is_wall, ii, jj = x[keep], y[keep], is_wall[keep], ii[keep], jj[keep]
    # depth behind the bottom/top (axis 1) and left/right (axis 0) walls; a corner particle belongs to
    # the wall it lies deeper behind
    depth_y = np.maximum(-jj, jj - (ny - 1)).astype(float)
    depth_x = np.maximum(-ii, ii - (nx - 1)).astype(float)
    wall_axis = np.where(~is_wall, -1, np.where(depth_y >= depth_x, 1, 0)).astype(np.int8)
    wall_plane = np.where(wall_axis == 1, np.where(jj < 0, 0.0, dom.height),
                          np.where(wall_axis == 0, np.where(ii < 0, 0.0, dom.width), 0.0))

    u, v = initial_fluid_velocity(config, x, y)
    wall_u = np.zeros_like(x)
    wall_u[is_wall & (jj < 0)] = config.physics.wall_velocity_bottom
    wall_u[is_wall & (jj >= ny)] = config.physics.wall_velocity_top
    u = np.where(is_wall, wall_u, u)
    v = np.where(is_wall, 0.0, v)
    phase = np.where(is_wall, WALL, FLUID).astype(np.int8)

    bx, by, bu, bv, bodyid, offx, offy = [], [], [], [], [], [], []
    start = [0]
    for k, b in enumerate(config.bodies):
        a, c = b.semi_axes
        px, py = body_particles(b.shape, a, c, dx, num.body_fill)
        th = math.radians(b.angle)
        ox = math.cos(th) * px - math.sin(th) * py
        oy = math.sin(th) * px + math.cos(th) * py
        bx.append(b.center[0] + ox)
        by.append(b.center[1] + oy)
        bu.append(b.velocity[0] - b.angular_velocity * oy)
        bv.append(b.velocity[1] + b.angular_velocity * ox)
        # offsets in the initial orientation: θ counts from it (place_rigid turns them by θ)
        offx.append(ox)
        offy.append(oy)
        bodyid.append(np.full(px.shape[0], k, np.int32))
        start.append(start[-1] + px.shape[0])

    n_plain = x.shape[0]
    if config.bodies:
        x = np.concatenate([x] + bx)
        y = np.concatenate([y] + by)
        u = np.concatenate([u] + bu)
        v = np.concatenate([v] + bv)
        phase = np.concatenate([phase, np.full(start[-1], SOLID, np.int8)])
        body = np.concatenate([np.full(n_plain, -1, np.int32)] + bodyid)
        offset_x = np.concatenate([np.zeros(n_plain)] + offx)
        offset_y = np.concatenate([np.zeros(n_plain)] + offy)
        wall_axis = np.concatenate([wall_axis, np.full(start[-1], -1, np.int8)])
        wall_plane = np.concatenate([wall_plane, np.zeros(start[-1])])
    else:
        body = np.full(n_plain, -1, np.int32)
        offset_x = np.zeros(n_plain)
        offset_y = np.zeros(n_plain)
    rest_density = np.where(phase == SOLID, config.physics.density_ratio, 1.0)

    particles = ParticleSet(
        x=np.ascontiguousarray(x, np.float64), y=np.ascontiguousarray(y, np.float64),
        u=np.ascontiguousarray(u, np.float64), v=np.ascontiguousarray(v, np.float64),
        phase=phase, body=body, rest_density=rest_density.astype(np.float64),
        offset_x=offset_x, offset_y=offset_y,
    )

    nb = len(config.bodies)
    if nb:
        bodies = Bodies(
            names=[b.name for b in config.bodies],
            start=np.asarray(start, np.int64),
            particles=np.arange(n_plain, n_plain + start[-1], dtype=np.int64),
            ref_x=np.array([b.center[0] for b in config.bodies], float),
            ref_y=np.array([b.center[1] for b in config.bodies], float),
            theta=np.zeros(nb),
            u=np.array([b.velocity[0] for b in config.bodies], float),
            v=np.array([b.velocity[1] for b in config.bodies], float),
            omega=np.array([b.angular_velocity for b in config.bodies], float),
            free=np.array([b.motion.value != "fixed" for b in config.bodies], np.bool_),
            translating=np.array([b.motion.value == "free" for b in config.bodies], np.bool_),
            prescribed_u=np.array([b.velocity[0] for b in config.bodies], float),
            prescribed_v=np.array([b.velocity[1] for b in config.bodies], float),
            prescribed_omega=np.array([b.angular_velocity for b in config.bodies], float),
            radius=np.array([b.semi_axes[0] for b in config.bodies], float),
            area=np.array([math.pi * b.semi_axes[0] * b.semi_axes[1] for b in config.bodies], float),
            semi_minor=np.array([b.semi_axes[1] for b in config.bodies], float),
            angle=np.array([math.radians(b.angle) for b in config.bodies], float),
        )
    else:
        bodies = Bodies.empty()

    margin = (layers + 1) * dx
    lo_x = 0.0 if dom.periodic_x else -margin
    lo_y = 0.0 if dom.periodic_y else -margin
    len_x = dom.width if dom.periodic_x else dom.width + 2 * margin
    len_y = dom.height if dom.periodic_y else dom.height + 2 * margin
    box = Box(lo_x, lo_y, len_x, len_y, dom.periodic_x, dom.periodic_y)
    walls = []
    if not dom.periodic_x:
        walls += [(0, 0.0), (0, dom.width)]
    if not dom.periodic_y:
        walls += [(1, 0.0), (1, dom.height)]
    return Setup(particles, bodies, box, (0.0, dom.width, 0.0, dom.height), walls, wall_axis, wall_plane)
