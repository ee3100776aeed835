"""Near contact of a sphere with the walls in the 3-D step (``step/space3d/near_contact.py``): nothing acts on a
sphere far from every wall, and a heavy sphere dropped near the bottom lands and comes to rest there, its gap
never below ``contact.no_overlap_gap``, the run going on to its end (docs/space3d.md, Near contact)."""

from __future__ import annotations

import numpy as np
import pytest

from isphcli.cases.space3d import sphere_in_box
from isphcli.config.models import Contact
from isphcli.step.space3d import StepSolver3
from isphcli.step.space3d.settings import default_numerics

from .helpers import sphere_solver

NUMERICS = dict(viscous="implicit", viscosity_ratio=100.0, body_mass="geometric")
# lubrication, a wall repulsion and the no-overlap constraint all on
EVERY_MODEL = Contact(model="lubrication", wall_stiffness=5.0, no_overlap=True)
# lubrication (no repulsion: the particle stiffness and so the wall's are 0) and the no-overlap constraint
LUBRICATION = Contact(model="lubrication", no_overlap=True)


def dropped_sphere(contact=LUBRICATION, gap=0.3, density_ratio=5.0):
    """A sphere of λ_ρ = 5 (d/Δx = 4, Re = 10) released at rest ``gap`` above the bottom of a 2-d cube."""
    setup = sphere_in_box(4, box_size=(2.0, 2.0, 2.0), centre_height=0.5 + gap)
    return StepSolver3(setup, reynolds=10.0, density_ratio=density_ratio, numerics=default_numerics(**NUMERICS),
                       contact=contact)


def test_a_sphere_far_from_the_walls_meets_no_contact_action():
    """At the centre of a 3-d cube the sphere's gaps (1 d) are beyond every model's reach: three steps with every
    model on are bitwise those with none, and no step counts as one with contact."""
    plain = sphere_solver(4, 3.0, density_ratio=2.0, reynolds=10.0)
    touched = sphere_solver(4, 3.0, density_ratio=2.0, reynolds=10.0, contact=EVERY_MODEL)
    assert touched.contact.step_limit() is None
    for _ in range(3):
        for solver in (plain, touched):
            solver.advance(solver.time_step())
    a, b = plain.restart_state(), touched.restart_state()
    for key in a:
        if key != "solver.wall_gap_min":
            assert np.array_equal(a[key], b[key]), key
    assert touched.contact.contact_steps[0] == 0 and not np.any(touched.contact.contact_force)
    assert np.any(touched.bodies.velocity != 0.0)


def test_the_repulsion_limits_the_step_only_near_a_wall():
    near, far = dropped_sphere(EVERY_MODEL, gap=0.05), dropped_sphere(EVERY_MODEL, gap=0.45)
    assert far.contact.step_limit() is None
    mass, k = near.fields.body_mass[0], 4.0 * 5.0 / near.settings.contact_range
    assert near.contact.step_limit() == pytest.approx(np.sqrt(mass / k), rel=1e-14)


@pytest.mark.parametrize("contact", [LUBRICATION, Contact(model="none", no_overlap=True)],
                         ids=["lubrication", "none"])
def test_a_heavy_sphere_lands_on_the_bottom_and_rests_there_without_overlap(contact):
    """A sphere five times as dense as the fluid falls 0.3 d onto the bottom (at up to 0.38 U with lubrication,
    0.45 U without, landing at step 17 and 16): its gap, sampled after every step, never goes below the
    no-overlap gap (to round-off), the run reaches its 60th step, and the sphere rests on the bottom at that
    gap (|U| at round-off: the constraint stops the approach and nothing lifts it). At rest the contact force
    balances the fluid's and the body force's, to the difference between the rigid projection's weights 1/ψ
    and the masses that the force diagnostic sums (measured 0.09 %)."""
    solver = dropped_sphere(contact)
    floor = solver.settings.no_overlap_gap
    assert floor == pytest.approx(0.01 * 0.25)
    gaps, speeds = [], []
    for _ in range(60):
        solver.advance(solver.time_step())
        gaps.append(solver.bodies.ref[0, 2] - 0.5)
        speeds.append(solver.bodies.velocity[0, 2])
    assert min(gaps) >= floor - 1e-12
    assert min(speeds) < -0.2  # it did fall
    assert gaps[-1] == pytest.approx(floor, abs=1e-12) and abs(speeds[-1]) < 1e-12
    assert solver.contact.contact_steps[0] > 30
    support, load = solver.contact.contact_force[0, 2], solver.rigid.body_force[0, 2]
    assert support > 0.0 and abs(support + load) < 0.01 * abs(load)
