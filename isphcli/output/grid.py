"""Particle fields at other points: a regular grid written as NetCDF (``isph export --grid``), and any points
the pictures need (streamlines, the undisturbed flow of ``isph render --relative``).

Interpolation: first-order corrected SPH (a moving-least-squares fit with a linear basis) with the method's
quintic kernel W (support 3h) and its volumes V_j = 1/ψ_j (Eq. 6, the particles' own number density). At a
point r, with d_j = (r_j − r)/h over the particles j within 3h, the moment matrix

    M = Σ_j V_j W(|r_j − r|) [1, d_j] [1, d_j]ᵀ        (3 × 3; its lower block is the correction tensor)

gives the weights w_j = V_j W(|r_j − r|) (1, 0, 0) M⁻¹ [1, d_j], and f(r) = Σ_j w_j f_j. The weights sum to one
and reproduce any linear field exactly (Σ_j w_j d_j = 0), on one side of a wall or a free edge too. Where M is
near singular (det M below ``SINGULAR_MOMENT`` · M₀₀³: fewer than three particles in reach, or all on one
line) the Shepard form w_j = V_j W_j / Σ_k V_k W_k is used (zeroth order: constants exact); a point with no
particle in reach gets NaN. ``order=0`` asks for Shepard everywhere.

The fluid and body particles contribute, with their stored values (a body particle its body's rigid velocity,
which the fluid meets without slip, so that the velocity is continuous across a body's surface); wall particles
do not: they carry the wall's velocity behind the wall, not the flow's continuation through it (at Δx = 0.05
they would put an error of 0.019 U into the Poiseuille profile half a spacing from the wall, against 0.003
without them), and the first-order correction needs no particles beyond the wall. Vorticity is computed at the
particles with the corrected gradient of Eq. (13) (``render.particle_operators``, as the pictures compute it,
walls included) and then interpolated. Neighbours are found with the solver's own cell list
(``sph.neighbors.NeighborList``) over the particles and the points together, with the run's periodic box.

The grid (``grid_frames``) covers the fluid region [0, W] × [0, H] (walls excluded) with points at the centres
of square cells of side ``spacing`` (adjusted so that whole cells fill each side; the spacing used is stored
per axis). Points inside a body's outline at the frame time (the outline the pictures draw) are masked:
``mask`` = 1 there and every field NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit, prange

from ..sph.kernels import QUINTIC_SUPPORT, quintic_w
from ..sph.neighbors import separation

SINGULAR_MOMENT = 1e-6
FIRST_ORDER, SHEPARD, NO_PARTICLES = 1, 0, -1
MASK_FLUID, MASK_BODY = 0, 1
GRID_FIELDS = ("u", "v", "p", "speed", "vorticity")
# name -> (long name, units)
GRID_ATTRIBUTES = {
    "u": ("x-velocity", "U"),
    "v": ("y-velocity", "U"),
    "p": ("pressure (as stored in the run file)", "rho_f U^2"),
    "speed": ("speed |u|", "U"),
    "vorticity": ("vorticity dv/dx - du/dy, counter-clockwise positive", "U/L"),
}


class GridError(Exception):
    """Bad input to ``isph export --grid`` (spacing, times, a run file without frames); names the option."""


@njit(cache=True, parallel=True)
def _interpolate(x, y, box, start, index, n_source, h, volume, values, order, out, used):
    """Rows n_source.. of x, y are the points; rows 0..n_source-1 the particles with ``values`` (n_source × m)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    n_point = x.shape[0] - n_source
    m = values.shape[1]
    for t in prange(n_point):
        i = n_source + t
        m00 = 0.0
        m01 = 0.0
        m02 = 0.0
        m11 = 0.0
        m12 = 0.0
        m22 = 0.0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            if j >= n_source:
                continue
            dx, dy, r = separation(x, y, j, i, len_x, len_y, per_x, per_y)
            w = volume[j] * quintic_w(r, h)
            if w <= 0.0:
                continue
            sx = dx / h
            sy = dy / h
            m00 += w
            m01 += w * sx
            m02 += w * sy
            m11 += w * sx * sx
            m12 += w * sx * sy
            m22 += w * sy * sy
        for c in range(m):
            out[t, c] = np.nan
        if m00 <= 0.0:
            used[t] = -1
            continue
        # first row of M⁻¹ (M symmetric): the cofactors of its first column over det M
        c0 = m11 * m22 - m12 * m12
        c1 = m02 * m12 - m01 * m22
        c2 = m01 * m12 - m02 * m11
        det = m00 * c0 + m01 * c1 + m02 * c2
        if order == 1 and det > SINGULAR_MOMENT * m00 * m00 * m00:
            c0 /= det
            c1 /= det
            c2 /= det
            used[t] = 1
        else:
            c0 = 1.0 / m00
            c1 = 0.0
            c2 = 0.0
            used[t] = 0
        for c in range(m):
            out[t, c] = 0.0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            if j >= n_source:
                continue
            dx, dy, r = separation(x, y, j, i, len_x, len_y, per_x, per_y)
            w = volume[j] * quintic_w(r, h)
            if w <= 0.0:
                continue
            w *= c0 + c1 * dx / h + c2 * dy / h
            for c in range(m):
                out[t, c] += w * values[j, c]


def interpolate(px, py, volume, values, tx, ty, box, h, order: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """The particles' ``values`` (a sequence of arrays over the particles at px, py, with volumes ``volume``)
    at the points tx, ty: ``(out, used)``, out of shape (points, fields), ``used`` per point 1 (first order),
    0 (Shepard) or −1 (no particle within 3h: NaN). Points along a periodic axis are wrapped into the box."""
    from ..sph.neighbors import NeighborList

    if order not in (0, 1):
        raise ValueError(f"order {order!r}: allowed 0 (Shepard) or 1 (first-order corrected)")
    px, py = np.asarray(px, np.float64), np.asarray(py, np.float64)
    tx, ty = np.asarray(tx, np.float64).ravel(), np.asarray(ty, np.float64).ravel()
    if box.periodic_x:
        tx = box.lo_x + np.mod(tx - box.lo_x, box.len_x)
    if box.periodic_y:
        ty = box.lo_y + np.mod(ty - box.lo_y, box.len_y)
    n = px.shape[0]
    x = np.ascontiguousarray(np.concatenate([px, tx]))
    y = np.ascontiguousarray(np.concatenate([py, ty]))
    nl = NeighborList(x.shape[0], box, QUINTIC_SUPPORT * h, 0.0)
    nl.build(x, y)
    vals = np.ascontiguousarray(np.column_stack([np.asarray(v, np.float64) for v in values]))
    out = np.zeros((tx.shape[0], vals.shape[1]))
    used = np.zeros(tx.shape[0], np.int8)
    _interpolate(x, y, box.as_tuple(), nl.start, nl.index, n, float(h), np.ascontiguousarray(volume, np.float64),
                 vals, int(order), out, used)
    return out, used


def frame_fields_at(view, frame, tx, ty, order: int = 1, operators=None) -> dict[str, np.ndarray]:
    """u, v, p and vorticity of one particle frame of a ``render.RunView`` at the points tx, ty (flattened),
    by ``interpolate`` from the fluid and body particles; with the key ``used`` (per point, as ``interpolate``
    returns it)."""
    from .frames import particle_operators

    from .frames import WALL

    ops = operators or particle_operators(frame.x, frame.y, view.phase, view.config, view.setup.box)
    w = ops.vorticity(frame.u, frame.v)
    src = view.phase != WALL
    out, used = interpolate(frame.x[src], frame.y[src], ops.volume[src], (frame.u[src], frame.v[src], frame.p[src],
                                                                          w[src]), tx, ty, view.setup.box,
                            view.config.numerics.h, order)
    return {"u": out[:, 0], "v": out[:, 1], "p": out[:, 2], "vorticity": out[:, 3], "used": used}


def inside_bodies(view, t: float, x, y) -> np.ndarray:
    """Whether each point lies inside a body's outline at time t (the outline ``isph render`` draws, with its
    periodic images)."""
    from ..cases.geometry import inside_shape
    from .frames import body_state

    cfg, dom = view.config, view.config.domain
    x, y = np.asarray(x, float), np.asarray(y, float)
    inside = np.zeros(x.shape, bool)
    for b, (bx, by, theta) in zip(cfg.bodies, body_state(view, t)):
        a, c = b.semi_axes
        angle = math.radians(b.angle) + theta
        for ox in ((-dom.width, 0.0, dom.width) if dom.periodic_x else (0.0,)):
            for oy in ((-dom.height, 0.0, dom.height) if dom.periodic_y else (0.0,)):
                inside |= inside_shape(x, y, (bx + ox, by + oy), a, c, angle)
    return inside


@dataclass
class Grid:
    x: np.ndarray  # cell centres along x
    y: np.ndarray
    dx: float
    dy: float


def regular_grid(config, spacing: float | None) -> Grid:
    """Cell centres over the fluid region [0, W] × [0, H], cells of side ``spacing`` (default Δx) adjusted to
    whole cells per side."""
    dom = config.domain
    s = float(config.numerics.dx if spacing is None else spacing)
    if not math.isfinite(s) or s <= 0.0:
        raise GridError(f"--spacing: {spacing!r} must be a length > 0 (in L; default Δx = {config.numerics.dx:g})")
    if s > min(dom.width, dom.height):
        raise GridError(f"--spacing: {s:g} is larger than the fluid region ({dom.width:g} × {dom.height:g}); "
                        f"allowed: 0 < spacing ≤ {min(dom.width, dom.height):g} (default Δx = {config.numerics.dx:g})")
    nx, ny = max(1, int(round(dom.width / s))), max(1, int(round(dom.height / s)))
    if nx * ny > 50_000_000:
        raise GridError(f"--spacing: {s:g} gives {nx} × {ny} points; allowed: at most 5e7 points")
    dx, dy = dom.width / nx, dom.height / ny
    return Grid((np.arange(nx) + 0.5) * dx, (np.arange(ny) + 0.5) * dy, dx, dy)


def grid_frames(run_path, spacing: float | None = None, times=None, order: int = 1):
    """The chosen frames of a run file on the regular grid, as an ``xarray.Dataset`` (variables on
    (time, y, x), NaN inside bodies, ``mask``); ``times`` as ``isph render --times`` (default: every frame)."""
    import xarray as xr

    from .. import __version__
    from .frames import RenderError, choose_frames, open_run

    run_path = Path(run_path)
    try:
        view = open_run(run_path)
    except RenderError as exc:
        raise GridError(str(exc)) from None
    try:
        if view.dimension == 3:
            raise GridError(f"{run_path}: a 3-D run file (domain.depth set): --grid interpolates onto a 2-D grid "
                            "only; allowed for a 3-D run: isph export --vtk DIR, isph render (a mid-plane slice)")
        try:
            chosen = choose_frames(view.frame_times, "all" if times is None else times, run_path)
        except RenderError as exc:
            raise GridError(str(exc)) from None
        try:
            grid = regular_grid(view.config, spacing)
        except GridError as exc:
            raise GridError(f"{run_path}: {exc}") from None
        gx, gy = np.meshgrid(grid.x, grid.y)
        shape = (len(chosen),) + gx.shape
        data = {name: np.full(shape, np.nan) for name in GRID_FIELDS}
        mask = np.zeros(shape, np.int8)
        for n, k in enumerate(chosen):
            frame = view.frame(k)
            fields = frame_fields_at(view, frame, gx, gy, order)
            body = inside_bodies(view, frame.time, gx, gy)
            keep = ~body & (fields["used"].reshape(gx.shape) >= 0)
            mask[n][body] = MASK_BODY
            for name in ("u", "v", "p", "vorticity"):
                values = fields[name].reshape(gx.shape)
                data[name][n][keep] = values[keep]
            data["speed"][n] = np.hypot(data["u"][n], data["v"][n])
        times_out = view.frame_times[chosen]
        variables = {}
        for name in GRID_FIELDS:
            long_name, units = GRID_ATTRIBUTES[name]
            variables[name] = (("time", "y", "x"), data[name], {"long_name": long_name, "units": units})
        variables["mask"] = (("time", "y", "x"), mask, {
            "long_name": "grid point state", "flag_values": np.array([MASK_FLUID, MASK_BODY], np.int8),
            "flag_meanings": "fluid inside_body"})
        interp = ("first-order corrected SPH (linear-basis moving least squares, quintic kernel, support 3h, "
                  "volumes 1/psi; Shepard where the moment matrix is near singular)" if order == 1 else
                  "Shepard-normalised SPH (quintic kernel, support 3h, volumes 1/psi)")
        ds = xr.Dataset(variables, coords={
            "time": ("time", times_out, {"long_name": "time", "units": "L/U"}),
            "y": ("y", grid.y, {"long_name": "y (cell centre)", "units": "L"}),
            "x": ("x", grid.x, {"long_name": "x (cell centre)", "units": "L"}),
        }, attrs={
            "title": f"particle fields of {run_path.name} on a regular grid",
            "source_run_file": str(run_path),
            "isph_version": __version__,
            "interpolation": interp,
            "smoothing_length_h": float(view.config.numerics.h),
            "particle_spacing": float(view.config.numerics.dx),
            "grid_spacing_x": grid.dx,
            "grid_spacing_y": grid.dy,
            "masked": "every field is NaN where mask = 1 (inside a body's outline at the frame time)",
            "config": str(view.ds.attrs.get("config", "")),
        })
    finally:
        view.close()
    return ds


def export_grid(run_path, out_path, spacing: float | None = None, times=None, order: int = 1) -> tuple[Path, int]:
    """Write ``grid_frames`` to ``out_path`` (NetCDF4, atomically); returns (path, number of frames)."""
    from .atomic import atomic_path

    out_path = Path(out_path)
    ds = grid_frames(run_path, spacing, times, order)
    encoding = {name: {"zlib": True, "complevel": 4} for name in (*GRID_FIELDS, "mask")}
    with atomic_path(out_path, suffix=".nc") as tmp:
        ds.to_netcdf(tmp, mode="w", format="NETCDF4", engine="netcdf4", encoding=encoding)
    return out_path, int(ds.sizes["time"])


__all__ = ["interpolate", "frame_fields_at", "inside_bodies", "regular_grid", "grid_frames", "export_grid",
           "GridError", "GRID_FIELDS"]
