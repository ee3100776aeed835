"""Reading a run file's particle frames for the pictures and the gridded fields (``render``, ``grid``): the frames
and body series of a run (``open_run``), the choice of frames, the corrected particle operators at a frame and
the bodies' placement at any time. A 3-D run's frame holds z and w too, and the particles near the mid-plane
slice the pictures draw (``mid_plane``)."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..sph.pairs import ParticleOperators

DEFAULT_FRAMES = 5
FLUID, SOLID, WALL = 0, 1, 2


class RenderError(Exception):
    """Bad input to ``isph render`` (no frames, unknown field, time outside the run, ...); names the file."""


# ------------------------------------------------------------------------------------------ reading


@dataclass
class Frame:
    index: int
    time: float
    x: np.ndarray
    y: np.ndarray
    u: np.ndarray
    v: np.ndarray
    p: np.ndarray
    # 3-D only: z, the z-velocity, the plane y = plane_y drawn and the indices of the particles within one
    # spacing of it (``mid_plane``)
    z: np.ndarray | None = None
    w: np.ndarray | None = None
    plane_y: float | None = None
    drawn: np.ndarray | None = None


@dataclass
class RunView:
    """What the pictures need from a run file: config, phases, body series, frame access."""

    path: Path
    ds: object
    config: object
    frame_times: np.ndarray
    phase: np.ndarray
    body_time: np.ndarray
    body_x: np.ndarray
    body_y: np.ndarray
    body_theta: np.ndarray
    body_z: np.ndarray | None = None  # 3-D only
    _setup: object = field(default=None, repr=False)
    _initial: object = field(default=None, repr=False)

    @property
    def dimension(self) -> int:
        return self.config.dimension

    def frame(self, k: int) -> Frame:
        ds = self.ds
        get = lambda name: np.asarray(ds[name][k].values, dtype=np.float64)  # one frame, not the whole array  # noqa: E731
        frame = Frame(k, float(self.frame_times[k]), get("particle_x"), get("particle_y"), get("particle_u"),
                      get("particle_v"), get("particle_p"))
        if self.dimension == 3:
            frame.z, frame.w = get("particle_z"), get("particle_w")
            frame.plane_y = plane_y(self, frame.time)
            frame.drawn = mid_plane(frame.y, frame.plane_y, self.setup.dx)
        return frame

    @property
    def setup(self):
        """The case's initial set-up (its box, spacing, walls): ``cases.builders.build`` in 2-D,
        ``cases.space3d.setup_from_config`` in 3-D."""
        if self._setup is None:
            if self.dimension == 3:
                from ..cases.space3d import setup_from_config

                self._setup = setup_from_config(self.config)
            else:
                from ..cases.builders import build

                self._setup = build(self.config)
        return self._setup

    def close(self) -> None:
        self.ds.close()


def open_run(path: str | os.PathLike) -> RunView:
    """Open a run file for rendering; ``RenderError`` (naming the file) when it cannot be rendered."""
    from ..config.loading import read_resolved
    from .runfile import RunFileError, read_run_file

    path = Path(path)
    try:
        ds = read_run_file(path)
    except RunFileError as exc:
        raise RenderError(str(exc)) from None
    try:
        n_frame = int(ds.sizes.get("frame", 0))
        if n_frame == 0:
            raise RenderError(f"{path}: the run file has no particle frames (output.particle_frames was false, "
                              "or the run stopped before its first frame)")
        config = read_resolved(str(ds.attrs.get("config", "")))
        if config is None:
            raise RenderError(f"{path}: the config stored in the run file cannot be read by this version of isph "
                              f"(written by isph {ds.attrs.get('isph_version', '?')})")
        n_body = int(ds.sizes.get("body", 0))
        if n_body != len(config.bodies):
            raise RenderError(f"{path}: the run file has {n_body} bodies but its config {len(config.bodies)}")
        n_time = int(ds.sizes.get("time", 0))
        series = lambda name: np.asarray(ds[name].values, dtype=np.float64).reshape(n_time, n_body)  # noqa: E731
        view = RunView(
            path=path, ds=ds, config=config,
            frame_times=np.asarray(ds["frame_time"].values, dtype=np.float64),
            phase=np.asarray(ds["particle_phase"].values, dtype=np.int8),
            body_time=np.asarray(ds["time"].values, dtype=np.float64),
            body_x=series("body_x"), body_y=series("body_y"), body_theta=series("body_theta"),
            body_z=series("body_z") if config.dimension == 3 else None,
        )
        if config.dimension == 3 and "particle_z" not in ds.variables:
            raise RenderError(f"{path}: a 3-D run file without particle_z and particle_w: its frames cannot be drawn")
    except BaseException:
        ds.close()
        raise
    return view


def parse_times(text: str | None, path: Path) -> list[float] | str | None:
    """``--times``: None (default frames), ``"all"``, or a list of numbers; ``RenderError`` otherwise."""
    if text is None:
        return None
    if text.strip().lower() == "all":
        return "all"
    values = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        try:
            value = float(part)
        except ValueError:
            raise RenderError(f"{path}: --times: {part!r} is not a number; give times such as 2,4,6 "
                              "(or 'all' for every frame)") from None
        if not math.isfinite(value):
            raise RenderError(f"{path}: --times: {part!r} is not a finite time")
        values.append(value)
    if not values:
        raise RenderError(f"{path}: --times: no times given; give times such as 2,4,6 (or 'all')")
    return values


def _frames_text(times: np.ndarray) -> str:
    if times.size <= 8:
        listed = ", ".join(f"{t:.6g}" for t in times)
    else:
        listed = ", ".join(f"{t:.6g}" for t in times[:3]) + ", …, " + ", ".join(f"{t:.6g}" for t in times[-2:])
    return f"{times.size} frame(s) at t = {listed}"


def choose_frames(frame_times: np.ndarray, times, path: Path, count: int = DEFAULT_FRAMES) -> list[int]:
    """Indices of the frames to draw: the nearest stored frame to each requested time (a time outside
    [first frame, last frame] is an error), every frame for ``"all"``, or ``count`` spread over the run."""
    n = frame_times.size
    if times is None:
        if n <= count:
            return list(range(n))
        return sorted(set(int(round(k)) for k in np.linspace(0, n - 1, count)))
    if isinstance(times, str):
        return list(range(n))
    lo, hi = float(frame_times.min()), float(frame_times.max())
    tol = 1e-6 * max(1.0, abs(hi))
    chosen = []
    for t in times:
        if t < lo - tol or t > hi + tol:
            raise RenderError(f"{path}: --times: t = {t:.6g} is outside the run's frames, t = {lo:.6g} to {hi:.6g}"
                              f"\n  {_frames_text(frame_times)}")
        k = int(np.argmin(np.abs(frame_times - t)))
        if k not in chosen:
            chosen.append(k)
    return chosen


# ------------------------------------------------------------------------------------------- fields


def particle_operators(x, y, phase, config, box) -> ParticleOperators:
    """``sph.pairs.ParticleOperators`` at the positions x, y of a frame, with the solid phase's colour and the
    run's Laplacian normalisation."""
    from ..config.models import LaplacianNormalisation

    by_moment = config.numerics.laplacian_normalisation is LaplacianNormalisation.second_moment
    return ParticleOperators.at(x, y, box, config.numerics.h, colour=(np.asarray(phase) == SOLID),
                                by_moment=by_moment)


def plane_y(view: RunView, t: float) -> float:
    """The y of a 3-D run's picture plane at time ``t``: the sphere's centre (its series interpolated), or the
    middle of the fluid box's depth when the case has no body."""
    if view.config.bodies:
        if view.body_time.size == 0:
            return float(view.config.bodies[0].center[1])
        return float(np.interp(t, view.body_time, view.body_y[:, 0]))
    return 0.5 * float(view.setup.fluid_box[1])


def mid_plane(y: np.ndarray, plane: float, dx: float) -> np.ndarray:
    """Indices of the particles within one spacing of the plane y = ``plane`` (|y − plane| ≤ Δx): every particle
    that can be the nearest one, within Δx, to a point of the plane, which is what a picture's pixel shows. (A
    band of half a spacing leaves holes where the lattice's layers sit on its faces, as they do when the plane
    lies midway between two layers, and the particles drift across them.)"""
    return np.flatnonzero(np.abs(np.asarray(y) - plane) <= dx)


def body_state(view: RunView, t: float) -> list[tuple[float, float, float]]:
    """(x, y, θ) of every body at time ``t``, interpolated linearly in the body series (unwrapped across a
    periodic boundary, and wrapped back)."""
    cfg = view.config
    out = []
    tt = view.body_time
    for k in range(len(cfg.bodies)):
        xs, ys, th = view.body_x[:, k], view.body_y[:, k], view.body_theta[:, k]
        if tt.size == 0:
            b = cfg.bodies[k]
            out.append((b.center[0], b.center[1], 0.0))
            continue
        xs = _unwrap(xs, cfg.domain.width) if cfg.domain.periodic_x else xs
        ys = _unwrap(ys, cfg.domain.height) if cfg.domain.periodic_y else ys
        x, y, theta = (float(np.interp(t, tt, s)) for s in (xs, ys, th))
        if cfg.domain.periodic_x:
            x %= cfg.domain.width
        if cfg.domain.periodic_y:
            y %= cfg.domain.height
        out.append((x, y, theta))
    return out


def _unwrap(values: np.ndarray, length: float) -> np.ndarray:
    jumps = np.diff(values)
    shift = np.concatenate([[0.0], np.cumsum(-length * np.round(jumps / length))])
    return values + shift
