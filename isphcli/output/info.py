"""``isph info RUN.nc``: what a run was, how it ended and the final state of its bodies, in one screen.

Everything comes from the run file: its attributes (status, steps, wall time, version), its stored
config (case, resolution, scheme, λ_μ, Re, end time) and the last sample of the body series. Nothing is
computed from the particle frames, so it answers at once even for a large file.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from .summary import divergence_summary, resolution_label


def _num(value, digits: int = 6) -> str:
    try:
        value = float(value)
    except (TypeError, ValueError):
        return str(value)
    if not math.isfinite(value):
        return str(value)
    return f"{value:.{digits}g}"


def _duration(seconds) -> str:
    from ..progress import format_duration

    try:
        return format_duration(float(seconds))
    except (TypeError, ValueError):
        return "?"


def describe(path: str | os.PathLike) -> str:
    """The summary text of the run file at ``path``; ``RunFileError`` naming the file if it is not one."""
    from ..config.loading import read_resolved
    from .runfile import read_run_file

    path = Path(path)
    ds = read_run_file(path)
    try:
        a = ds.attrs
        config = read_resolved(str(a.get("config", "")))
        lines: list[str] = []
        add = lines.append
        title = a.get("title") or (config.title if config else "")
        label = " — ".join(part for part in (str(a.get("case") or ""), str(title or "")) if part)
        add(f"{path}" + (f": {label}" if label else ""))

        phase = np.asarray(ds["particle_phase"].values)
        counts = {name: int(np.sum(phase == k)) for k, name in enumerate(("fluid", "solid", "wall"))}
        n_body = int(ds.sizes.get("body", 0))
        add(f"  particles   {int(a.get('particles', phase.size)):,}: {counts['fluid']:,} fluid, "
            f"{counts['solid']:,} solid, {counts['wall']:,} wall; {n_body} bod{'y' if n_body == 1 else 'ies'}")
        if config is not None:
            num, dom = config.numerics, config.domain
            periodic = [axis for axis, on in (("x", dom.periodic_x), ("y", dom.periodic_y)) if on]
            sides = (dom.width, dom.height) if config.dimension == 2 else (dom.width, dom.depth, dom.height)
            add(f"  domain      {' × '.join(_num(v) for v in sides)}" + (" (3-D)" if config.dimension == 3 else "")
                + (f", periodic in {' and '.join(periodic)}" if periodic else ", walls all round")
                + f"; {resolution_label(config)}/Δx = {_num(num.resolution)}, h/Δx = {_num(num.h_ratio)}")
            add(f"  scheme      {num.scheme.value}, λ_μ = {_num(num.viscosity_ratio)}, viscous {num.viscous.value}, "
                f"CFL ξ = {_num(num.cfl)}, shifting ε = {_num(num.shifting)}, pressure {num.pressure_solver.value}")
            groups = config.dimensionless_groups()
            add("  physics     " + ", ".join(
                f"{label} = {_num(groups[key])}" for key, label in
                (("reynolds", "Re"), ("density_ratio", "λ_ρ"), ("froude", "Fr")) if key in groups)
                + f"; gravity ({', '.join(_num(g) for g in config.physics.gravity)})")
            add(f"  time        end {_num(config.time.end)}, samples every {_num(config.time.interval)}"
                + (f", frames every {_num(config.time.frame_interval)}" if config.time.frame_interval else ""))
        else:
            groups = ", ".join(f"{k} = {_num(a[k])}" for k in ("reynolds", "density_ratio", "viscosity_ratio",
                                                                 "froude") if k in a)
            add(f"  config      not readable by this version (written by isph {a.get('isph_version', '?')}); {groups}")

        times = np.asarray(ds["time"].values, dtype=float)
        frames = np.asarray(ds["frame_time"].values, dtype=float)
        final_t = float(a.get("final_time", times[-1] if times.size else float("nan")))
        add(f"  ended       {a.get('status', '?')} at t = {_num(final_t)} after {int(a.get('steps', 0)):,} steps")
        rate = a.get("particle_steps_per_s")
        add(f"  wall time   {_duration(a.get('wall_time_s'))} (compile {_duration(a.get('compile_time_s', 0.0))})"
            + (f", {_num(rate, 3)} particle-steps/s" if rate is not None else ""))
        add(f"  written     {a.get('created', '?')} by isph {a.get('isph_version', '?')}")
        add(f"  stored      {times.size} samples"
            + (f" (t = {_num(times[0])} to {_num(times[-1])})" if times.size else "")
            + f", {frames.size} particle frames"
            + (f" (t = {', '.join(_num(t, 4) for t in frames)})" if 0 < frames.size <= 8 else
               f" (t = {_num(frames[0])} to {_num(frames[-1])})" if frames.size else ""))
        if config is not None and "max_divergence" in ds:
            summary = divergence_summary(times, ds["max_divergence"].values, config,
                                         ds["mean_divergence"].values if "mean_divergence" in ds else None)
            if summary is not None:
                add(f"  ∇·u         {summary[0]}")
        if n_body:
            names = [str(b) for b in ds["body"].values]
            if times.size:
                add(f"  bodies at t = {_num(times[-1])}:")
                if "body_z" in ds:  # a 3-D run: z and w, the angular velocity's components, no angle
                    keys = ("body_x", "body_y", "body_z", "body_u", "body_v", "body_w", "body_omega_x",
                            "body_omega_y", "body_omega_z")
                    header = ("body", "x [L]", "y [L]", "z [L]", "u [U]", "v [U]", "w [U]", "ω_x [U/L]", "ω_y [U/L]",
                              "ω_z [U/L]")
                else:
                    keys = ("body_x", "body_y", "body_u", "body_v", "body_omega", "body_theta")
                    header = ("body", "x [L]", "y [L]", "u [U]", "v [U]", "ω [U/L]", "θ [rad]")
                rows = []
                last = {k: np.asarray(ds[k].values, dtype=float).reshape(times.size, n_body)[-1] for k in keys}
                for b, name in enumerate(names):
                    rows.append((name,) + tuple(_num(last[k][b], 5) for k in keys))
                widths = [max(len(r[c]) for r in rows + [header]) for c in range(len(header))]
                fmt = lambda r: "    " + "  ".join(  # noqa: E731
                    r[c].ljust(widths[c]) if c == 0 else r[c].rjust(widths[c]) for c in range(len(r)))
                add(fmt(header))
                lines.extend(fmt(r) for r in rows)
            else:
                add(f"  bodies      {', '.join(names)} (no samples)")
        return "\n".join(lines)
    finally:
        ds.close()


__all__ = ["describe"]
