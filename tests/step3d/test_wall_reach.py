"""A sphere whose surface crosses a wall plane ends the 3-D run with an error naming the wall
(``step/space3d/near_contact.py::NearContact3.check_no_overlap``) instead of going on into the wall particles:
without the no-overlap constraint at any crossing, with it at one the constraint could not stop (past
round-off)."""

import pytest

from isphcli.config.models import Contact
from isphcli.step.errors import SimulationUnstable

from .helpers import sphere_solver


def test_a_sphere_clear_of_the_walls_passes():
    solver = sphere_solver(4, 3.0)
    solver.contact.check_no_overlap()


@pytest.mark.parametrize("axis, side", [(2, "low"), (0, "high")])
def test_a_sphere_past_a_wall_plane_stops_the_run_naming_the_wall(axis, side):
    solver = sphere_solver(4, 3.0)
    B, box = solver.bodies, solver.contact.fluid_box
    B.ref[0, axis] = B.radius[0] - 0.01 if side == "low" else box[axis] - B.radius[0] + 0.01
    with pytest.raises(SimulationUnstable, match=f"{side} wall normal to axis {'xyz'[axis]}"):
        solver.contact.check_no_overlap()
    B.ref[0, axis] = B.radius[0] + 0.01 if side == "low" else box[axis] - B.radius[0] - 0.01
    solver.contact.check_no_overlap()


def test_with_the_no_overlap_constraint_a_crossing_past_round_off_stops_the_run():
    solver = sphere_solver(4, 3.0, contact=Contact(no_overlap=True))
    B, dx = solver.bodies, solver.settings.dx
    B.ref[0, 2] = B.radius[0] - 1e-7 * dx  # touching to round-off
    solver.contact.check_no_overlap()
    B.ref[0, 2] = B.radius[0] - 1e-5 * dx
    with pytest.raises(SimulationUnstable, match="low wall normal to axis z.*could not stop it"):
        solver.contact.check_no_overlap()
