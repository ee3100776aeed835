"""With no contact model in 3-D, a sphere whose surface crosses a wall plane ends the run with an error
(``step/space3d/near_contact.py::NearContact3.check_no_overlap``) instead of going on into the wall particles."""

import pytest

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
