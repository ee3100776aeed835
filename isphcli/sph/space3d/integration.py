"""The particle-wise kernels of the 3-D time step (Eqs. 19, 21, 24, 25, 26) and its checks: the 2-D
``sph.integration`` with a third axis, over SoA float64 arrays. The dimension-free ones are the 2-D kernels
themselves (``update_number_density``, Eq. 22; ``all_finite``) and are not repeated here.
"""

import math

from numba import njit, prange

from ...particles import SOLID, WALL
from .neighbors import wrap
from .operators import DIM


@njit(cache=True, parallel=True)
def predict_positions(x, y, z, u, v, w, sx, sy, sz, phase, dt, box, out_x, out_y, out_z):
    """r* = rⁿ + Δt uⁿ + δr for fluid and walls (Eq. 19); bodies are placed rigidly elsewhere."""
    for i in prange(x.shape[0]):
        if phase[i] == SOLID:
            continue
        out_x[i] = wrap(x[i] + dt * u[i] + sx[i], box[0], box[3], box[6])
        out_y[i] = wrap(y[i] + dt * v[i] + sy[i], box[1], box[4], box[7])
        out_z[i] = wrap(z[i] + dt * w[i] + sz[i], box[2], box[5], box[8])


@njit(cache=True, parallel=True)
def final_positions(x, y, z, u_old, v_old, w_old, u, v, w, sx, sy, sz, phase, dt, box):
    """r^{n+1} = rⁿ + (Δt/2)(uⁿ + u^{n+1}) + δr for fluid and walls (Eq. 26)."""
    for i in prange(x.shape[0]):
        if phase[i] == SOLID:
            continue
        x[i] = wrap(x[i] + 0.5 * dt * (u_old[i] + u[i]) + sx[i], box[0], box[3], box[6])
        y[i] = wrap(y[i] + 0.5 * dt * (v_old[i] + v[i]) + sy[i], box[1], box[4], box[7])
        z[i] = wrap(z[i] + 0.5 * dt * (w_old[i] + w[i]) + sz[i], box[2], box[5], box[8])


@njit(cache=True, parallel=True)
def effective_gravity(material_density, gx, gy, gz, rho_fluid, reduced, out_x, out_y, out_z):
    """Body force per unit mass: g, or with ``reduced`` (1 − ρ_f/ρ_i⁰) g, the hydrostatic part ρ_f g·r carried
    analytically (a closed box: every axis is walled). ρ_i⁰ is the material density, as in 2-D's
    ``sph.integration.effective_gravity``, whose docstring says why it is not m_i ψ_i."""
    for i in prange(material_density.shape[0]):
        f = 1.0 - rho_fluid / material_density[i] if reduced else 1.0
        out_x[i] = f * gx
        out_y[i] = f * gy
        out_z[i] = f * gz


@njit(cache=True, parallel=True)
def explicit_predictor(u, v, w, visc_x, visc_y, visc_z, rho, gx, gy, gz, phase, reynolds, dt, us, vs, ws):
    """u* = uⁿ + Δt [∇·(μ∇u)/(Re ρ) + g] (Eq. 21, explicit); walls keep their velocity."""
    for i in prange(u.shape[0]):
        if phase[i] == WALL:
            us[i] = u[i]
            vs[i] = v[i]
            ws[i] = w[i]
        else:
            c = 1.0 / (reynolds * rho[i])
            us[i] = u[i] + dt * (visc_x[i] * c + gx[i])
            vs[i] = v[i] + dt * (visc_y[i] * c + gy[i])
            ws[i] = w[i] + dt * (visc_z[i] * c + gz[i])


@njit(cache=True, parallel=True)
def pressure_rhs(div, volume, a_trace, dt, out):
    """Right side of Eq. (24) in the symmetric scaling of ``space3d.assembly.assemble_laplacian_matrix``:
    b_i = −(V_i tr a_i / 2d) (∇·u*)_i / Δt with d = 3."""
    for i in prange(div.shape[0]):
        out[i] = -volume[i] * a_trace[i] / (2.0 * DIM) * div[i] / dt


@njit(cache=True, parallel=True)
def correct_velocity(us, vs, ws, gpx, gpy, gpz, rho_star, phase, dt, u, v, w):
    """u^{n+1} = u* − Δt ∇p / ρ* (Eq. 25) on fluid and solid particles; walls keep u*."""
    for i in prange(us.shape[0]):
        if phase[i] == WALL:
            u[i] = us[i]
            v[i] = vs[i]
            w[i] = ws[i]
        else:
            c = dt / rho_star[i]
            u[i] = us[i] - c * gpx[i]
            v[i] = vs[i] - c * gpy[i]
            w[i] = ws[i] - c * gpz[i]


@njit(cache=True)
def max_speed(u, v, w):
    m = 0.0
    for i in range(u.shape[0]):
        s = u[i] * u[i] + v[i] * v[i] + w[i] * w[i]
        if s > m:
            m = s
    return math.sqrt(m)


@njit(cache=True)
def count_escaped(x, y, z, phase, lo, hi):
    """The particles off the walls outside the box [lo, hi] (per axis, 3 each): a closed box's fluid domain
    widened by the caller's tolerance."""
    n = 0
    for i in range(x.shape[0]):
        if phase[i] == WALL:
            continue
        if (x[i] < lo[0] or x[i] > hi[0] or y[i] < lo[1] or y[i] > hi[1] or z[i] < lo[2] or z[i] > hi[2]):
            n += 1
    return n
