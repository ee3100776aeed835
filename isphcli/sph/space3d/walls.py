"""Walls in 3-D: the layered box of fixed wall particles around a simple cubic fluid lattice, the 2-D
``cases/builders.py::build`` with a third axis (docs/space3d.md, Walls and steady checks).

The wall particles continue the fluid lattice, ``layers`` deep (2-D default ⌈3h/Δx⌉, the kernel's reach) behind
each wall plane, on every axis that is not periodic. Each carries its wall's axis (0, 1, 2) and plane, which the
viscous term's extrapolation reads (``operators.wall_extrapolation``). A particle behind two or three walls (an
edge or a corner) belongs to the wall it lies deepest behind; a tie goes to the later axis, as 2-D gives a tie
to y (``depth_y >= depth_x``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .neighbors import Box3


@dataclass(frozen=True)
class WalledLattice:
    """Fluid sites ((i+½)Δx, (j+½)Δx, (k+½)Δx) in [0, n_x Δx] × [0, n_y Δx] × [0, n_z Δx] and the wall layers
    around them. ``wall_axis`` is −1 at fluid particles; ``wall_plane`` is 0 there."""

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    wall_axis: np.ndarray  # int8
    wall_plane: np.ndarray
    box: Box3
    dx: float
    counts: tuple[int, int, int]

    @property
    def n(self) -> int:
        return self.x.shape[0]

    @property
    def is_wall(self) -> np.ndarray:
        return self.wall_axis >= 0

    @property
    def fluid(self) -> np.ndarray:
        return self.wall_axis < 0

    def depth(self) -> np.ndarray:
        """Each particle's distance inside the fluid from the nearest wall plane (negative behind it), over the
        walled axes; +inf with no walls."""
        d = np.full(self.n, np.inf)
        for coord, count, periodic in zip((self.x, self.y, self.z), self.counts, self.periodic):
            if not periodic:
                d = np.minimum(d, np.minimum(coord, count * self.dx - coord))
        return d

    @property
    def periodic(self) -> tuple[bool, bool, bool]:
        return self.box.periodic_x, self.box.periodic_y, self.box.periodic_z


def walled_lattice(counts, dx: float, layers: int, periodic=(False, False, False)) -> WalledLattice:
    """The fluid lattice of ``counts`` = (n_x, n_y, n_z) sites of spacing ``dx`` with ``layers`` of wall
    particles behind each of its planes on the axes that are not ``periodic``. The box reaches (layers + 1) Δx
    beyond the planes on a walled axis, as in 2-D."""
    counts = tuple(int(c) for c in counts)
    periodic = tuple(bool(p) for p in periodic)
    ranges = [np.arange(-(0 if p else layers), c + (0 if p else layers)) for c, p in zip(counts, periodic)]
    idx = [a.ravel() for a in np.meshgrid(*ranges, indexing="ij")]
    n = idx[0].shape[0]
    # depth (in sites) behind the walls of each axis: > 0 behind one of its planes, ≤ 0 inside
    depth = [np.maximum(-i, i - (c - 1)) if not p else np.zeros(n, np.int64)
             for i, c, p in zip(idx, counts, periodic)]
    wall_axis = np.full(n, -1, np.int8)
    best = np.zeros(n, np.int64)
    for a in range(3):
        take = (depth[a] > 0) & (depth[a] >= best)
        wall_axis[take] = a
        best = np.where(take, depth[a], best)
    wall_plane = np.zeros(n)
    for a in range(3):
        on = wall_axis == a
        wall_plane[on] = np.where(idx[a][on] < 0, 0.0, counts[a] * dx)
    x, y, z = ((i + 0.5) * dx for i in idx)
    margin = (layers + 1) * dx
    lo = [0.0 if p else -margin for p in periodic]
    length = [c * dx if p else c * dx + 2 * margin for c, p in zip(counts, periodic)]
    box = Box3(*lo, *length, *periodic)
    return WalledLattice(np.ascontiguousarray(x, np.float64), np.ascontiguousarray(y, np.float64),
                         np.ascontiguousarray(z, np.float64), wall_axis, wall_plane, box, dx, counts)
