"""Cell-linked list → CSR neighbour arrays in 3-D, with periodic axes and a Verlet skin: the 2-D
``sph.neighbors`` with a third axis, sharing its per-axis helpers (minimum image, cell coordinate, adjacent
cells, prefix sum).

A particle's neighbours are every other particle within ``reach = 3h + skin`` (no cap on their number), listed
in a fixed order (the 27 adjacent cells in turn, particles by index inside a cell) so that sums over them are
reproducible run to run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from ..neighbors import _adjacent_cell, _cell_coordinate, _prefix, minimum_image, wrap

__all__ = ["Box3", "NeighborList3", "displacement", "max_displacement_sq", "minimum_image", "separation", "wrap"]


@dataclass(frozen=True)
class Box3:
    """Particle bounding box (walls included) and periodicity per axis."""

    lo_x: float
    lo_y: float
    lo_z: float
    len_x: float
    len_y: float
    len_z: float
    periodic_x: bool
    periodic_y: bool
    periodic_z: bool

    def as_tuple(self):
        return (self.lo_x, self.lo_y, self.lo_z, self.len_x, self.len_y, self.len_z, self.periodic_x,
                self.periodic_y, self.periodic_z)


@njit(cache=True, inline="always")
def displacement(x, y, z, i, j, box):
    """r_ij = r_i − r_j by the minimum image, ``box`` a ``Box3.as_tuple()``."""
    return (minimum_image(x[i] - x[j], box[3], box[6]), minimum_image(y[i] - y[j], box[4], box[7]),
            minimum_image(z[i] - z[j], box[5], box[8]))


@njit(cache=True, inline="always")
def separation(x, y, z, i, j, box):
    """r_ij = r_i − r_j by the minimum image, and its length."""
    dx, dy, dz = displacement(x, y, z, i, j, box)
    return dx, dy, dz, math.sqrt(dx * dx + dy * dy + dz * dz)


@njit(cache=True)
def _bin_particles(x, y, z, box, cell, ncell, cell_start, cell_particles, particle_cell):
    """Counting sort of the particles into cells c = (cx n_y + cy) n_z + cz, by index inside a cell."""
    nx, ny, nz = ncell
    cell_start[:] = 0
    for i in range(x.shape[0]):
        cx = _cell_coordinate(x[i], box[0], cell[0], nx, box[6], box[3])
        cy = _cell_coordinate(y[i], box[1], cell[1], ny, box[7], box[4])
        cz = _cell_coordinate(z[i], box[2], cell[2], nz, box[8], box[5])
        c = (cx * ny + cy) * nz + cz
        particle_cell[i] = c
        cell_start[c + 1] += 1
    for c in range(nx * ny * nz):
        cell_start[c + 1] += cell_start[c]
    fill = cell_start[:-1].copy()
    for i in range(x.shape[0]):
        c = particle_cell[i]
        cell_particles[fill[c]] = i
        fill[c] += 1


@njit(cache=True, parallel=True)
def _scan(x, y, z, box, reach, ncell, cell_start, cell_particles, particle_cell, start, index, fill, support,
          support_count):
    """Count (fill=False) or write (fill=True) the neighbours of every particle; while writing, also count those
    with 0 < r < support into ``support_count`` unless it is empty (the pair cache's test, on the same r).
    Branch-free over the candidates, as the 2-D ``sph/neighbors.py::_scan`` (whose docstring says why)."""
    nx, ny, nz = ncell
    r2max = reach * reach
    counting = fill and support_count.shape[0] > 0
    s2_low = (support * (1.0 - 1e-12)) ** 2
    s2_high = (support * (1.0 + 1e-12)) ** 2
    s2_middle = 0.5 * (s2_low + s2_high)
    s2_band = 0.5 * (s2_high - s2_low)
    for i in prange(x.shape[0]):
        c = particle_cell[i]
        cz = c % nz
        cy = (c // nz) % ny
        cx = c // (ny * nz)
        w = start[i] if fill else 0
        end = start[i + 1] if fill else 0
        inside = 0
        for a in range(3):
            mx = _adjacent_cell(cx, a, nx, box[6])
            if mx < 0:
                continue
            for b in range(3):
                my = _adjacent_cell(cy, b, ny, box[7])
                if my < 0:
                    continue
                for e in range(3):
                    mz = _adjacent_cell(cz, e, nz, box[8])
                    if mz < 0:
                        continue
                    cc = (mx * ny + my) * nz + mz
                    for s in range(cell_start[cc], cell_start[cc + 1]):
                        j = cell_particles[s]
                        dx, dy, dz = displacement(x, y, z, i, j, box)
                        r2 = dx * dx + dy * dy + dz * dz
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


@njit(cache=True, parallel=True)
def max_displacement_sq(x, y, z, x_ref, y_ref, z_ref, box):
    """The largest squared displacement since the reference positions, by the minimum image."""
    out = 0.0
    for i in prange(x.shape[0]):
        dx = minimum_image(x[i] - x_ref[i], box[3], box[6])
        dy = minimum_image(y[i] - y_ref[i], box[4], box[7])
        dz = minimum_image(z[i] - z_ref[i], box[5], box[8])
        out = max(out, dx * dx + dy * dy + dz * dz)
    return out


_NO_COUNT = np.zeros(0, np.int32)


class NeighborList3:
    """Verlet neighbour list in CSR form: neighbours of i are ``index[start[i]:start[i+1]]``; the interface of
    the 2-D ``sph.neighbors.NeighborList`` with z added.

    Arrays are allocated once and grown only when the pair count exceeds the capacity, so a rebuild inside a
    time loop does not allocate in the common case.
    """

    def __init__(self, n: int, box: Box3, support: float, skin: float):
        self.box = box
        self.support = float(support)
        self.skin = float(skin)
        self.reach = self.support + self.skin
        axes = [self._axis_cells(box.len_x, box.periodic_x), self._axis_cells(box.len_y, box.periodic_y),
                self._axis_cells(box.len_z, box.periodic_z)]
        self.ncell = tuple(a[0] for a in axes)
        self.cell = tuple(a[1] for a in axes)
        self.cell_start = np.zeros(self.ncell[0] * self.ncell[1] * self.ncell[2] + 1, np.int64)
        self.cell_particles = np.zeros(n, np.int64)
        self.particle_cell = np.zeros(n, np.int64)
        self.start = np.zeros(n + 1, np.int64)
        self.index = np.zeros(1, np.int32)  # sized by the first build's count
        self.x_ref = np.zeros(n)
        self.y_ref = np.zeros(n)
        self.z_ref = np.zeros(n)
        self.builds = 0

    def _axis_cells(self, length: float, periodic: bool) -> tuple[int, float]:
        # a periodic axis is tiled exactly by cells no smaller than the reach; a walled one uses reach-sized
        # cells over the bounding box, the last one catching what lies on its upper face
        if periodic:
            n = max(1, int(math.floor(length / self.reach)))
            return n, length / n
        return int(math.ceil(length / self.reach)) + 1, self.reach

    @property
    def pairs(self) -> int:
        return int(self.start[-1])

    def needs_rebuild(self, x, y, z) -> bool:
        if self.builds == 0 or self.skin <= 0.0:
            return True
        moved = max_displacement_sq(x, y, z, self.x_ref, self.y_ref, self.z_ref, self.box.as_tuple())
        return moved >= (0.5 * self.skin) ** 2

    def build(self, x, y, z, support_count=None) -> None:
        """Build the list at x, y, z; with ``support_count`` (an int array over the particles) also count each
        particle's neighbours with 0 < r < support into it, in the same scan (``PairCache3.fill(counted=True)``)."""
        box = self.box.as_tuple()
        _bin_particles(x, y, z, box, self.cell, self.ncell, self.cell_start, self.cell_particles, self.particle_cell)
        counts = _NO_COUNT if support_count is None else support_count
        args = (x, y, z, box, self.reach, self.ncell, self.cell_start, self.cell_particles, self.particle_cell)
        _scan(*args, self.start, self.index, False, self.support, counts)
        total = _prefix(self.start)
        if total > self.index.shape[0]:
            # as in 2-D: a sixteenth of headroom at the first build, a quarter at a regrowth
            grow = 16 if self.builds == 0 else 4
            self.index = np.zeros(total + total // grow + 1, np.int32)
        _scan(*args, self.start, self.index, True, self.support, counts)
        self.x_ref[:] = x
        self.y_ref[:] = y
        self.z_ref[:] = z
        self.builds += 1

    def update(self, x, y, z, support_count=None) -> bool:
        """Rebuild if some particle moved more than half the skin (counting into ``support_count`` as ``build``);
        returns whether it rebuilt."""
        if self.needs_rebuild(x, y, z):
            self.build(x, y, z, support_count)
            return True
        return False
