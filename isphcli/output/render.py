"""Pictures of a run file's particle frames: vorticity, speed, pressure or phase, with the bodies drawn.

Each picture is a raster in which every pixel takes the value of its nearest particle (a Voronoi
mosaic of the particles, nothing interpolated), so a pixel's colour is exactly one particle's value
through the colour map; pixels farther than one particle spacing Δx from every particle stay white.
Wall particles are grey. The bodies' outlines (disc or ellipse of the config, placed at the body series'
centre and rotated by the initial angle plus θ, interpolated to the frame time) are drawn on top, with
the centre and a radius along the body's initial major axis, which shows the rotation.

Vorticity ω = ∂v/∂x − ∂u/∂y is computed from the stored velocities with the method's corrected gradient
(Eq. 13) over the frame's positions: number density ψ (Eq. 6), V = 1/ψ, correction tensor a⁻¹ (Eq. 17),
smoothing length and box of the stored config, as the solver's step computes them.

A 3-D run (``domain.depth`` set) is drawn as the slice y = y_c through the sphere's centre (the middle of the
depth without a body), in the x-z plane, with the sphere's outline: each pixel of the plane takes the value of
its nearest particle in 3-D (the slice of the particles' 3-D Voronoi mosaic), white beyond Δx, among the
particles within Δx of the plane (``frames.mid_plane``, ``nearest_particle_slice``). Its vorticity is the
component normal to the picture, ω_⊥ = ∂w/∂x − ∂u/∂z (counter-clockwise in the picture positive, x to the
right and z up: −ω_y), by the 3-D corrected gradient (``plane_vorticity``); its speed is the whole
|u| = √(u² + v² + w²). The undisturbed flows (``--relative``) and the streamlines need the 2-D interpolation
and are refused there (``check_3d``).

Figures use matplotlib's Agg back end (no display needed). ``render`` is the one entry point.
"""

from __future__ import annotations

import math
import os
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from .frames import (  # noqa: F401  (re-exported: the render API reads and draws through these)
    DEFAULT_FRAMES, FLUID, SOLID, WALL, Frame, ParticleOperators, RenderError, RunView, body_state, choose_frames,
    mid_plane, open_run, parse_times, particle_operators,
)

FIELDS = ("vorticity", "speed", "pressure", "dynamic_pressure", "phase")
# --relative: the undisturbed flow subtracted (docs/render.md, Relative to the undisturbed flow)
RELATIVE = ("initial", "shear", "channel")
RELATIVE_STYLE = {
    "vorticity": "vorticity ω − ω₀ [U/L]",
    "speed": "disturbance speed |u − u₀| [U]",
    "pressure": "pressure p − p₀ [ρ_f U²]",
    "dynamic_pressure": "dynamic pressure, minus the undisturbed one [ρ_f U²]",
}
RELATIVE_TITLE = {"initial": "relative to the initial frame's flow", "shear": "relative to plane Couette shear",
                  "channel": "relative to the steady channel flow"}
STREAMLINE_POINTS = 160  # streamline grid: cells of side max(Δx, longest side / STREAMLINE_POINTS)
# field -> (colour-bar label, colour map)
FIELD_STYLE = {
    "vorticity": ("vorticity ω [U/L]", "RdBu_r"),
    "speed": ("speed |u| [U]", "viridis"),
    "pressure": ("pressure p [ρ_f U²]", "cividis"),
    "dynamic_pressure": ("dynamic pressure p − ρ_f g·r [ρ_f U²]", "coolwarm"),
    "phase": ("phase", None),
}
# a 3-D run's slice: the component of ω normal to the x-z picture, and the whole speed
FIELD_STYLE_3D = {**FIELD_STYLE, "vorticity": ("vorticity ω_⊥ = ∂w/∂x − ∂u/∂z [U/L]", "RdBu_r"),
                  "speed": ("speed |u| = √(u² + v² + w²) [U]", "viridis")}
PHASE_COLOURS = ("#bcd7ee", "#e08a2c", "#9e9e9e")  # fluid, solid, wall
PHASE_NAMES = ("fluid", "solid", "wall")
WALL_RGBA = (0.62, 0.62, 0.62, 1.0)
VOID_RGBA = (1.0, 1.0, 1.0, 1.0)
DEFAULT_DPI = 120


def vorticity(x, y, u, v, phase, config, box) -> np.ndarray:
    """ω = ∂v/∂x − ∂u/∂y at every particle with the corrected gradient of Eq. (13), as the step computes it
    (``particle_operators``)."""
    return particle_operators(x, y, phase, config, box).vorticity(u, v)


def plane_vorticity(view: RunView, frame: Frame) -> np.ndarray:
    """ω_⊥ = ∂w/∂x − ∂u/∂z (= −ω_y) at a 3-D frame's drawn particles (``frame.drawn``), with the 3-D corrected
    gradient of Eq. (13) (``sph.space3d.pairs.ParticleOperators3``: ψ with its self term, V = 1/ψ, a⁻¹ of Eq. 17)
    over the particles within the kernel's reach of the slice, which hold every neighbour of a drawn particle."""
    from ..config.models import LaplacianNormalisation
    from ..sph.space3d.kernels import QUINTIC_SUPPORT
    from ..sph.space3d.pairs import ParticleOperators3

    setup = view.setup
    near = np.flatnonzero(np.abs(frame.y - frame.plane_y) <= setup.dx + QUINTIC_SUPPORT * setup.h)
    by_moment = view.config.numerics.laplacian_normalisation is LaplacianNormalisation.second_moment
    ops = ParticleOperators3.at(frame.x[near], frame.y[near], frame.z[near], setup.box, setup.h,
                                colour=(view.phase[near] == SOLID), by_moment=by_moment)
    du, dw = ops.gradient(frame.u[near]), ops.gradient(frame.w[near])
    drawn_in_near = np.searchsorted(near, frame.drawn)  # both sorted, the drawn particles among the near ones
    return (dw[0] - du[2])[drawn_in_near]


def hydrostatic_pressure3(view: RunView, frame: Frame) -> np.ndarray:
    """ρ_f g·(r − r_top) at a 3-D frame's drawn particles, r_top the fluid box's face that g points away from
    (what ``StepSolver3.reported_pressure`` adds back with the reduced gravity form)."""
    out = np.zeros(frame.drawn.size)
    for g, r, top in zip(map(float, view.config.physics.gravity), (frame.x, frame.y, frame.z), view.setup.fluid_box):
        if g != 0.0:
            out += g * (r[frame.drawn] - (top if g < 0 else 0.0))
    return out


def drawn_phase(view: RunView, frame: Frame) -> np.ndarray:
    """The phases of the particles a picture of ``frame`` draws: all of them in 2-D, the slice's in 3-D."""
    return view.phase if frame.drawn is None else view.phase[frame.drawn]


def check_3d(view: RunView, relative: str | None, streamlines: bool) -> None:
    """``RenderError`` for the options a 3-D run's slice does not have (they need the 2-D interpolation)."""
    if view.dimension != 3:
        return
    allowed = f"allowed for a 3-D run: --field {'|'.join(FIELDS)}, --times, --out, --animate, --dpi, --fps, --range"
    if relative is not None:
        raise RenderError(f"{view.path}: --relative {relative}: a 3-D run is drawn as a mid-plane slice, and the "
                          f"undisturbed flows need the 2-D interpolation; {allowed}")
    if streamlines:
        raise RenderError(f"{view.path}: --streamlines: a 3-D run is drawn as a mid-plane slice, and the streamlines "
                          f"need the 2-D interpolation; {allowed}")


def hydrostatic_pressure(config, x, y) -> np.ndarray:
    """ρ_f g·(r − r_ref) along the walled axes, r_ref the fluid's upper surface: what ``gravity_form:
    reduced`` adds back to the solved pressure (none along a periodic axis, where it does not exist)."""
    gx, gy = map(float, config.physics.gravity)
    dom = config.domain
    out = np.zeros_like(x)
    if gx != 0.0 and not dom.periodic_x:
        out += gx * (x - (dom.width if gx < 0 else 0.0))
    if gy != 0.0 and not dom.periodic_y:
        out += gy * (y - (dom.height if gy < 0 else 0.0))
    return out


def check_relative(view: RunView, name: str, relative: str | None) -> None:
    """``RenderError`` unless ``relative`` (None, or one of ``RELATIVE``) can be drawn for field ``name``."""
    if relative is None:
        return
    where = f"{view.path}: --relative {relative}"
    if relative not in RELATIVE:
        raise RenderError(f"{view.path}: --relative: {relative!r} is not an undisturbed flow; allowed values: "
                          f"{', '.join(RELATIVE)}")
    if name == "phase":
        raise RenderError(f"{where}: --field phase has no undisturbed value; allowed with --relative: "
                          f"{', '.join(f for f in FIELDS if f != 'phase')}")
    if relative == "initial":
        return
    ph, dom = view.config.physics, view.config.domain
    slide = ph.wall_velocity_top != ph.wall_velocity_bottom
    if dom.periodic_y or not dom.periodic_x:
        raise RenderError(f"{where}: the domain is not a channel (walls at y = 0 and y = height, periodic along x), "
                          "so it has no plane shear or channel flow; allowed here: initial")
    if relative == "shear" and not slide:
        raise RenderError(f"{where}: the walls do not slide (wall_velocity_bottom = wall_velocity_top = "
                          f"{ph.wall_velocity_top:g}): there is no plane Couette flow; allowed here: initial"
                          + (", channel" if ph.gravity[0] != 0.0 else ""))
    if relative == "channel" and not (slide or ph.gravity[0] != 0.0):
        raise RenderError(f"{where}: neither sliding walls nor a body force along x: the channel flow is rest; "
                          "allowed here: initial")


def undisturbed(view: RunView, relative: str, x, y) -> dict[str, np.ndarray]:
    """u, v, p and vorticity of the undisturbed flow ``relative`` at the points x, y.

    ``initial``: the run's first stored frame, interpolated to the points (``grid.frame_fields_at``,
    first-order corrected). ``shear``: plane Couette flow from the wall speeds, u₀ = u_b + (u_t − u_b) y/H.
    ``channel``: the steady channel flow under the walls and the body force f along x,
    u₀ = u_b + (u_t − u_b) y/H + ½ Re f y (H − y). For both, v₀ = 0, ω₀ = −du₀/dy and p₀ the hydrostatic
    pressure ρ_f g·(r − r_top) along the walled axis (the undisturbed pressure up to a constant)."""
    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    if relative == "initial":
        from .grid import frame_fields_at

        if view._initial is None:
            first = view.frame(0)
            view._initial = (first, particle_operators(first.x, first.y, view.phase, view.config, view.setup.box))
        first, ops = view._initial
        got = frame_fields_at(view, first, x, y, operators=ops)
        return {k: got[k].reshape(x.shape) for k in ("u", "v", "p", "vorticity")}
    cfg = view.config
    ub, ut, height = cfg.physics.wall_velocity_bottom, cfg.physics.wall_velocity_top, cfg.domain.height
    f = cfg.physics.gravity[0] if relative == "channel" else 0.0
    re = cfg.physics.reynolds
    u0 = ub + (ut - ub) * y / height + 0.5 * re * f * y * (height - y)
    dudy = (ut - ub) / height + 0.5 * re * f * (height - 2.0 * y)
    return {"u": u0, "v": np.zeros_like(y), "p": hydrostatic_pressure(cfg, x, y), "vorticity": -dudy}


def field_values(view: RunView, frame: Frame, name: str, relative: str | None = None) -> np.ndarray:
    """The field ``name`` at the particles a picture of ``frame`` draws (all in 2-D, the slice in 3-D)."""
    if name not in FIELDS:
        raise RenderError(f"{view.path}: --field: {name!r} is not a field; allowed values: {', '.join(FIELDS)}")
    if frame.drawn is not None:
        check_3d(view, relative, False)
        return _slice_values(view, frame, name)
    if relative is not None:
        base = undisturbed(view, relative, frame.x, frame.y)
        if name == "vorticity":
            return field_values(view, frame, name) - base["vorticity"]
        if name == "speed":
            return np.hypot(frame.u - base["u"], frame.v - base["v"])
        if name in ("pressure", "dynamic_pressure"):
            return frame.p - base["p"]  # the hydrostatic parts of p and p₀ cancel in the difference
        raise RenderError(f"{view.path}: --relative: the field {name!r} has no undisturbed value")
    if name == "vorticity":
        return vorticity(frame.x, frame.y, frame.u, frame.v, view.phase, view.config, view.setup.box)
    if name == "speed":
        return np.hypot(frame.u, frame.v)
    if name == "pressure":
        return frame.p
    if name == "dynamic_pressure":
        return frame.p - hydrostatic_pressure(view.config, frame.x, frame.y)
    return view.phase.astype(np.float64)


def _slice_values(view: RunView, frame: Frame, name: str) -> np.ndarray:
    """``field_values`` of a 3-D frame: at its drawn particles."""
    k = frame.drawn
    if name == "vorticity":
        return plane_vorticity(view, frame)
    if name == "speed":
        return np.sqrt(frame.u[k] ** 2 + frame.v[k] ** 2 + frame.w[k] ** 2)
    if name == "pressure":
        return frame.p[k]
    if name == "dynamic_pressure":
        return frame.p[k] - hydrostatic_pressure3(view, frame)
    return view.phase[k].astype(np.float64)


def frame_limits(name: str, values: np.ndarray, phase: np.ndarray) -> tuple[float, float] | None:
    """One frame's share of the colour limits, from its fluid particles (None if it has none finite):
    the 99.5th percentile of |ω|, the 99.8th of the speed, the 0.5th and 99.5th of a pressure."""
    fluid = phase == FLUID
    if not fluid.any():
        fluid = phase != WALL
    v = np.asarray(values)[fluid]
    v = v[np.isfinite(v)]
    if v.size == 0:
        return None
    if name == "vorticity":
        return 0.0, float(np.percentile(np.abs(v), 99.5))
    if name == "speed":
        return 0.0, float(np.percentile(v, 99.8))
    lo, hi = np.percentile(v, [0.5, 99.5])
    return float(lo), float(hi)


def combine_limits(name: str, stats: Sequence[tuple[float, float] | None]) -> tuple[float, float]:
    """Limits shared by every picture of a render: the widest of the frames' ``frame_limits``, so that a
    few extreme particles at a body's surface do not wash out the wake, and a frame at rest does not
    narrow the range of the others; symmetric about 0 for the vorticity and the dynamic pressure."""
    if name == "phase":
        return -0.5, 2.5
    stats = [s for s in stats if s is not None]
    if not stats:
        return (0.0, 1.0) if name == "speed" else (-1.0, 1.0)
    lo, hi = min(s[0] for s in stats), max(s[1] for s in stats)
    if name in ("vorticity", "speed"):
        m = hi if hi > 0 else 1.0
        return (-m, m) if name == "vorticity" else (0.0, m)
    if name == "dynamic_pressure":
        m = max(abs(lo), abs(hi)) or 1.0
        return -m, m
    if hi <= lo:
        lo, hi = lo - 0.5, hi + 0.5
    return lo, hi


def colour_limits(name: str, samples: Sequence[np.ndarray], phase: np.ndarray) -> tuple[float, float]:
    """``combine_limits`` of the ``frame_limits`` of the given frames' values."""
    return combine_limits(name, [frame_limits(name, v, phase) for v in samples])


class FieldCache:
    """A field's values by frame, computed once and kept while they fit in ``budget`` values (recomputed
    from the run file beyond it, so that memory stays bounded for long renders of large runs)."""

    def __init__(self, view: RunView, name: str, budget: int = 25_000_000, relative: str | None = None):
        self.view, self.name, self.budget, self.relative = view, name, budget, relative
        self.kept: dict[int, np.ndarray] = {}

    def get(self, k: int, frame: Frame | None = None) -> np.ndarray:
        if k in self.kept:
            return self.kept[k]
        values = field_values(self.view, frame if frame is not None else self.view.frame(k), self.name,
                              self.relative)
        if (len(self.kept) + 1) * values.size <= self.budget:
            self.kept[k] = values
        return values


# ------------------------------------------------------------------------------------------ drawing


def picture_extent(config, setup=None) -> tuple[float, float, float, float]:
    """x0, x1, y0, y1 of the picture: the fluid region and its wall layers (no walls on a periodic axis); for a
    3-D run (``setup`` its ``Setup3``) x0, x1, z0, z1 of the x-z slice, the fluid box and its wall layers."""
    if config.dimension == 3:
        wall = setup.layers * setup.dx
        return -wall, setup.fluid_box[0] + wall, -wall, setup.fluid_box[2] + wall
    num, dom = config.numerics, config.domain
    wall = num.layers * num.dx
    px, py = (0.0 if dom.periodic_x else wall), (0.0 if dom.periodic_y else wall)
    return -px, dom.width + px, -py, dom.height + py


def nearest_particle_raster(x, y, extent, shape, periodic, lengths, reach):
    """Index of the nearest particle at every pixel centre of a raster (row 0 at the top); −1 where no
    particle lies within ``reach``. Periodic axes are handled with ghost copies near the edges."""
    from scipy.spatial import cKDTree

    x0, x1, y0, y1 = extent
    ny, nx = shape
    px = x0 + (np.arange(nx) + 0.5) * (x1 - x0) / nx
    py = y1 - (np.arange(ny) + 0.5) * (y1 - y0) / ny
    gx, gy = np.meshgrid(px, py)
    pts_x, pts_y, ids = np.asarray(x, float), np.asarray(y, float), np.arange(len(x))
    for axis in (0, 1):
        if not periodic[axis]:
            continue
        c = pts_x if axis == 0 else pts_y
        lo, hi = (x0, x1) if axis == 0 else (y0, y1)
        near_lo, near_hi = c < lo + 2 * reach, c > hi - 2 * reach
        shifted = [(near_lo, lengths[axis]), (near_hi, -lengths[axis])]
        add_x, add_y, add_id = [pts_x], [pts_y], [ids]
        for mask, d in shifted:
            add_x.append(pts_x[mask] + (d if axis == 0 else 0.0))
            add_y.append(pts_y[mask] + (d if axis == 1 else 0.0))
            add_id.append(ids[mask])
        pts_x, pts_y, ids = np.concatenate(add_x), np.concatenate(add_y), np.concatenate(add_id)
    tree = cKDTree(np.column_stack([pts_x, pts_y]))
    dist, nearest = tree.query(np.column_stack([gx.ravel(), gy.ravel()]), distance_upper_bound=reach)
    found = np.isfinite(dist)
    out = np.full(dist.shape, -1, np.int64)
    out[found] = ids[nearest[found]]
    return out.reshape(ny, nx)


def nearest_particle_slice(x, y, z, plane, extent, shape, reach):
    """Index (into x, y, z) of the particle nearest in 3-D to every pixel centre (x, ``plane``, z) of a raster of
    the x-z plane (row 0 at the top); −1 where no particle lies within ``reach``."""
    from scipy.spatial import cKDTree

    x0, x1, z0, z1 = extent
    nz, nx = shape
    px = x0 + (np.arange(nx) + 0.5) * (x1 - x0) / nx
    pz = z1 - (np.arange(nz) + 0.5) * (z1 - z0) / nz
    gx, gz = np.meshgrid(px, pz)
    out = np.full(gx.size, -1, np.int64)
    if len(x) == 0:
        return out.reshape(nz, nx)
    tree = cKDTree(np.column_stack([x, y, z]))
    dist, nearest = tree.query(np.column_stack([gx.ravel(), np.full(gx.size, float(plane)), gz.ravel()]),
                               distance_upper_bound=reach)
    found = np.isfinite(dist)
    out[found] = nearest[found]
    return out.reshape(nz, nx)


@dataclass
class Layout:
    fig_w: float
    fig_h: float
    axes: tuple[float, float, float, float]  # left, bottom, width, height in figure fraction
    colourbar: tuple[float, float, float, float]
    raster: tuple[int, int]  # rows, columns
    title_chars: int


def layout(extent, dpi: int, longest_in: float = 6.5) -> Layout:
    """Axes sized to the picture's aspect (longest side ``longest_in`` inches), a colour bar on the right,
    two title lines on top; the raster has one pixel per output pixel."""
    x0, x1, y0, y1 = extent
    w, h = x1 - x0, y1 - y0
    scale = longest_in / max(w, h)
    ax_w, ax_h = w * scale, h * scale
    left, right, bottom, top, bar_gap, bar_w = 0.75, 1.35, 0.55, 0.8, 0.15, 0.18
    fig_w = max(left + ax_w + right, 4.5)
    fig_h = bottom + ax_h + top
    # whole pixels, so that the saved picture is exactly fig_w·dpi × fig_h·dpi
    fig_w, fig_h = math.ceil(fig_w * dpi) / dpi, math.ceil(fig_h * dpi) / dpi
    left = left + (fig_w - (left + ax_w + right)) / 2.0
    axes = (left / fig_w, bottom / fig_h, ax_w / fig_w, ax_h / fig_h)
    bar = ((left + ax_w + bar_gap) / fig_w, bottom / fig_h, bar_w / fig_w, ax_h / fig_h)
    raster = (max(1, int(round(ax_h * dpi))), max(1, int(round(ax_w * dpi))))
    return Layout(fig_w, fig_h, axes, bar, raster, max(30, int(fig_w * 72 / 6.2)))


class FramePainter:
    """One figure, redrawn for each frame (PNG files and animations share it)."""

    def __init__(self, view: RunView, name: str, limits: tuple[float, float], dpi: int, relative: str | None = None,
                 streamlines: bool = False):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.colors as mcolors
        import matplotlib.pyplot as plt
        from matplotlib.patches import Ellipse

        self.view, self.name, self.dpi, self.relative = view, name, dpi, relative
        self.streamlines, self.stream_artists = streamlines, []
        cfg = view.config
        self.three_d = view.dimension == 3
        self.style = FIELD_STYLE_3D if self.three_d else FIELD_STYLE
        self.extent = picture_extent(cfg, view.setup if self.three_d else None)
        self.layout = lay = layout(self.extent, dpi)
        self.fig = plt.figure(figsize=(lay.fig_w, lay.fig_h), dpi=dpi)
        self.ax = self.fig.add_axes(lay.axes)
        self.cax = self.fig.add_axes(lay.colourbar)
        label, cmap_name = self.style[name]
        if relative is not None:
            label = RELATIVE_STYLE[name]
        if name == "phase":
            self.cmap = mcolors.ListedColormap(PHASE_COLOURS)
            self.norm = mcolors.BoundaryNorm([-0.5, 0.5, 1.5, 2.5], 3)
        else:
            self.cmap = plt.get_cmap(cmap_name)
            self.norm = mcolors.Normalize(*limits)
        mappable = plt.cm.ScalarMappable(norm=self.norm, cmap=self.cmap)
        bar = self.fig.colorbar(mappable, cax=self.cax)
        if name == "phase":
            bar.set_ticks([0, 1, 2])
            bar.set_ticklabels(list(PHASE_NAMES))
        else:
            bar.set_label(label)
        x0, x1, y0, y1 = self.extent
        rows, cols = lay.raster
        self.image = self.ax.imshow(np.ones((rows, cols, 4)), extent=(x0, x1, y0, y1), origin="upper",
                                    interpolation="nearest", aspect="equal")
        self.ax.set_xlim(x0, x1)
        self.ax.set_ylim(y0, y1)
        self.ax.set_xlabel("x [L]")
        self.ax.set_ylabel("z [L]" if self.three_d else "y [L]")
        dom = cfg.domain
        if self.three_d:
            self._slice_frame(view, cfg)
            return
        self.periodic = (dom.periodic_x, dom.periodic_y)
        self.lengths = (dom.width, dom.height)
        # the fluid region's boundary (the walls' inner faces)
        self.ax.plot([0, dom.width, dom.width, 0, 0], [0, 0, dom.height, dom.height, 0], color="0.35", lw=0.5)
        self.bodies = []
        for b in cfg.bodies:
            a, c = b.semi_axes
            copies = []
            for ox in ((-dom.width, 0.0, dom.width) if dom.periodic_x else (0.0,)):
                for oy in ((-dom.height, 0.0, dom.height) if dom.periodic_y else (0.0,)):
                    outline = Ellipse((0, 0), 2 * a, 2 * c, angle=b.angle, fill=False, edgecolor="black", lw=1.0)
                    self.ax.add_patch(outline)
                    (spoke,) = self.ax.plot([], [], color="black", lw=0.8)
                    (centre,) = self.ax.plot([], [], marker="+", color="black", ms=6, mew=1.0, ls="none")
                    copies.append((ox, oy, outline, spoke, centre))
            self.bodies.append((b, a, copies))
        self.title = self.fig.text(0.5, 1.0 - 0.12 / lay.fig_h, "", ha="center", va="top", fontsize=9.5)

    def _slice_frame(self, view: RunView, cfg) -> None:
        """The 3-D slice's fixed parts: the fluid box's outline in x-z and the sphere's outline, a circle."""
        from matplotlib.patches import Circle

        setup = view.setup
        self.periodic, self.lengths = (False, False), (setup.fluid_box[0], setup.fluid_box[2])
        w, h = self.lengths
        self.ax.plot([0, w, w, 0, 0], [0, 0, h, h, 0], color="0.35", lw=0.5)
        self.bodies = []
        for b in cfg.bodies:
            outline = Circle((0, 0), 0.5 * b.diameter, fill=False, edgecolor="black", lw=1.0)
            self.ax.add_patch(outline)
            (centre,) = self.ax.plot([], [], marker="+", color="black", ms=6, mew=1.0, ls="none")
            self.bodies.append((outline, centre))
        self.title = self.fig.text(0.5, 1.0 - 0.12 / self.layout.fig_h, "", ha="center", va="top", fontsize=9.5)

    def raster_rgba(self, frame: Frame, values: np.ndarray) -> np.ndarray:
        """The picture's pixels: each its nearest drawn particle's value through the colour map."""
        if self.three_d:
            d = frame.drawn
            nearest = nearest_particle_slice(frame.x[d], frame.y[d], frame.z[d], frame.plane_y, self.extent,
                                             self.layout.raster, reach=self.view.setup.dx)
        else:
            nearest = nearest_particle_raster(frame.x, frame.y, self.extent, self.layout.raster, self.periodic,
                                              self.lengths, reach=self.view.config.numerics.dx)
        phase = drawn_phase(self.view, frame)
        rgba = np.empty(nearest.shape + (4,))
        void = nearest < 0
        idx = np.where(void, 0, nearest)
        rgba[:] = self.cmap(self.norm(values[idx]))
        if self.name != "phase":
            rgba[phase[idx] == WALL] = WALL_RGBA
        rgba[void] = VOID_RGBA
        return rgba

    def draw(self, frame: Frame, values: np.ndarray) -> None:
        self.image.set_data(self.raster_rgba(frame, values))
        if self.three_d:
            self._draw_sphere(frame)
            return
        for (b, a, copies), (bx, by, theta) in zip(self.bodies, body_state(self.view, frame.time)):
            angle = math.radians(b.angle) + theta
            for ox, oy, outline, spoke, centre in copies:
                cx, cy = bx + ox, by + oy
                outline.set_center((cx, cy))
                outline.set_angle(math.degrees(angle))
                spoke.set_data([cx, cx + a * math.cos(angle)], [cy, cy + a * math.sin(angle)])
                centre.set_data([cx], [cy])
        cfg = self.view.config
        head = cfg.label
        head = textwrap.shorten(head, width=2 * self.layout.title_chars, placeholder=" …")
        lines = textwrap.wrap(head, self.layout.title_chars)[:2]
        label = FIELD_STYLE[self.name][0] if self.relative is None else RELATIVE_STYLE[self.name]
        label = label.split(" [")[0]
        if self.relative is not None:
            label += f" ({RELATIVE_TITLE[self.relative]})"
        if self.streamlines:
            label += ", streamlines" + (" of u − u₀" if self.relative is not None else "")
        lines.append(f"{label} at t = {frame.time:.4g}")
        if self.streamlines:
            self.draw_streamlines(frame)
        self.title.set_text("\n".join(lines))

    def _draw_sphere(self, frame: Frame) -> None:
        """A 3-D frame's sphere (its centre's x and z from the body series at the frame time) and title."""
        view = self.view
        for k, (outline, centre) in enumerate(self.bodies):
            cx, cz = (float(np.interp(frame.time, view.body_time, s[:, k])) for s in (view.body_x, view.body_z))
            outline.set_center((cx, cz))
            centre.set_data([cx], [cz])
        head = textwrap.shorten(view.config.label, width=2 * self.layout.title_chars, placeholder=" …")
        lines = textwrap.wrap(head, self.layout.title_chars)[:2]
        label = self.style[self.name][0].split(" [")[0]
        lines.append(f"{label}, slice y = {frame.plane_y:.4g}, at t = {frame.time:.4g}")
        self.title.set_text("\n".join(lines))

    def streamline_grid(self):
        """Cell centres over the fluid region for the streamlines: cells of side max(Δx, longest side / 160)."""
        from .grid import regular_grid

        dom = self.view.config.domain
        return regular_grid(self.view.config, max(self.view.config.numerics.dx,
                                                  max(dom.width, dom.height) / STREAMLINE_POINTS))

    def streamline_velocity(self, frame: Frame):
        """(x, y, u, v) on the streamline grid: the frame's velocity interpolated (``grid.frame_fields_at``),
        less the undisturbed flow's with ``--relative``; masked inside the bodies."""
        from .grid import frame_fields_at, inside_bodies

        g = self.streamline_grid()
        gx, gy = np.meshgrid(g.x, g.y)
        got = frame_fields_at(self.view, frame, gx, gy)
        u, v = got["u"].reshape(gx.shape), got["v"].reshape(gx.shape)
        if self.relative is not None:
            base = undisturbed(self.view, self.relative, gx, gy)
            u, v = u - base["u"], v - base["v"]
        bad = inside_bodies(self.view, frame.time, gx, gy) | ~np.isfinite(u) | ~np.isfinite(v)
        return g.x, g.y, np.ma.array(u, mask=bad), np.ma.array(v, mask=bad)

    def draw_streamlines(self, frame: Frame) -> None:
        for artist in self.stream_artists:
            artist.remove()
        gx, gy, u, v = self.streamline_velocity(frame)
        before = set(self.ax.get_children())
        if np.ma.count(u) and float(np.ma.max(np.hypot(u, v))) > 0.0:
            self.ax.streamplot(gx, gy, u, v, density=1.3, color="0.1", linewidth=0.6, arrowsize=0.7,
                               zorder=3)
        self.stream_artists = [a for a in self.ax.get_children() if a not in before]

    def pixel(self, x: float, y: float) -> tuple[int, int]:
        """(row, column) in the saved picture of the point (x, y) in data coordinates."""
        px, py = self.ax.transData.transform((x, y))
        height = int(round(self.fig.bbox.height))
        return int(height - py), int(px)

    def save(self, path: Path) -> None:
        from .atomic import atomic_path

        with atomic_path(path, suffix=path.suffix) as tmp:
            self.fig.savefig(tmp, dpi=self.dpi, format=path.suffix.lstrip(".") or "png")

    def close(self) -> None:
        import matplotlib.pyplot as plt

        plt.close(self.fig)


# ------------------------------------------------------------------------------------------ driving


def picture_name(name: str, relative: str | None = None) -> str:
    """The field part of the pictures' names: ``vorticity``, or ``vorticity-relative-shear``."""
    return name if relative is None else f"{name}-relative-{relative}"


def frame_file_name(stem: str, name: str, t: float, t_max: float) -> str:
    width = len(str(int(abs(t_max)))) + 4
    return f"{stem}_{name}_t{t:0{width}.3f}.png"


def check_animation_path(path: Path, run_path: Path) -> str:
    """'pillow' or 'ffmpeg' for the animation at ``path``; ``RenderError`` when it cannot be written."""
    from matplotlib import animation

    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise RenderError(f"{run_path}: --animate {path}: unknown animation type {path.suffix or '(none)'!r}; "
                          "allowed: .gif (pillow) or .mp4 (ffmpeg)")
    if path.is_dir():
        raise RenderError(f"{run_path}: --animate {path}: is a directory; give a file name such as wake.gif")
    if not path.parent.is_dir():
        raise RenderError(f"{run_path}: --animate {path}: the directory {path.parent} does not exist")
    if suffix == ".mp4":
        if not animation.writers.is_available("ffmpeg"):
            raise RenderError(f"{run_path}: --animate {path}: .mp4 needs ffmpeg, which matplotlib cannot find "
                              "on this machine; install ffmpeg (or set animation.ffmpeg_path), or write a .gif")
        return "ffmpeg"
    return "pillow"


@dataclass
class RenderResult:
    pictures: list[Path]
    animation: Path | None
    frames: list[int]
    limits: tuple[float, float]


def render(run_path: str | os.PathLike, *, field_name: str = "vorticity", times=None, out_dir=None,
           animate=None, dpi: int = DEFAULT_DPI, fps: float = 4.0, limits: tuple[float, float] | None = None,
           pictures: bool = True, progress: Callable[[str, int], None] | None = None, relative: str | None = None,
           streamlines: bool = False) -> RenderResult:
    """Draw ``field_name`` for the chosen frames: a PNG per frame into ``out_dir`` (when ``pictures``) and,
    with ``animate``, one animation over the same frames; with ``relative`` (one of ``RELATIVE``) the field
    less that undisturbed flow's, with ``streamlines`` the velocity's streamlines on top. ``progress(kind, total)``
    is called once with the number of drawings to come and then ``progress("advance", 1)`` after each."""
    run_path = Path(run_path)
    if field_name not in FIELDS:
        raise RenderError(f"{run_path}: --field: {field_name!r} is not a field; allowed values: {', '.join(FIELDS)}")
    if dpi < 20 or dpi > 1200:
        raise RenderError(f"{run_path}: --dpi: {dpi} is out of range; allowed: 20 to 1200")
    if fps <= 0:
        raise RenderError(f"{run_path}: --fps: {fps:g} must be > 0")
    if limits is not None and not (limits[0] < limits[1]):
        raise RenderError(f"{run_path}: --range: {limits[0]:g},{limits[1]:g}: LO must be below HI")
    writer_kind = check_animation_path(Path(animate), run_path) if animate is not None else None
    out = Path(out_dir) if out_dir is not None else None
    if pictures:
        if out is None:
            raise RenderError(f"{run_path}: no output directory given")
        if out.exists() and not out.is_dir():
            raise RenderError(f"{run_path}: --out {out}: is a file; give a directory")
    view = open_run(run_path)
    try:
        check_3d(view, relative, streamlines)
        check_relative(view, field_name, relative)
        chosen = choose_frames(view.frame_times, times, run_path)
        if pictures:
            try:
                out.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise RenderError(f"{run_path}: --out {out}: cannot create the directory: "
                                  f"{exc.strerror or exc}") from None
        total = len(chosen) * ((1 if pictures else 0) + (1 if writer_kind else 0) + (0 if limits else 1))
        if progress:
            progress("total", total)
        values = FieldCache(view, field_name, relative=relative)
        if limits is None:
            # every frame's field first: the colour limits are shared by all the pictures
            stats = []
            for k in chosen:
                frame = view.frame(k)
                stats.append(frame_limits(field_name, values.get(k, frame), drawn_phase(view, frame)))
                if progress:
                    progress("advance", 1)
            lim = combine_limits(field_name, stats)
        else:
            lim = limits
        painter = FramePainter(view, field_name, lim, dpi, relative, streamlines)
        written: list[Path] = []
        movie = None
        try:
            stem = _safe_stem(run_path)
            t_max = float(view.frame_times.max())
            if pictures:
                for k in chosen:
                    frame = view.frame(k)
                    painter.draw(frame, values.get(k, frame))
                    path = out / frame_file_name(stem, picture_name(field_name, relative), frame.time, t_max)
                    try:
                        painter.save(path)
                    except OSError as exc:
                        raise RenderError(f"{run_path}: {path}: cannot be written: {exc.strerror or exc}") from None
                    written.append(path)
                    if progress:
                        progress("advance", 1)
            if writer_kind:
                movie = _animate(painter, view, chosen, values, Path(animate), writer_kind, fps, dpi, run_path,
                                 progress)
        finally:
            painter.close()
    finally:
        view.close()
    return RenderResult(written, movie, chosen, lim)


def _animate(painter, view, chosen, values, path: Path, kind: str, fps: float, dpi: int, run_path: Path,
             progress) -> Path:
    from matplotlib import animation

    from .atomic import atomic_path

    writer = animation.PillowWriter(fps=fps) if kind == "pillow" else animation.FFMpegWriter(fps=fps)
    try:
        with atomic_path(path, suffix=path.suffix) as tmp:
            with writer.saving(painter.fig, str(tmp), dpi):
                for k in chosen:
                    frame = view.frame(k)
                    painter.draw(frame, values.get(k, frame))
                    writer.grab_frame()
                    if progress:
                        progress("advance", 1)
    except OSError as exc:
        raise RenderError(f"{run_path}: --animate {path}: cannot be written: {exc.strerror or exc}") from None
    return path


def _safe_stem(path: Path) -> str:
    stem = path.stem if path.name != "run.nc" else (path.parent.name or "run")
    return "".join(ch if ch.isalnum() or ch in "._=-" else "_" for ch in stem)


def default_out_dir(run_path: str | os.PathLike, field_name: str, relative: str | None = None) -> Path:
    """``<run stem>_<field>/`` (``<run stem>_<field>-relative-<flow>/`` with ``--relative``) in the current
    directory."""
    return Path.cwd() / f"{_safe_stem(Path(run_path))}_{picture_name(field_name, relative)}"


def progress_reporter(enabled: bool):
    """A rich progress bar on standard error (a context manager and a ``progress`` callback), or nothing."""
    import contextlib

    if not enabled:
        return contextlib.nullcontext(), None
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    bar = Progress(TextColumn("isph render"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                   console=Console(stderr=True), transient=True)
    task = bar.add_task("render", total=None)

    def callback(kind: str, amount: int) -> None:
        if kind == "total":
            bar.update(task, total=amount)
        else:
            bar.advance(task, amount)

    return bar, callback


def stderr_is_terminal() -> bool:
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


__all__ = ["render", "RenderError", "FIELDS", "vorticity", "open_run", "choose_frames", "FramePainter",
           "field_values", "colour_limits", "body_state", "picture_extent", "default_out_dir", "particle_operators",
           "undisturbed", "RELATIVE", "plane_vorticity", "drawn_phase"]
