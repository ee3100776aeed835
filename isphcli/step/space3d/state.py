"""The 3-D step's particles and bodies, made from a ``cases.space3d.Setup3``: the counterparts of
``particles.ParticleSet`` and ``particles.Bodies`` with z and the vector ω, the orientation a unit quaternion
(``sph/space3d/rigid.py``). Restart state as a whole, as in 2-D (``StepSolver3.STATE_OWNERS``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...cases.space3d import Setup3
from ...particles import FLUID, SOLID, WALL


@dataclass
class ParticleSet3:
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    u: np.ndarray
    v: np.ndarray
    w: np.ndarray
    p: np.ndarray  # pressure (the dynamic pressure with the reduced gravity form)
    phase: np.ndarray  # int8: FLUID, SOLID, WALL
    body: np.ndarray  # int32: body index, −1 off the bodies
    rest_density: np.ndarray  # ρ⁰ of the particle's phase
    offset_x: np.ndarray  # body-frame offset from the body's reference point (0 off the bodies)
    offset_y: np.ndarray
    offset_z: np.ndarray

    @property
    def count(self) -> int:
        return int(self.x.shape[0])

    def counts_by_phase(self) -> dict[str, int]:
        return {"fluid": int(np.sum(self.phase == FLUID)), "solid": int(np.sum(self.phase == SOLID)),
                "wall": int(np.sum(self.phase == WALL))}


@dataclass
class Bodies3:
    """Per-body state, one row per body; particle membership in CSR (``start``, ``particles``)."""

    names: list[str]
    start: np.ndarray  # (bodies + 1,) int64
    particles: np.ndarray  # int64
    ref: np.ndarray  # (bodies, 3): the reference point X (the centre)
    velocity: np.ndarray  # (bodies, 3): U of X
    omega: np.ndarray  # (bodies, 3)
    q: np.ndarray  # (bodies, 4): orientation, the unit quaternion from the set-up's frame
    free: np.ndarray  # bool: moves with the fluid, else held at its prescribed motion
    prescribed_velocity: np.ndarray  # (bodies, 3)
    prescribed_omega: np.ndarray  # (bodies, 3)
    radius: np.ndarray  # the sphere's radius
    volume: np.ndarray  # the body's geometric volume: its fill's Σ V_k/n_k = πd³/6

    @property
    def count(self) -> int:
        return len(self.names)


def from_setup(setup: Setup3, density_ratio: float) -> tuple[ParticleSet3, Bodies3]:
    """The particles at rest (u = 0, p = 0) and the bodies free at rest, with ρ⁰ = λ_ρ on the bodies and 1
    elsewhere (ρ_f = 1, as in 2-D's ``cases.builders.build``)."""
    n = setup.n
    rest_density = np.where(setup.phase == SOLID, float(density_ratio), 1.0).astype(np.float64)
    particles = ParticleSet3(
        x=setup.x.copy(), y=setup.y.copy(), z=setup.z.copy(), u=np.zeros(n), v=np.zeros(n), w=np.zeros(n),
        p=np.zeros(n), phase=setup.phase.copy(), body=setup.body.copy(), rest_density=rest_density,
        # the body-frame offsets never change: the set-up's own arrays rather than copies (24 B a particle)
        offset_x=setup.offset_x, offset_y=setup.offset_y, offset_z=setup.offset_z)
    count = setup.ref.shape[0]
    starts = setup.body_start
    volume = np.array([float(np.sum(setup.volume[setup.body_particles[starts[k]:starts[k + 1]]]))
                       for k in range(count)])
    q = np.zeros((count, 4))
    q[:, 0] = 1.0
    bodies = Bodies3(
        names=[f"sphere{k}" for k in range(count)], start=setup.body_start.copy(),
        particles=setup.body_particles.copy(), ref=setup.ref.copy(), velocity=np.zeros((count, 3)),
        omega=np.zeros((count, 3)), q=q, free=np.ones(count, np.bool_), prescribed_velocity=np.zeros((count, 3)),
        prescribed_omega=np.zeros((count, 3)), radius=np.full(count, 0.5 * setup.diameter), volume=volume)
    return particles, bodies
