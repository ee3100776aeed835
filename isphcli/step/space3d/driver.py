"""A small driver of the 3-D step: a sphere's time series (its centre's height z, its vertical velocity w and
its angular velocity vector ω, and the hydrodynamic force on it) from t = 0 to an end time, for tests and benchmarks
from Python; a config runs the step through ``simulation.run_simulation`` (docs/cases.md, ten Cate)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .solver import StepSolver3


@dataclass(frozen=True)
class SphereSeries:
    """One row per step, the state after it; row 0 is t = 0."""

    t: np.ndarray
    z: np.ndarray  # the sphere's centre height
    w: np.ndarray  # its vertical velocity
    omega: np.ndarray  # (steps + 1, 3)
    force: np.ndarray  # (steps + 1, 3): the step's hydrodynamic force diagnostic (zero in row 0)
    steps: int


def run_sphere(solver: StepSolver3, end: float, body: int = 0, max_steps: int | None = None) -> SphereSeries:
    """Advance ``solver`` by its own time step (Eq. 18) until t reaches ``end`` (the last step shortened to land
    on it) or ``max_steps`` steps, and return body ``body``'s series."""
    B, R = solver.bodies, solver.rigid
    t = 0.0
    times, z, w, omega, force = [0.0], [float(B.ref[body, 2])], [float(B.velocity[body, 2])], \
        [B.omega[body].copy()], [np.zeros(3)]
    steps = 0
    while t < end * (1.0 - 1e-12) and (max_steps is None or steps < max_steps):
        dt = min(solver.time_step(), end - t)
        solver.advance(dt)
        t += dt
        steps += 1
        times.append(t)
        z.append(float(B.ref[body, 2]))
        w.append(float(B.velocity[body, 2]))
        omega.append(B.omega[body].copy())
        force.append(R.body_force[body].copy())
    return SphereSeries(np.array(times), np.array(z), np.array(w), np.array(omega), np.array(force), steps)
