"""The 3-D time step: the 2-D step's stages (``step/``) in three dimensions, one module each, over
``sph/space3d``, composed by ``solver.StepSolver3`` in the 2-D order (docs/space3d.md, The 3-D time step):

- ``settings``: the step's settings (the config's ``Numerics``, the physics given directly);
- ``state``: the particles and bodies of a ``cases.space3d.Setup3``;
- ``fields``: properties and colour (Eqs. 6, 7, 8, 17, 23), the masses, the particles' roles;
- ``shifting``: shifting (Eq. 20) and the predicted positions (Eq. 19);
- ``viscous``: the viscous predictor (Eq. 21) in the Laplacian form and its time-step limit (Eq. 18);
- ``projection``: the total pressure projection (Eqs. 22 to 25);
- ``rigid_update``: the bodies' force and torque, the rigid projection and their positions (Eqs. 9 to 12, 26);
- ``near_contact``: none yet (the stage keeps its place);
- ``checks``: the checks that stop an unstable run;
- ``driver``: a sphere's time series to an end time.
"""

from .driver import SphereSeries, run_sphere
from .solver import StepSolver3

__all__ = ["SphereSeries", "StepSolver3", "run_sphere"]
