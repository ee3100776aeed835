"""The settings of a 3-D step (``StepSettings3``), resolved once: the physics given directly (``simulation.py``
passes a 3-D config's) and the numerics as the config's own ``config.models.Numerics``, so that the option names, their
defaults and the solver factory are the 2-D ones. ``StepSettings3.build`` refuses the numerics options the 3-D
step does not have yet, naming them (docs/space3d.md, The 3-D time step)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ...cases.space3d import Setup3
from ...config.models import (BodyForceLimit, BodyMass, Contact, FluidMass, LaplacianNormalisation, Numerics,
                              OperatorPositions, ProjectionWeights, Scheme, ViscousIntegration, missing_in_3d)
from ...sph import properties
from ...sph.space3d.kernels import QUINTIC_SUPPORT
from ...sph.space3d.operators import eta_squared
from ..settings import CONTACT_MODELS

# the numerics the 3-D step defaults to where the 2-D default is an option it does not have: the Laplacian form
# (the stress and body-relative matrices do not exist in 3-D) and the diagonal preconditioner (the stiff-block
# and coupled solvers take the 2-D pair of components)
DEFAULT_NUMERICS = dict(viscous_form="laplacian", viscous_preconditioner="diagonal")


def default_numerics(**overrides) -> Numerics:
    """``Numerics`` with the 3-D step's defaults (``DEFAULT_NUMERICS``) and ``overrides`` (config names)."""
    return Numerics(**{**DEFAULT_NUMERICS, **overrides})


def _refuse_unsupported(numerics: Numerics) -> None:
    refused = missing_in_3d(numerics)
    if refused:
        raise ValueError("the 3-D step does not have: " + "; ".join(refused))


@dataclass(frozen=True)
class StepSettings3:
    """The numerical and physical settings of a 3-D step, dimensionless as in 2-D (lengths in the sphere's
    diameter, ρ_f = μ_f = 1). The names are ``step.settings.StepSettings``' where the meaning is the same."""

    h: float
    dx: float
    support: float
    neighbour_skin: float
    eta2: float
    reynolds: float
    viscous_theta: float
    gx: float
    gy: float
    gz: float
    reduced_gravity: bool  # (ρ_i − ρ_f) g applied and the hydrostatic part carried analytically (all axes walled)
    rho_fluid: float
    rho_solid: float
    mu_fluid: float
    mu_solid: float
    scheme: int
    blend_density: bool
    cfl: float
    dt_max: float | None
    shift_coefficient: float
    implicit: bool
    use_predicted: bool
    mass_weights: bool
    body_mass: BodyMass
    lattice_fluid_mass: bool
    g_step: float  # acceleration of the body-force limit of Eq. (18)
    beta_max: float
    max_speed: float
    by_moment: bool
    # near contact against the walls (docs/space3d.md, Near contact): the config's ``contact``, its lengths resolved
    contact_model: int  # CONTACT_NONE, CONTACT_REPULSION or CONTACT_LUBRICATION
    contact_range: float
    wall_stiffness: float
    lubrication_cutoff: float
    lubrication_min_gap: float
    no_overlap_gap: float  # the gap keep_apart keeps; 0: off

    @classmethod
    def build(cls, setup: Setup3, numerics: Numerics, reynolds: float, density_ratio: float,
              gravity=(0.0, 0.0, -1.0), reduced_gravity: bool = True,
              contact: Contact | None = None) -> "StepSettings3":
        """From the set-up (Δx and h are its own: ``numerics.resolution`` and ``h_ratio`` are not read), the
        config's numerics and its contact section (None: no contact model and no no-overlap constraint; the
        lengths left unset default to 2-D's multiples of the set-up's Δx). The body-force limit's acceleration
        is 2-D's ``step_acceleration`` for a closed box: 'acting' |1 − 1/λ_ρ| |g| with the reduced
        form and a body, 0 with the reduced form and none, else |g|."""
        _refuse_unsupported(numerics)
        gx, gy, gz = (float(g) for g in gravity)
        g = math.sqrt(gx * gx + gy * gy + gz * gz)
        has_body = setup.ref.shape[0] > 0
        if numerics.body_force_limit is BodyForceLimit.full or not reduced_gravity:
            g_step = g
        else:
            g_step = abs(1.0 - 1.0 / density_ratio) * g if has_body else 0.0
        contact = Contact(model="none", no_overlap=False) if contact is None else contact
        dx = setup.dx
        return cls(
            h=setup.h, dx=setup.dx, support=QUINTIC_SUPPORT * setup.h,
            neighbour_skin=numerics.neighbor_skin * setup.h, eta2=eta_squared(setup.h), reynolds=float(reynolds),
            viscous_theta=float(numerics.viscous_theta), gx=gx, gy=gy, gz=gz, reduced_gravity=bool(reduced_gravity),
            rho_fluid=1.0, rho_solid=float(density_ratio), mu_fluid=1.0, mu_solid=float(numerics.viscosity_ratio),
            scheme=properties.WHM if numerics.scheme is Scheme.WHM else properties.WAM,
            blend_density=numerics.blend_density, cfl=numerics.cfl, dt_max=numerics.dt_max,
            shift_coefficient=numerics.shifting, implicit=numerics.viscous is ViscousIntegration.implicit,
            use_predicted=numerics.operator_positions is OperatorPositions.predicted,
            mass_weights=numerics.projection_weights is ProjectionWeights.mass, body_mass=numerics.body_mass,
            lattice_fluid_mass=numerics.fluid_mass is FluidMass.lattice, g_step=g_step,
            beta_max=numerics.wall_extrapolation_limit, max_speed=numerics.max_speed,
            by_moment=numerics.laplacian_normalisation is LaplacianNormalisation.second_moment,
            contact_model=CONTACT_MODELS[contact.model],
            contact_range=1.5 * dx if contact.range is None else contact.range,
            wall_stiffness=(2.0 * contact.particle_stiffness if contact.wall_stiffness is None
                            else contact.wall_stiffness),
            lubrication_cutoff=dx if contact.lubrication_cutoff is None else contact.lubrication_cutoff,
            lubrication_min_gap=0.01 * dx if contact.lubrication_min_gap is None else contact.lubrication_min_gap,
            no_overlap_gap=(0.01 * dx if contact.no_overlap_gap is None else contact.no_overlap_gap)
            if contact.no_overlap else 0.0)
