"""One time step as the paper's stages, each in a module of its own:

- ``settings``: the step's settings, resolved once from the config;
- ``fields``: properties and colour (Eqs. 6, 7, 8, 17, 23), the masses, the particles' roles;
- ``shifting``: shifting (Eq. 20) and the predicted positions (Eq. 19);
- ``viscous``: the viscous predictor (Eq. 21) and its time-step limit (Eq. 18);
- ``projection``: the pressure projection (Eqs. 22 to 25);
- ``rigid_update``: the bodies' force and torque, the rigid projection and their positions (Eqs. 9 to 12, 26);
- ``near_contact``: repulsion, lubrication and no overlap (docs/method.md, Near contact);
- ``checks``: the checks that stop an unstable run;
- ``solver``: ``StepSolver``, which composes them in order.
"""

from .errors import SimulationUnstable
from .solver import StepSnapshot, StepSolver, limit_blas_threads

__all__ = ["SimulationUnstable", "StepSnapshot", "StepSolver", "limit_blas_threads"]
