"""Stage 6 in 3-D, near contact: none yet. The 2-D repulsion, lubrication and no-overlap constraint
(``step/near_contact.py``, ``sph/contact.py``) have no 3-D counterpart (docs/space3d.md, The 3-D time step);
this stage keeps contact's place in the sequence of stages, sets no time-step limit and applies nothing, so a
sphere that reaches a wall is stopped only by the fluid and the wall particles between them."""

from __future__ import annotations


class NearContact3:
    SETUP = ()
    STATE = ()

    def __init__(self, fields):
        self.fields = fields

    def step_limit(self) -> float | None:
        return None

    def repel(self, dt) -> bool:
        """No repulsion in 3-D: acts on nothing."""
        return False

    def constrain(self, dt) -> bool:
        """No lubrication or no-overlap constraint in 3-D: acts on nothing."""
        return False

    def check_no_overlap(self) -> None:
        return None
