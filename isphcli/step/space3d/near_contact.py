"""Stage 6 in 3-D, near contact: none yet. The 2-D repulsion, lubrication and no-overlap constraint
(``step/near_contact.py``, ``sph/contact.py``) have no 3-D counterpart (docs/space3d.md, The 3-D time step);
this stage keeps contact's place in the sequence of stages, sets no time-step limit and applies nothing. Since
nothing keeps a sphere out of a wall, ``check_no_overlap`` ends the run with an error once a sphere's surface
has passed a wall plane, rather than letting it go on into the wall particles."""

from __future__ import annotations

import numpy as np

from ..errors import SimulationUnstable


class NearContact3:
    SETUP = ("fluid_box",)
    STATE = ()

    def __init__(self, fields, fluid_box=None):
        self.fields = fields
        # the walls' planes: the fluid box's faces, at 0 and at its side along each axis
        self.fluid_box = None if fluid_box is None else np.asarray(fluid_box, np.float64)

    def step_limit(self) -> float | None:
        return None

    def repel(self, dt) -> bool:
        """No repulsion in 3-D: acts on nothing."""
        return False

    def constrain(self, dt) -> bool:
        """No lubrication or no-overlap constraint in 3-D: acts on nothing."""
        return False

    def check_no_overlap(self) -> None:
        """A sphere whose surface has crossed a wall plane (gap below zero) ends the run: with no contact model the
        result past that point is not the method's (docs/space3d.md, The 3-D time step)."""
        B = self.fields.bodies
        if self.fluid_box is None or not B.count:
            return
        gaps = np.minimum(B.ref, self.fluid_box - B.ref) - B.radius[:, None]
        k, axis = np.unravel_index(np.argmin(gaps), gaps.shape)
        if gaps[k, axis] < 0.0:
            side = "low" if B.ref[k, axis] < 0.5 * self.fluid_box[axis] else "high"
            raise SimulationUnstable(
                f"body {k} reached the {side} wall normal to axis {'xyz'[axis]} (gap {gaps[k, axis]:.3g} d): the "
                "3-D step has no contact model, so the run stops here (docs/space3d.md)")
