"""Particle shifting (Eq. 20)."""


from numba import njit, prange

from .neighbors import separation


@njit(cache=True, parallel=True)
def shifting_displacement(x, y, box, start, index, support, movable, coefficient, speed_max, dt, out_x, out_y):
    """δr_i = ε r̄_i² |u|_max Δt Σ_j r_ij / r_ij³ for movable (fluid) particles, zero for the others (Eq. 20).

    r̄_i is the mean distance to the neighbours within the kernel support.
    """
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        out_x[i] = 0.0
        out_y[i] = 0.0
        if not movable[i]:
            continue
        sx = 0.0
        sy = 0.0
        rsum = 0.0
        count = 0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx, dy, r = separation(x, y, i, j, len_x, len_y, per_x, per_y)
            # no branch on the support test: unpredictable once the particles are disordered (as in the
            # neighbour scan); a pair outside adds exact zeros, so the sums are bitwise those of a skipped pair
            inside = (r > 0.0) & (r < support)
            r3 = max(r * r * r, 1e-300)
            sx += (dx / r3) * inside
            sy += (dy / r3) * inside
            rsum += r * inside
            count += inside
        if count == 0:
            continue
        rbar = rsum / count
        c = coefficient * rbar * rbar * speed_max * dt
        out_x[i] = c * sx
        out_y[i] = c * sy
