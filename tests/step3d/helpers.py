"""The small 3-D set-ups of the step's tests: a sphere of d/Δx = 4 (33 particles) in a closed cube a few
diameters across, and the cube without it (cases/space3d.py)."""

from __future__ import annotations

from isphcli.cases.space3d import closed_box, sphere_in_box
from isphcli.step.space3d import StepSolver3
from isphcli.step.space3d.settings import default_numerics


def sphere_solver(resolution=4, box=3.0, density_ratio=2.0, reynolds=100.0, reduced_gravity=True, contact=None,
                  **numerics):
    """A sphere at the centre of a closed cube of side ``box`` diameters; λ_μ = 100 and the body's mass from its
    fill (body_mass 'geometric') unless ``numerics`` says otherwise; ``contact`` a config's near-contact section
    (None: no model, no no-overlap constraint)."""
    setup = sphere_in_box(resolution, box_size=(box, box, box), centre_height=0.5 * box)
    options = dict(viscous="implicit", viscosity_ratio=100.0, body_mass="geometric")
    options.update(numerics)
    return StepSolver3(setup, reynolds=reynolds, density_ratio=density_ratio, reduced_gravity=reduced_gravity,
                       numerics=default_numerics(**options), contact=contact)


def box_solver(across=8, reduced_gravity=False, **numerics):
    """The unit cube of fluid, ``across`` sites per side, ρ_f = 1, g = 1 along −z, Re = 1 (the 2-D
    configs/hydrostatic.yaml in 3-D)."""
    setup = closed_box(across, (1.0, 1.0, 1.0))
    return StepSolver3(setup, reynolds=1.0, density_ratio=1.0, reduced_gravity=reduced_gravity,
                       numerics=default_numerics(**numerics))
