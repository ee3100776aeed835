"""Particle shifting in 3-D (Eq. 20): the 2-D ``sph.shifting`` with a third axis."""

from numba import njit, prange

from .neighbors import separation


@njit(cache=True, parallel=True)
def shifting_displacement(x, y, z, box, start, index, support, movable, coefficient, speed_max, dt, out_x, out_y,
                          out_z):
    """δr_i = ε r̄_i² |u|_max Δt Σ_j r_ij / r_ij³ for movable (fluid) particles, zero for the others (Eq. 20).

    r̄_i is the mean distance to the neighbours within the kernel support (0 < r < ``support``), as in 2-D. The
    constant carries no explicit dimension: Σ_j r_ij/r_ij³ is of order 1/L² in 2-D and 3-D alike, so ε r̄² keeps
    δr of order ε |u|_max Δt in both, and a single neighbour at r gives δr = ε |u|_max Δt e_ij exactly. A 3-D
    support holds about 4 times the neighbours of a 2-D one (92 against 24 within 3Δx on the lattices at h = Δx),
    but an unbalance of the nearest ones dominates the sum in both, and ε is kept as 2-D's.
    """
    for i in prange(x.shape[0]):
        out_x[i] = 0.0
        out_y[i] = 0.0
        out_z[i] = 0.0
        if not movable[i]:
            continue
        sx = 0.0
        sy = 0.0
        sz = 0.0
        rsum = 0.0
        count = 0
        for k in range(start[i], start[i + 1]):
            dx, dy, dz, r = separation(x, y, z, i, index[k], box)
            if r <= 0.0 or r >= support:
                continue
            r3 = r * r * r
            sx += dx / r3
            sy += dy / r3
            sz += dz / r3
            rsum += r
            count += 1
        if count == 0:
            continue
        rbar = rsum / count
        c = coefficient * rbar * rbar * speed_max * dt
        out_x[i] = c * sx
        out_y[i] = c * sy
        out_z[i] = c * sz
