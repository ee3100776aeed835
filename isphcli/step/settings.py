"""The settings of a step, resolved once from the config (``StepSettings``), and the acceleration of the
time-step limit of Eq. (18)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..config.models import (BodyForceLimit, BodyMass, CarriedPressure, CaseConfig, ContactModel, FluidMass,
                             GravityForm, LaplacianNormalisation, OperatorPositions, ParticleMotion, PressureProjection,
                             ProjectionWeights, Scheme, ViscousForm, ViscousIntegration)
from ..sph import operators as op
from ..sph import properties
from ..sph.kernels import QUINTIC_SUPPORT

CONTACT_NONE, CONTACT_REPULSION, CONTACT_LUBRICATION = 0, 1, 2
KEEP_APART_SWEEPS = 20  # an impulse can undo an earlier pair's constraint: sweep until none corrects, at most this
VISCOUS_FORMS = {ViscousForm.laplacian: op.VISCOUS_LAPLACIAN, ViscousForm.stress: op.VISCOUS_STRESS,
                 ViscousForm.body_relative: op.VISCOUS_BODY_RELATIVE}
CONTACT_MODELS = {ContactModel.none: CONTACT_NONE, ContactModel.repulsion: CONTACT_REPULSION,
                  ContactModel.lubrication: CONTACT_LUBRICATION}


def step_acceleration(config: CaseConfig, gx: float, gy: float, reduced: bool) -> float:
    """|g| of the body-force limit √(h/|g|) in Eq. (18). 'full': the paper's |g|. 'acting': the largest body
    force per unit mass a particle feels, (1 − ρ_f/ρ_i⁰) g along the axes of the reduced form (zero on the
    fluid, |1 − 1/λ_ρ| g on a body; a blended density lies between) and g along a periodic axis."""
    if config.numerics.body_force_limit is BodyForceLimit.full:
        return math.hypot(gx, gy)
    factor = abs(1.0 - 1.0 / config.physics.density_ratio) if config.bodies else 0.0
    fx = factor if reduced and not config.domain.periodic_x else 1.0
    fy = factor if reduced and not config.domain.periodic_y else 1.0
    return math.hypot(fx * gx, fy * gy)


@dataclass(frozen=True)
class StepSettings:
    """The numerical and physical settings of a step, built once from the config (all dimensionless)."""

    h: float
    dx: float
    support: float  # the quintic kernel's reach 3h
    neighbour_skin: float  # the neighbour list's skin beyond the support
    eta2: float  # η² of the Laplacian factor (Eq. 15)
    reynolds: float
    viscous_theta: float
    incremental_pressure: bool  # the predictor carries −∇pⁿ/ρ ('incremental' and 'incremental_total')
    total_pressure_solve: bool  # 'incremental_total': Eq. (24) solved for p^{n+1} itself, not its increment
    divergence_relaxation: float  # τ of numerics.divergence_relaxation; 0: Eq. (24) as written
    filtered_pressure: bool  # numerics.carried_pressure 'filtered': the predictor carries pⁿ − (I − S)² pⁿ
    gx: float
    gy: float
    reduced_gravity: bool
    reduce_x: bool  # the reduced gravity form applies along x (a walled axis)
    reduce_y: bool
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
    frozen: bool  # numerics.particle_motion 'frozen': no position moves
    mass_weights: bool
    body_mass: BodyMass
    lattice_fluid_mass: bool
    stress_form: bool
    viscous_form: int  # operators.VISCOUS_LAPLACIAN, VISCOUS_STRESS or VISCOUS_BODY_RELATIVE
    mu_base: float  # the stress form's base viscosity; its excess over it acts through the central pair form
    g_step: float  # acceleration of the body-force limit of Eq. (18)
    contact_model: int  # CONTACT_NONE, CONTACT_REPULSION or CONTACT_LUBRICATION
    contact_range: float
    particle_stiffness: float
    wall_stiffness: float
    lubrication_cutoff: float
    lubrication_min_gap: float
    no_overlap_gap: float  # the gap keep_apart keeps; 0: off
    beta_max: float
    max_speed: float
    by_moment: bool

    @classmethod
    def from_config(cls, config: CaseConfig) -> "StepSettings":
        num = config.numerics
        phys = config.physics
        contact = config.contact
        gx, gy = map(float, phys.gravity)
        reduced = phys.gravity_form is GravityForm.reduced
        frozen = num.particle_motion is ParticleMotion.frozen
        return cls(
            h=num.h, dx=num.dx, support=QUINTIC_SUPPORT * num.h, neighbour_skin=num.neighbor_skin * num.h,
            eta2=op.eta_squared(num.h), reynolds=phys.reynolds,
            viscous_theta=float(num.viscous_theta),
            incremental_pressure=num.pressure_projection in (PressureProjection.incremental,
                                                             PressureProjection.incremental_total),
            total_pressure_solve=num.pressure_projection is PressureProjection.incremental_total,
            divergence_relaxation=num.divergence_relaxation or 0.0,
            filtered_pressure=num.carried_pressure is CarriedPressure.filtered,
            gx=gx, gy=gy, reduced_gravity=reduced,
            reduce_x=reduced and not config.domain.periodic_x, reduce_y=reduced and not config.domain.periodic_y,
            rho_fluid=1.0, rho_solid=phys.density_ratio, mu_fluid=1.0, mu_solid=num.viscosity_ratio,
            scheme=properties.WHM if num.scheme is Scheme.WHM else properties.WAM, blend_density=num.blend_density,
            cfl=num.cfl, dt_max=num.dt_max, shift_coefficient=0.0 if frozen else num.shifting,
            implicit=num.viscous is ViscousIntegration.implicit,
            use_predicted=num.operator_positions is OperatorPositions.predicted and not frozen, frozen=frozen,
            mass_weights=num.projection_weights is ProjectionWeights.mass,
            body_mass=num.body_mass,
            lattice_fluid_mass=num.fluid_mass is FluidMass.lattice,
            stress_form=num.viscous_form is ViscousForm.stress, viscous_form=VISCOUS_FORMS[num.viscous_form],
            mu_base=min(1.0, num.viscosity_ratio),
            g_step=step_acceleration(config, gx, gy, reduced),
            contact_model=CONTACT_MODELS[contact.model], contact_range=contact.range,
            particle_stiffness=contact.particle_stiffness,
            wall_stiffness=contact.wall_stiffness,
            lubrication_cutoff=contact.lubrication_cutoff,
            lubrication_min_gap=contact.lubrication_min_gap,
            no_overlap_gap=contact.no_overlap_gap if contact.no_overlap else 0.0,
            beta_max=num.wall_extrapolation_limit, max_speed=num.max_speed,
            by_moment=num.laplacian_normalisation is LaplacianNormalisation.second_moment)
