"""The particle-wise kernels of the time step (Eqs. 19, 21, 22, 24, 25, 26) and its checks: positions, the
viscous predictor's explicit update and implicit system, the effective body force, the number-density update,
the pressure right-hand side and the velocity correction, over structure-of-arrays data. ``step.py`` calls them
in the paper's order; the pair operators they complement are in ``pairs.py`` and ``assembly.py``, their pair
formulas in ``operators.py``."""

import math

from numba import njit, prange

from ..particles import SOLID, WALL
from . import operators as op
from .neighbors import wrap


@njit(cache=True, parallel=True)
def predict_positions(x, y, u, v, sx, sy, phase, dt, box, out_x, out_y):
    """r* = rⁿ + Δt uⁿ + δr for fluid and walls (Eq. 19); bodies are placed rigidly elsewhere."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        if phase[i] == SOLID:
            continue
        px = x[i] + dt * u[i] + sx[i]
        py = y[i] + dt * v[i] + sy[i]
        out_x[i] = wrap(px, lo_x, len_x, per_x)
        out_y[i] = wrap(py, lo_y, len_y, per_y)


@njit(cache=True, parallel=True)
def final_positions(x, y, u_old, v_old, u, v, sx, sy, phase, dt, box):
    """r^{n+1} = rⁿ + (Δt/2)(uⁿ + u^{n+1}) + δr for fluid and walls (Eq. 26)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        if phase[i] == SOLID:
            continue
        px = x[i] + 0.5 * dt * (u_old[i] + u[i]) + sx[i]
        py = y[i] + 0.5 * dt * (v_old[i] + v[i]) + sy[i]
        x[i] = wrap(px, lo_x, len_x, per_x)
        y[i] = wrap(py, lo_y, len_y, per_y)


@njit(cache=True, parallel=True)
def add_pressure_acceleration(gpx, gpy, rho, phase, ax, ay):
    """a ← a − ∇pⁿ/ρ on fluid and solid particles: the old pressure in the predictor of the incremental projection
    (Eq. 24 then solved for p^{n+1} − pⁿ; docs/method.md, Pressure projection)."""
    for i in prange(phase.shape[0]):
        if phase[i] != WALL:
            ax[i] -= gpx[i] / rho[i]
            ay[i] -= gpy[i] / rho[i]


@njit(cache=True, parallel=True)
def explicit_predictor(u, v, visc_x, visc_y, rho, gx_eff, gy_eff, phase, wall_u, wall_v, reynolds, dt, us, vs):
    """u* = uⁿ + Δt [∇·(μ∇u)/(Re ρ) + g] (Eq. 21); walls keep their prescribed velocity."""
    for i in prange(u.shape[0]):
        if phase[i] == WALL:
            us[i] = wall_u[i]
            vs[i] = wall_v[i]
        else:
            us[i] = u[i] + dt * (visc_x[i] / (reynolds * rho[i]) + gx_eff[i])
            vs[i] = v[i] + dt * (visc_y[i] / (reynolds * rho[i]) + gy_eff[i])


@njit(cache=True, parallel=True)
def effective_gravity(material_density, gx, gy, rho_fluid, reduce_x, reduce_y, out_x, out_y):
    """Body force per unit mass: g, or (1 − ρ_f/ρ_i⁰) g along the axes whose hydrostatic part ρ_f g·r the
    reduced form carries analytically (walled axes; along a periodic axis no such pressure exists).

    ρ_i⁰ is the particle's material density (its phase's, or the blend of Eqs. 7, 8 with blend_density),
    not m_i ψ_i: the number density of a fluid particle sliding along a body fluctuates with the body's
    particle spacing, and weighing that fluctuation as excess mass would give the fluid near the body a
    spurious buoyancy."""
    for i in prange(material_density.shape[0]):
        f = 1.0 - rho_fluid / material_density[i]
        out_x[i] = f * gx if reduce_x else gx
        out_y[i] = f * gy if reduce_y else gy


@njit(cache=True, parallel=True)
def viscous_system(data, indptr, indices, dirichlet, rho, volume, a_trace, reynolds, dt, theta, u, v,
                    gx_eff, gy_eff, known_u, known_v, x, y, wall_axis, wall_plane, beta_max, rhs_u, rhs_v):
    """Turn the μ graph Laplacian G_μ into the θ-method form of Eq. (21) scaled by c_i = ρ_i Re V_i tr a_i/(2d Δt):
    (c_i + θ G_μ) u* = c_i (uⁿ + Δt g) − (1 − θ) G_μ uⁿ (θ = 1 backward Euler, ½ Crank–Nicolson), the Dirichlet
    particles (walls, held bodies) moved to the right side with their full weight."""
    n = rho.shape[0]
    for i in prange(n):
        r0 = indptr[i]
        if dirichlet[i]:
            data[r0] = 1.0
            for k in range(r0 + 1, indptr[i + 1]):
                data[k] = 0.0
            rhs_u[i] = known_u[i]
            rhs_v[i] = known_v[i]
            continue
        c = rho[i] * reynolds * volume[i] * a_trace[i] / (2.0 * op.DIM * dt)
        bu = c * (u[i] + dt * gx_eff[i])
        bv = c * (v[i] + dt * gy_eff[i])
        diagonal = data[r0]
        gu = 0.0
        gv = 0.0
        for k in range(r0 + 1, indptr[i + 1]):
            j = indices[k]
            if dirichlet[j]:
                beta = op.wall_extrapolation(x[i], y[i], x[j], y[j], wall_axis[j], wall_plane[j], beta_max)
                bu -= beta * data[k] * known_u[j]
                bv -= beta * data[k] * known_v[j]
                diagonal -= (beta - 1.0) * data[k]
                data[k] = 0.0
            else:
                gu += data[k] * u[j]
                gv += data[k] * v[j]
                data[k] *= theta
        if theta != 1.0:
            bu -= (1.0 - theta) * (gu + diagonal * u[i])
            bv -= (1.0 - theta) * (gv + diagonal * v[i])
        data[r0] = c + theta * diagonal
        rhs_u[i] = bu
        rhs_v[i] = bv


@njit(cache=True, parallel=True)
def pressure_rhs(div, volume, a_trace, dt, out):
    """Right side of Eq. (24) in the symmetric scaling: b_i = −(V_i tr a_i / 2d) (∇·u*)_i / Δt."""
    for i in prange(div.shape[0]):
        out[i] = -volume[i] * a_trace[i] / (2.0 * op.DIM) * div[i] / dt


@njit(cache=True, parallel=True)
def correct_velocity(us, vs, gpx, gpy, rho_star, phase, dt, u, v):
    """u^{n+1} = u* − Δt ∇p / ρ* (Eq. 25) on fluid and solid particles."""
    for i in prange(us.shape[0]):
        if phase[i] == WALL:
            u[i] = us[i]
            v[i] = vs[i]
        else:
            u[i] = us[i] - dt * gpx[i] / rho_star[i]
            v[i] = vs[i] - dt * gpy[i] / rho_star[i]


@njit(cache=True, parallel=True)
def update_number_density(psi, div, dt, out):
    """ψ* = ψⁿ − Δt ψⁿ (∇·u*) (Eq. 22)."""
    for i in prange(psi.shape[0]):
        out[i] = psi[i] * (1.0 - dt * div[i])


@njit(cache=True)
def max_speed(u, v):
    m = 0.0
    for i in range(u.shape[0]):
        s = u[i] * u[i] + v[i] * v[i]
        if s > m:
            m = s
    return math.sqrt(m)


@njit(cache=True)
def all_finite(a):
    for i in range(a.shape[0]):
        if not math.isfinite(a[i]):
            return False
    return True


@njit(cache=True)
def count_escaped(x, y, phase, x0, x1, y0, y1, per_x, per_y):
    n = 0
    for i in range(x.shape[0]):
        if phase[i] == WALL:
            continue
        if (not per_x and (x[i] < x0 or x[i] > x1)) or (not per_y and (y[i] < y0 or y[i] > y1)):
            n += 1
    return n
