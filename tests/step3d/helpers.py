"""The small 3-D set-ups of the step's tests: a sphere of d/Δx = 4 (33 particles) in a closed cube a few
diameters across, and the cube without it (cases/space3d.py); a triply periodic cube of fluid alone, which
``cases/space3d.py`` does not build (its set-ups are closed boxes), for the stages run at fixed positions."""

from __future__ import annotations

import numpy as np

from isphcli.cases.space3d import Setup3, closed_box, sphere_in_box
from isphcli.particles import FLUID
from isphcli.sph.space3d.neighbors import Box3
from isphcli.step.space3d import StepSolver3
from isphcli.step.space3d.settings import default_numerics


def sphere_solver(resolution=4, box=3.0, density_ratio=2.0, reynolds=100.0, reduced_gravity=True, **numerics):
    """A sphere at the centre of a closed cube of side ``box`` diameters; λ_μ = 100 and the body's mass from its
    fill (body_mass 'geometric') unless ``numerics`` says otherwise."""
    setup = sphere_in_box(resolution, box_size=(box, box, box), centre_height=0.5 * box)
    options = dict(viscous="implicit", viscosity_ratio=100.0, body_mass="geometric")
    options.update(numerics)
    return StepSolver3(setup, reynolds=reynolds, density_ratio=density_ratio, reduced_gravity=reduced_gravity,
                       numerics=default_numerics(**options))


def box_solver(across=8, reduced_gravity=False, **numerics):
    """The unit cube of fluid, ``across`` sites per side, ρ_f = 1, g = 1 along −z, Re = 1 (the 2-D
    configs/hydrostatic.yaml in 3-D)."""
    setup = closed_box(across, (1.0, 1.0, 1.0))
    return StepSolver3(setup, reynolds=1.0, density_ratio=1.0, reduced_gravity=reduced_gravity,
                       numerics=default_numerics(**numerics))


def periodic_cube(across, length=1.0, jitter=0.0, seed=0) -> Setup3:
    """The simple cubic lattice ((i+½)Δx, (j+½)Δx, (k+½)Δx), Δx = ``length``/``across``, h = Δx, filling the
    periodic cube [0, ``length``)³ with fluid: no walls, no body. ``jitter`` moves each coordinate by up to
    ``jitter``·Δx (uniform, seeded), wrapped into the cube."""
    dx = length / across
    sites = (np.arange(across) + 0.5) * dx
    x, y, z = (a.ravel().copy() for a in np.meshgrid(sites, sites, sites, indexing="ij"))
    if jitter:
        rng = np.random.default_rng(seed)
        for a in (x, y, z):
            a += jitter * dx * rng.uniform(-1.0, 1.0, a.size)
            a %= length
    n = x.size
    zeros = np.zeros(n)
    side = (float(length),) * 3
    return Setup3(x=x, y=y, z=z, phase=np.full(n, FLUID, np.int8), body=np.full(n, -1, np.int32),
                  volume=np.full(n, dx ** 3), offset_x=zeros, offset_y=zeros.copy(), offset_z=zeros.copy(),
                  wall_axis=np.full(n, -1, np.int8), wall_plane=zeros.copy(), body_start=np.zeros(1, np.int64),
                  body_particles=np.zeros(0, np.int64), ref=np.zeros((0, 3)), diameter=1.0,
                  box=Box3(0.0, 0.0, 0.0, *side, True, True, True), dx=dx, h=dx, layers=0,
                  counts=(across,) * 3, box_size=side, fluid_box=side, walls=())
