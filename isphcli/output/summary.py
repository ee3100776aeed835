"""Summaries of a run shared by ``isph info`` and ``isph run``'s own lines: what ``numerics.resolution``
counts, and how far the flow is from divergence-free against the flow's rate."""

from __future__ import annotations

import numpy as np

# max |∇·u| over the flow's rate above which `isph run` and `isph info` warn (docs/render.md, Incompressibility):
# the SDD at D/Δx = 8 and 10 keeps to 0.03 to 0.08 %; a body turning in shear at D/Δx = 8 does not
# (configs/sdr.yaml 8.7 %, the r = 2 ellipse of docs/own_case.md 18.7 %)
DIVERGENCE_WARNING = 0.05


def flow_rate(config) -> tuple[str, float]:
    """The rate ∇·u is measured against: the walls' shear rate γ̇ where they slide past each other, else U/L = 1."""
    ph, dom = config.physics, config.domain
    shear = abs(ph.wall_velocity_top - ph.wall_velocity_bottom) / dom.height
    return ("γ̇", shear) if shear > 0 and not dom.periodic_y else ("U/L", 1.0)


def divergence_summary(time, max_divergence, config, mean_divergence=None) -> tuple[str, bool] | None:
    """``(text, warn)`` on the sampled |∇·u| relative to ``flow_rate``, leaving out the sample at the first time
    (the initial field, before any projection): the largest of the per-sample maxima over the fluid particles,
    and the mean over the fluid particles (``mean_divergence``) averaged over the samples. A run file written
    before ``mean_divergence`` was recorded has only the maxima: their mean over the samples is given instead,
    and said to be that."""
    t = np.asarray(time, dtype=float)
    d = np.asarray(max_divergence, dtype=float)
    if t.size == 0 or d.size != t.size:
        return None
    m = None if mean_divergence is None else np.asarray(mean_divergence, dtype=float)
    if m is not None and m.size != t.size:
        m = None
    keep = (t > t[0]) & np.isfinite(d) & (np.isfinite(m) if m is not None else True)
    if not keep.any():
        return None
    label, rate = flow_rate(config)
    peak = float(d[keep].max())
    warn = peak > DIVERGENCE_WARNING * rate
    if m is not None:
        mean = float(m[keep].mean())
        what = "mean over the fluid particles"
    else:
        mean = float(d[keep].mean())
        what = "mean of the samples' max (no mean_divergence recorded)"
    text = (f"max |∇·u| {peak:.3g} = {100 * peak / rate:.3g} % of {label} = {rate:g}, {what} "
            f"{mean:.3g} = {100 * mean / rate:.3g} %")
    if warn:
        text += f"; WARNING: above {100 * DIVERGENCE_WARNING:g} %"
    return text, warn


def resolution_label(config) -> str:
    """What numerics.resolution counts per Δx: D (a disc's diameter), A (an ellipse's major axis), else L."""
    shapes = {b.shape.value for b in config.bodies}
    return {frozenset({"disc"}): "D", frozenset({"ellipse"}): "A"}.get(frozenset(shapes), "L")
