"""Cell-linked list → CSR neighbour arrays, with periodic directions and a Verlet skin.

A particle's neighbours are every other particle within ``reach = 3h + skin`` (no cap on their
number), listed in a fixed order (cell by cell, particles by index) so that sums over them are
reproducible run to run. ``Box`` carries the geometry every pair kernel needs for the minimum image.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange


@dataclass(frozen=True)
class Box:
    """Particle bounding box (walls included) and periodicity."""

    lo_x: float
    lo_y: float
    len_x: float
    len_y: float
    periodic_x: bool
    periodic_y: bool

    def as_tuple(self):
        return (self.lo_x, self.lo_y, self.len_x, self.len_y, self.periodic_x, self.periodic_y)


@njit(cache=True, inline="always")
def minimum_image(dx, length, periodic):
    if periodic:
        if dx > 0.5 * length:
            dx -= length
        elif dx < -0.5 * length:
            dx += length
    return dx


@njit(cache=True, inline="always")
def displacement(x, y, i, j, len_x, len_y, per_x, per_y):
    """r_ij = r_i − r_j by the minimum image."""
    return minimum_image(x[i] - x[j], len_x, per_x), minimum_image(y[i] - y[j], len_y, per_y)


@njit(cache=True, inline="always")
def separation(x, y, i, j, len_x, len_y, per_x, per_y):
    """r_ij = r_i − r_j by the minimum image, and its length."""
    dx, dy = displacement(x, y, i, j, len_x, len_y, per_x, per_y)
    return dx, dy, math.sqrt(dx * dx + dy * dy)


@njit(cache=True, inline="always")
def wrap(value, lo, length, periodic):
    """Fold a coordinate back into [lo, lo + length) along a periodic axis."""
    if periodic:
        return lo + (value - lo) % length
    return value


@njit(cache=True, inline="always")
def _cell_coordinate(x, lo, cell, n, periodic, length):
    c = int(math.floor((x - lo) / cell))
    if periodic:
        c = c % n
    elif c < 0:
        c = 0
    elif c >= n:
        c = n - 1
    return c


@njit(cache=True)
def _bin_particles(x, y, box, cell_x, cell_y, nx, ny, cell_start, cell_particles, particle_cell):
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    ncell = nx * ny
    cell_start[:] = 0
    for i in range(x.shape[0]):
        cx = _cell_coordinate(x[i], lo_x, cell_x, nx, per_x, len_x)
        cy = _cell_coordinate(y[i], lo_y, cell_y, ny, per_y, len_y)
        c = cx * ny + cy
        particle_cell[i] = c
        cell_start[c + 1] += 1
    for c in range(ncell):
        cell_start[c + 1] += cell_start[c]
    fill = cell_start[:-1].copy()
    for i in range(x.shape[0]):
        c = particle_cell[i]
        cell_particles[fill[c]] = i
        fill[c] += 1


@njit(cache=True, inline="always")
def _adjacent_cell(c, a, n, periodic):
    """The a-th (a = 0, 1, 2) distinct cell adjacent to c along one axis, or -1 if there is none."""
    if periodic and n < 3:
        return a if a < n else -1
    m = c + a - 1
    if periodic:
        return m % n
    if m < 0 or m >= n:
        return -1
    return m


@njit(cache=True, parallel=True)
def _scan(x, y, box, reach, ny, nx, cell_start, cell_particles, particle_cell, start, index, fill, support,
          support_count):
    """Count (fill=False) or write (fill=True) the neighbours of every particle; while writing, also count those
    with 0 < r < support into ``support_count`` unless it is empty (the pair cache's test, on the same r).

    Branch-free over the candidates: once the particles are disordered, whether a candidate lies within the reach
    is unpredictable, and a branch on it cost the scan three times its time on the lattice (docs/results.md,
    Speed and memory of the step, the neighbour scan). Each candidate is stored at the row's next slot and the slot
    advanced only for a neighbour, so a later neighbour overwrites a rejected candidate; nothing is stored past the
    row's end. The support test takes the exact r only for the rare candidate whose r² lies within round-off of
    the support's square, so it is the pair cache's test without a square root per candidate.
    """
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    r2max = reach * reach
    counting = fill and support_count.shape[0] > 0
    s2_low = (support * (1.0 - 1e-12)) ** 2
    s2_high = (support * (1.0 + 1e-12)) ** 2
    s2_middle = 0.5 * (s2_low + s2_high)
    s2_band = 0.5 * (s2_high - s2_low)
    for i in prange(x.shape[0]):
        c = particle_cell[i]
        cx = c // ny
        cy = c % ny
        w = start[i] if fill else 0
        end = start[i + 1] if fill else 0
        inside = 0
        xi = x[i]
        yi = y[i]
        for a in range(3):
            mx = _adjacent_cell(cx, a, nx, per_x)
            if mx < 0:
                continue
            for b in range(3):
                my = _adjacent_cell(cy, b, ny, per_y)
                if my < 0:
                    continue
                cc = mx * ny + my
                for s in range(cell_start[cc], cell_start[cc + 1]):
                    j = cell_particles[s]
                    dx = minimum_image(xi - x[j], len_x, per_x)
                    dy = minimum_image(yi - y[j], len_y, per_y)
                    r2 = dx * dx + dy * dy
                    listed = (r2 < r2max) & (j != i)
                    if fill:
                        if w < end:
                            index[w] = j
                        if counting:
                            inside += listed & (r2 > 0.0) & (r2 < s2_low)
                            if abs(r2 - s2_middle) <= s2_band:
                                r = math.sqrt(r2)
                                inside += listed & (r < support)
                    w += listed
        if not fill:
            start[i + 1] = w
        elif counting:
            support_count[i] = inside


@njit(cache=True)
def _prefix(start):
    start[0] = 0
    for i in range(start.shape[0] - 1):
        start[i + 1] += start[i]
    return start[-1]


@njit(cache=True, parallel=True)
def displacement_bounds(x, y, x_ref, y_ref, box):
    """The bounding box (x0, x1, y0, y1) of the particles' displacements since x_ref, y_ref (minimum image).
    Min and max are exact in any order, so the rebuild decision does not depend on the thread count."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    x0 = np.inf
    x1 = -np.inf
    y0 = np.inf
    y1 = -np.inf
    for i in prange(x.shape[0]):
        dx = minimum_image(x[i] - x_ref[i], len_x, per_x)
        dy = minimum_image(y[i] - y_ref[i], len_y, per_y)
        x0 = min(x0, dx)
        x1 = max(x1, dx)
        y0 = min(y0, dy)
        y1 = max(y1, dy)
    return x0, x1, y0, y1


@njit(cache=True, parallel=True)
def max_displacement_sq(x, y, x_ref, y_ref, box, cx=0.0, cy=0.0):
    """max_k |d_k − c|² over the displacements d_k since x_ref, y_ref (minimum image)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    n = x.shape[0]
    out = 0.0
    for i in prange(n):
        dx = minimum_image(x[i] - x_ref[i], len_x, per_x) - cx
        dy = minimum_image(y[i] - y_ref[i], len_y, per_y) - cy
        out = max(out, dx * dx + dy * dy)
    return out


_NO_COUNT = np.zeros(0, np.int32)


class NeighborList:
    """Verlet neighbour list in CSR form: neighbours of i are ``index[start[i]:start[i+1]]``.

    Arrays are allocated once and grown only when the pair count exceeds the capacity, so a
    rebuild inside the time loop does not allocate in the common case.
    """

    def __init__(self, n: int, box: Box, support: float, skin: float):
        self.box = box
        self.support = float(support)
        self.skin = float(skin)
        self.reach = self.support + self.skin
        # A periodic axis is tiled exactly by cells no smaller than the reach; a walled axis uses
        # reach-sized cells over the particles' bounding box.
        self.nx, self.cell_x = self._axis_cells(box.len_x, box.periodic_x)
        self.ny, self.cell_y = self._axis_cells(box.len_y, box.periodic_y)
        self.cell_start = np.zeros(self.nx * self.ny + 1, np.int64)
        self.cell_particles = np.zeros(n, np.int64)
        self.particle_cell = np.zeros(n, np.int64)
        self.start = np.zeros(n + 1, np.int64)
        self.index = np.zeros(1, np.int32)  # sized by the first build's count
        self.x_ref = np.zeros(n)
        self.y_ref = np.zeros(n)
        self.builds = 0

    def _axis_cells(self, length: float, periodic: bool) -> tuple[int, float]:
        if periodic:
            n = max(1, int(math.floor(length / self.reach)))
            return n, length / n
        return int(math.ceil(length / self.reach)) + 1, self.reach

    @property
    def pairs(self) -> int:
        return int(self.start[-1])

    def needs_rebuild(self, x, y) -> bool:
        """Whether 2·max_k |d_k − c| ≥ skin, d_k the displacements since the build, c their bounding box's centre.

        Exact for any c: r_ij − r_ij⁰ = (d_i − c) − (d_j − c), so a pair now within the support was within
        support + |d_i − c| + |d_j − c| < support + skin = reach at the build, hence listed. A common motion
        (the body and the fluid it carries) costs nothing; c = 0 would charge it in full.
        """
        if self.builds == 0:
            return True
        if self.skin <= 0.0:
            return True
        if x.shape[0] == 0:
            return False
        box = self.box.as_tuple()
        x0, x1, y0, y1 = displacement_bounds(x, y, self.x_ref, self.y_ref, box)
        spread = max_displacement_sq(x, y, self.x_ref, self.y_ref, box, 0.5 * (x0 + x1), 0.5 * (y0 + y1))
        return spread >= (0.5 * self.skin) ** 2

    def build(self, x, y, support_count=None) -> None:
        """Build the list at x, y; with ``support_count`` (an int array over the particles) also count each
        particle's neighbours with 0 < r < support into it, in the same scan (what ``PairCache.fill`` needs)."""
        box = self.box.as_tuple()
        _bin_particles(x, y, box, self.cell_x, self.cell_y, self.nx, self.ny, self.cell_start,
                       self.cell_particles, self.particle_cell)
        counts = _NO_COUNT if support_count is None else support_count
        args = (x, y, box, self.reach, self.ny, self.nx, self.cell_start, self.cell_particles, self.particle_cell)
        _scan(*args, self.start, self.index, False, self.support, counts)
        total = _prefix(self.start)
        if total > self.index.shape[0]:
            # a sixteenth of headroom at the first build (the count drifts by a few per cent as the particles
            # move), a quarter at a regrowth
            grow = 16 if self.builds == 0 else 4
            self.index = np.zeros(total + total // grow + 1, np.int32)
        _scan(*args, self.start, self.index, True, self.support, counts)
        self.x_ref[:] = x
        self.y_ref[:] = y
        self.builds += 1

    def update(self, x, y, support_count=None) -> bool:
        """Rebuild if ``needs_rebuild`` (counting into ``support_count`` as ``build``); returns whether it rebuilt."""
        if self.needs_rebuild(x, y):
            self.build(x, y, support_count)
            return True
        return False
