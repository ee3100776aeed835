"""Pydantic models of a case config.

Every physical input is dimensionless (the scaling of Eqs. 4 and 5; docs/method.md, Scaling): lengths in the
reference length L (the body diameter, or the channel width for the analytic cases), velocities in the case's
reference velocity U,
times in L/U, densities in ρ_f, viscosities in μ_f. Each field carries a description and a unit in its
schema (``json_schema_extra={"unit": ...}``); ``docs/config.md`` is generated from these models.
"""

from __future__ import annotations

import math
from enum import Enum
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from ..sph.kernels import QUINTIC_SUPPORT
from .clearance import body_problems



def _field(default, description: str, unit: str = "1", **kw):
    return Field(default, description=description, json_schema_extra={"unit": unit}, **kw)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_assignment=True, use_enum_values=False)


class CaseName(str, Enum):
    sdd = "sdd"
    ddd = "ddd"
    sdr = "sdr"
    sdm = "sdm"
    sed = "sed"
    poiseuille = "poiseuille"
    couette = "couette"
    taylor_green = "taylor_green"
    hydrostatic = "hydrostatic"
    tencate = "tencate"


class Scheme(str, Enum):
    WHM = "WHM"
    WAM = "WAM"


class PressureSolver(str, Enum):
    amg_cg = "amg_cg"
    jacobi = "jacobi"

    @classmethod
    def _missing_(cls, value):
        # configs stored before the values said what they are (run files, studies) still load
        return {"cg": cls.amg_cg}.get(value)


class ViscousPreconditioner(str, Enum):
    stiff_block = "stiff_block"
    diagonal = "diagonal"
    amg = "amg"


class ViscousIntegration(str, Enum):
    explicit = "explicit"
    implicit = "implicit"


class GravityForm(str, Enum):
    full = "full"
    reduced = "reduced"


class ProjectionWeights(str, Enum):
    number_density = "number_density"
    mass = "mass"


class BodyMass(str, Enum):
    particles = "particles"
    geometric = "geometric"
    uniform = "uniform"


class FluidMass(str, Enum):
    particles = "particles"
    lattice = "lattice"


class BodyFill(str, Enum):
    auto = "auto"
    rings = "rings"
    offset = "offset"


class OperatorPositions(str, Enum):
    predicted = "predicted"
    current = "current"


class PressureProjection(str, Enum):
    total = "total"
    incremental = "incremental"
    incremental_total = "incremental_total"


class CarriedPressure(str, Enum):
    whole = "whole"
    filtered = "filtered"


class ParticleMotion(str, Enum):
    moving = "moving"
    frozen = "frozen"


class LaplacianNormalisation(str, Enum):
    correction_tensor = "correction_tensor"
    second_moment = "second_moment"


class ViscousForm(str, Enum):
    stress = "stress"
    laplacian = "laplacian"
    body_relative = "body_relative"


class InitialFlowKind(str, Enum):
    case = "case"
    rest = "rest"
    uniform = "uniform"
    linear_shear = "linear_shear"
    channel_steady = "channel_steady"
    rigid_rotation = "rigid_rotation"
    taylor_green = "taylor_green"


# what ``initial_flow.kind: case`` stood for, by benchmark (configs/<name>.yaml name theirs)
BENCHMARK_INITIAL_FLOW = {name.value: InitialFlowKind.rest for name in CaseName} | {
    CaseName.taylor_green.value: InitialFlowKind.taylor_green,
    CaseName.sdr.value: InitialFlowKind.linear_shear,
    CaseName.sdm.value: InitialFlowKind.linear_shear,
}


class BodyShape(str, Enum):
    disc = "disc"
    ellipse = "ellipse"
    sphere = "sphere"


SHAPES_2D = (BodyShape.disc, BodyShape.ellipse)
SHAPES_3D = (BodyShape.sphere,)


class ContactModel(str, Enum):
    none = "none"
    repulsion = "repulsion"
    lubrication = "lubrication"


class BodyForceLimit(str, Enum):
    acting = "acting"
    full = "full"


class BodyMotion(str, Enum):
    free = "free"
    fixed = "fixed"
    rotating = "rotating"


Vec2 = tuple[float, float]
# a point or vector of the case's dimension: (x, y) in 2-D, (x, y, z) where domain.depth is set (3-D)
VecN = tuple[float, ...]


def _two_or_three(value, key: str):
    if len(value) not in (2, 3):
        raise ValueError(f"{key}: {list(value)} has {len(value)} components; allowed: 2, (x, y) in 2-D, or 3, "
                         f"(x, y, z) in 3-D (domain.depth set)")
    return value


class Physics(_Strict):
    reynolds: float = _field(1.0, "Reynolds number Re = ρ_f U L / μ_f", gt=0)
    density_ratio: float = _field(1.0, "solid to fluid density ratio λ_ρ = ρ_s/ρ_f", gt=0)
    gravity: VecN = _field(
        (0.0, 0.0),
        "body-force acceleration vector (gravity, or the driving force per unit mass of a channel flow): (x, y) "
        "in 2-D, (x, y, z) in 3-D",
        "U²/L",
    )
    gravity_form: GravityForm = _field(
        GravityForm.reduced,
        "'full' applies ρ_i g to every particle and lets the pressure carry hydrostatics; 'reduced' applies "
        "(ρ_i − ρ_f) g and solves for the dynamic pressure, the hydrostatic part ρ_f g·r being added back "
        "in the reported pressure",
    )
    wall_velocity_bottom: float = _field(0.0, "x-velocity of the bottom wall (y = 0)", "U")

    @field_validator("gravity")
    @classmethod
    def _gravity_has_two_or_three_components(cls, value):
        return _two_or_three(value, "physics.gravity")

    wall_velocity_top: float = _field(0.0, "x-velocity of the top wall (y = height)", "U")


class Domain(_Strict):
    width: float = _field(1.0, "extent of the fluid region along x (walls lie outside it)", "L", gt=0)
    height: float = _field(
        1.0, "extent of the fluid region along y in 2-D, along z (the vertical) in 3-D (walls lie outside it)", "L",
        gt=0)
    depth: float | None = _field(
        None, "extent of the fluid region along y in 3-D; set, it makes the case 3-D (a closed box, x across its "
        "width, y its depth, z its height; docs/cases.md, ten Cate); unset: 2-D", "L", gt=0,
    )
    periodic_x: bool = _field(False, "periodic along x (no side walls)")
    periodic_y: bool = _field(False, "periodic along y (no bottom and top walls)")

    @property
    def dimension(self) -> int:
        return 2 if self.depth is None else 3


class InitialFlow(_Strict):
    kind: InitialFlowKind = _field(
        InitialFlowKind.rest,
        "fluid velocity at t = 0: 'rest'; 'uniform' (`velocity`); 'linear_shear' (the walls' Couette profile); "
        "'channel_steady' (the steady profile of the channel under its walls and a body force along x: Couette "
        "plus Poiseuille); 'rigid_rotation' (`angular_velocity` about `center`); 'taylor_green' (u = −cos kx sin ky, "
        "v = sin kx cos ky, k = 2π/width along x and 2π/height along y); 'case', only where `case` names a "
        "benchmark, the flow that benchmark starts from, replaced by its own name on loading (taylor_green for "
        "taylor_green, linear_shear for sdr and sdm, rest for the others)",
    )
    velocity: Vec2 = _field((0.0, 0.0), "velocity of the 'uniform' state", "U")
    angular_velocity: float = _field(0.0, "angular velocity of the 'rigid_rotation' state, counter-clockwise", "U/L")
    center: Vec2 = _field((0.0, 0.0), "centre of the 'rigid_rotation' state", "L")


class Body(_Strict):
    name: str = _field("disc", "body name used in the run file's `body` coordinate", min_length=1)
    shape: BodyShape = _field(BodyShape.disc, "body shape: 'disc' or 'ellipse' in 2-D, 'sphere' in 3-D")
    diameter: float = _field(1.0, "disc or sphere diameter, or the ellipse's major axis", "L", gt=0)
    aspect_ratio: float = _field(1.0, "major to minor axis ratio (ellipse only; 1 for a disc)", ge=1)
    center: VecN = _field(
        (0.5, 0.5), "initial centre: (x, y) in 2-D; (x, y, z) in 3-D, z its height above the bottom wall", "L")
    angle: float = _field(0.0, "initial angle of the major axis, counter-clockwise from +x", "degree")
    velocity: Vec2 = _field((0.0, 0.0), "initial translational velocity", "U")
    angular_velocity: float = _field(0.0, "initial angular velocity, counter-clockwise positive", "U/L")
    motion: BodyMotion = _field(
        BodyMotion.free, "'free' moves with the fluid (Eqs. 9, 10, 11); 'fixed' is held at its initial velocity and "
        "angular velocity; 'rotating' keeps its initial translational velocity and turns freely under the fluid's "
        "torque (Eq. 10 about its centre)"
    )

    @field_validator("center")
    @classmethod
    def _center_has_two_or_three_components(cls, value):
        return _two_or_three(value, "bodies.center")

    @property
    def semi_axes(self) -> tuple[float, float]:
        a = 0.5 * self.diameter
        return a, a / self.aspect_ratio

    @model_validator(mode="after")
    def _disc_is_round(self):
        if self.shape is BodyShape.disc and self.aspect_ratio != 1.0:
            raise ValueError("aspect_ratio must be 1 for shape 'disc' (use shape 'ellipse')")
        return self


class Contact(_Strict):
    model: ContactModel = _field(
        ContactModel.none,
        "near-contact model (docs/method.md, Near contact): 'none'; 'repulsion', the short-range repulsion of "
        "Glowinski et al. between body surfaces closer than `range` (against a wall: the body's mirror image); "
        "'lubrication', the same repulsion (to prevent overlap) plus the analytic lubrication force of two "
        "cylinders, or a cylinder and a wall (in 3-D: a sphere and a wall), for the part of the gap below "
        "`lubrication_cutoff` that the particles do not resolve",
    )
    range: float | None = _field(
        None, "surface gap ζ below which the repulsion acts; unset: 1.5 Δx (resolved when the config is read)", "L",
        gt=0,
    )
    particle_stiffness: float = _field(
        0.0, "repulsion coefficient c/ε_P between two bodies: the force at zero gap", "ρ_f U² L", ge=0,
    )
    wall_stiffness: float | None = _field(
        None, "repulsion coefficient c/ε_W between a body and a wall (at zero mirror gap); default 2 × "
        "particle_stiffness (ε_W = ε_P/2, Glowinski et al. 2001), resolved when the config is read", "ρ_f U² L", ge=0,
    )
    lubrication_cutoff: float | None = _field(
        None, "surface gap h_c below which the unresolved lubrication force acts (model 'lubrication'); default "
        "Δx, the gap below which no fluid particle fits between the surfaces (resolved when the config is read)",
        "L", gt=0,
    )
    lubrication_min_gap: float | None = _field(
        None, "gap below which the lubrication force stops growing (a roughness); default 0.01 Δx (resolved when "
        "the config is read)", "L", gt=0,
    )
    no_overlap: bool = _field(
        True, "keep surfaces at least `no_overlap_gap` apart, with every contact model ('none' included): where "
        "the fluid and the contact force would let them come closer in the next position update, an inelastic "
        "impulse along their normal stops the approach (docs/method.md, Near contact); a body that still overlaps "
        "another or a wall after a step (a held body driven into it) fails the run, naming them; false: bodies "
        "may interpenetrate, as in the paper",
    )
    no_overlap_gap: float | None = _field(
        None, "smallest surface gap that `no_overlap` keeps between two bodies and between a body and a wall; "
        "default 0.01 Δx (resolved when the config is read)", "L", gt=0,
    )

    @model_validator(mode="after")
    def _repulsion_has_a_stiffness(self):
        if self.model is ContactModel.repulsion and self.particle_stiffness <= 0.0 and not self.wall_stiffness:
            raise ValueError("contact.particle_stiffness: must be > 0 for contact.model 'repulsion'")
        return self


class Numerics(_Strict):
    scheme: Scheme = _field(Scheme.WHM, "interface blending of μ (and ρ when blend_density): WHM or WAM (Eqs. 7, 8)")
    viscosity_ratio: float = _field(1.0, "solid to fluid viscosity ratio λ_μ = μ_s/μ_f", gt=0)
    blend_density: bool = _field(
        False,
        "also blend the density with `scheme` across the interface; off: each particle keeps its phase's "
        "density, ρ_i = m_i ψ_i (Eq. 23)",
    )
    resolution: float = _field(
        18.0, "particles per reference length L (per body diameter); Δx = 1/resolution", "1/L", ge=4
    )
    h_ratio: float = _field(1.0, "smoothing length over particle spacing h/Δx", ge=0.8, le=2.0)
    cfl: float = _field(0.125, "CFL factor ξ of the time step (Eq. 18)", gt=0, le=1)
    dt_max: float | None = _field(None, "upper bound on the time step", "L/U", gt=0)
    kernel: Literal["quintic"] = _field("quintic", "kernel of all derivative operators (support 3h)")
    operator_positions: OperatorPositions = _field(
        OperatorPositions.predicted,
        "positions at which the operators of Eqs. 21, 22, 23, 24, 25 are evaluated: the predicted r* (Eq. 19) or r^n",
    )
    pressure_solver: PressureSolver = _field(
        PressureSolver.amg_cg,
        "'amg_cg': conjugate gradients preconditioned by smoothed-aggregation AMG ('cg', its earlier name, is read "
        "as amg_cg); 'jacobi': the paper's Jacobi iteration",
    )
    pressure_projection: PressureProjection = _field(
        PressureProjection.total,
        "'total': the predictor carries no pressure and Eq. (24) is solved for p^{n+1} (the paper's); "
        "'incremental': the predictor carries −∇pⁿ/ρ and Eq. (24) is solved for the increment p^{n+1} − pⁿ, "
        "so that a steady flow no longer depends on the time step; for steady flows only: an unsteady one drifts "
        "further from the converged result as the step shrinks; 'incremental_total': the predictor carries "
        "−∇pⁿ/ρ as in 'incremental', but Eq. (24) is solved for the whole p^{n+1} from ∇·(u* + Δt ∇pⁿ/ρ) and the "
        "correction uses ∇(p^{n+1} − pⁿ), so that pⁿ is not carried into p^{n+1} through the mismatch of the "
        "Laplacian and ∇·∇ and a time-step series converges (slowly); both incremental forms need viscous "
        "'implicit' (docs/method.md, Pressure projection)",
    )
    carried_pressure: CarriedPressure = _field(
        CarriedPressure.whole,
        "the pressure the 'incremental' predictor carries: 'whole': pⁿ (Eq. 24 as written); 'filtered': "
        "pⁿ − (I − S)² pⁿ, S the kernel average over a particle's support, so that the part of pⁿ that is rough on "
        "the particle scale, which the Laplacian and ∇·∇ see differently and which 'whole' carries into p^{n+1} "
        "at every step, is dropped and a time-step series no longer drifts with the number of steps "
        "(docs/method.md, Carried pressure)",
    )
    particle_motion: ParticleMotion = _field(
        ParticleMotion.moving,
        "'moving': the particles move (Eqs. 19, 20, 26); 'frozen', a diagnostic: every particle keeps its initial "
        "position (no shifting, the operators at rⁿ) while the velocities, the pressure and the bodies' U, Ω evolve, "
        "so that a run reaches the discrete steady flow of the initial configuration, free of the transients and "
        "the disorder that moving particles bring (docs/method.md, Frozen particles)",
    )
    divergence_relaxation: float | None = _field(
        None,
        "time τ over which the pressure solve removes the divergence the velocity already has: with Δt < τ the right "
        "side of Eq. (24) keeps only the fraction Δt/τ of ∇·uⁿ (at the operators' positions) beside the step's own "
        "change ∇·(u* − uⁿ); unset: all of it in every step (Eq. 24 as written, τ = Δt), which damps the modes that "
        "the discrete ∇· and the Laplacian see differently once per step, so more steps damp more "
        "(docs/method.md, Divergence relaxation)",
        "L/U",
        gt=0,
    )
    pressure_tolerance: float = _field(1e-6, "relative residual at which the pressure solve stops", gt=0, lt=1)
    pressure_max_iterations: int = _field(
        5000, "iteration cap of the pressure solve; reaching it is an error", ge=1
    )
    pressure_rebuild_excess: int = _field(
        30,
        "when the amg_cg pressure solve rebuilds its AMG hierarchy: once the solves since the last set-up have taken, "
        "summed, this many iterations more than the fewest of them (about what a set-up costs in iterations); "
        "0 rebuilds it at every step (docs/method.md, Pressure solve)",
        ge=0,
    )
    viscous: ViscousIntegration = _field(
        ViscousIntegration.explicit, "viscous predictor (Eq. 21): explicit (the paper's) or implicit backward Euler"
    )
    viscous_preconditioner: ViscousPreconditioner = _field(
        ViscousPreconditioner.stiff_block,
        "preconditioner of the conjugate gradients of the implicit viscous solve: stiff_block (exact sparse LU "
        "of the rows dominated by their viscous coupling, the solid and its band, and the diagonal elsewhere; "
        "both components in one pass), the diagonal alone, or smoothed-aggregation AMG",
    )
    viscous_theta: float = _field(
        1.0,
        "implicitness θ of the implicit viscous predictor: 1 backward Euler (first order in Δt, damps every "
        "mode), 0.5 Crank–Nicolson (second order in Δt; stiff modes are not damped)",
        ge=0.5, le=1.0,
    )
    viscous_tolerance: float = _field(1e-8, "relative residual of the implicit viscous solve", gt=0, lt=1)
    viscous_max_iterations: int = _field(2000, "iteration cap of the implicit viscous solve", ge=1)
    shifting: float = _field(0.04, "particle shifting coefficient ε (Eq. 20); 0 disables shifting", ge=0, le=0.5)
    projection_weights: ProjectionWeights = _field(
        ProjectionWeights.number_density,
        "weights of the rigid projection (Eq. 12): w_i = 1/ψ_i (the paper's) or the mass ρ_i/ψ_i",
    )
    body_mass: BodyMass = _field(
        BodyMass.particles,
        "mass of a body's particles: 'particles' m_i = ρ_s/ψ_i⁰ (the paper's, docs/method.md, Disc geometry), "
        "so the body weighs ρ_s Σ 1/ψ_i⁰, which departs from ρ_s A by up to a few per cent and not monotonically "
        "in the resolution; "
        "'geometric' scales each body's m_i by A/Σ 1/ψ_i⁰ so that its mass and buoyant weight are those of the shape; "
        "'uniform' gives each of a body's N particles ρ_s A/N, the shape's mass spread evenly (none of it set by where "
        "the fluid lattice meets the body at release; docs/method.md, Body mass)",
    )
    fluid_mass: FluidMass = _field(
        FluidMass.particles,
        "mass of a fluid particle: 'particles' m_i = ρ_f/ψ_i⁰ (the paper's), so every fluid particle starts at ρ_f, "
        "and those that start beside a body, where ψ_i⁰ departs from the lattice's, carry that mass away with them; "
        "'lattice' m_i = ρ_f/ψ_L, ψ_L the number density of the undisturbed fluid lattice (docs/method.md, Fluid mass)",
    )
    body_fill: BodyFill = _field(
        BodyFill.auto,
        "how a body is filled with particles (docs/method.md, Body geometry): 'rings', concentric rings "
        "(a disc: round(2πk) particles on ring k, the paper's; an ellipse: scaled ellipses, denser than the "
        "fluid across its flat sides); 'offset', rings along the inward offset curves of the boundary at "
        "constant normal spacing with one particle per Δx², the fluid's number density, and a line on the "
        "major axis; 'auto', rings for a disc and offset for an ellipse",
    )
    neighbor_skin: float = _field(
        0.25,
        "Verlet skin of the neighbour list, in units of h; the list is rebuilt when some particle has moved half of it "
        "relative to the centre of the bounding box of all the displacements since the last build (a common motion "
        "does not count)",
        "h", ge=0, le=2,
    )
    wall_layers: int | None = _field(
        None, "layers of wall particles; default ⌈3h/Δx⌉ (full kernel support)", ge=1
    )
    laplacian_normalisation: LaplacianNormalisation = _field(
        LaplacianNormalisation.second_moment,
        "normalisation of the Laplacian of Eq. (15): 2d/tr a_i with a_i of Eq. (17) (as written), or 2d/m_i with "
        "the regularised second moment m_i = Σ V_j (−W') r³/(r² + η²), exact for quadratic fields on any lattice",
    )
    wall_extrapolation_limit: float = _field(
        8.0,
        "cap β_max of the factor 1 + d_wall/d_fluid by which a wall particle's velocity is extrapolated "
        "through the no-slip plane in the viscous term; 1 gives plain wall particles carrying the wall velocity",
        ge=1.0,
    )
    max_speed: float = _field(
        20.0,
        "the run fails when a particle's speed, or a body's speed |U| or surface speed |Ω| R, exceeds this "
        "(every benchmark's velocities are of order 1 in its reference velocity)",
        "U", gt=0,
    )
    body_force_limit: BodyForceLimit = _field(
        BodyForceLimit.acting,
        "acceleration in the body-force limit √(h/|g|) of Eq. (18): 'acting', the largest the particles feel "
        "((1 − ρ_f/ρ_i⁰) g along the axes of the reduced gravity form, g elsewhere); 'full', |g| as the paper",
    )
    viscous_form: ViscousForm = _field(
        ViscousForm.stress,
        "form of the viscous term of Eq. (2): 'stress', ∇·(μ(∇u + ∇uᵀ)), zero for any rigid motion whatever the "
        "viscosity contrast (the base viscosity min(μ_f, μ_s) in the Laplacian form, its excess in the central "
        "pair form; docs/method.md); 'laplacian', ∇·(μ∇u) of Eq. (14) as written, which resists a rigid rotation "
        "where μ varies; 'body_relative', the Laplacian form with its excess over the base viscosity taken on the "
        "velocity relative to the band's body's rigid rotation (Ωⁿ of the nearest body), zero for a body and fluid "
        "turning together",
    )

    @model_validator(mode="after")
    def _incremental_projection_is_implicit(self):
        incremental = (PressureProjection.incremental, PressureProjection.incremental_total)
        if self.pressure_projection in incremental and self.viscous is ViscousIntegration.explicit:
            raise ValueError(
                f"numerics.pressure_projection: '{self.pressure_projection.value}' needs numerics.viscous: implicit "
                "(with the explicit predictor the incremental projection goes unstable after a few thousand steps: "
                "docs/method.md, Pressure projection); allowed: viscous 'implicit' with 'incremental' or "
                "'incremental_total', or pressure_projection 'total'"
            )
        if (self.carried_pressure is not CarriedPressure.whole
                and self.pressure_projection is not PressureProjection.incremental):
            raise ValueError(
                f"numerics.carried_pressure: '{self.carried_pressure.value}' applies to pressure_projection "
                f"'incremental' only (here '{self.pressure_projection.value}'); allowed: 'whole', or 'filtered' "
                "with pressure_projection 'incremental'"
            )
        return self

    @model_validator(mode="after")
    def _coupled_viscous_solve_is_available(self):
        if (self.viscous_form is not ViscousForm.laplacian and self.viscous is ViscousIntegration.implicit
                and self.viscous_preconditioner is ViscousPreconditioner.amg and self.viscosity_ratio != 1.0):
            raise ValueError(
                f"numerics.viscous_preconditioner: 'amg' does not solve the coupled system of "
                f"numerics.viscous_form '{self.viscous_form.value}' with a viscosity contrast; allowed values: "
                f"stiff_block, diagonal (or set numerics.viscous_form: laplacian)"
            )
        return self

    @property
    def dx(self) -> float:
        return 1.0 / self.resolution

    @property
    def h(self) -> float:
        return self.h_ratio * self.dx

    @property
    def layers(self) -> int:
        if self.wall_layers is not None:
            return self.wall_layers
        return int(math.ceil(QUINTIC_SUPPORT * self.h_ratio - 1e-9))


class Time(_Strict):
    end: float = _field(1.0, "simulated end time", "L/U", gt=0)
    interval: float = _field(0.1, "interval between body and solver samples", "L/U", gt=0)
    frame_interval: float | None = _field(
        None, "interval between particle snapshots; default: only the first and the last state", "L/U", gt=0
    )
    max_steps: int | None = _field(None, "stop after this many steps (a smoke run)", ge=1)
    max_step_factor: float | None = _field(
        20.0,
        "the run fails when its projected step count (steps so far + remaining time / Δt) exceeds this multiple "
        "of the projection at its first step (a time step collapsing as the flow runs away); null: no check",
        ge=1,
    )


class Output(_Strict):
    path: str | None = _field(None, "run file to write; default <config name>.nc beside the working directory")
    particle_frames: bool = _field(True, "write particle snapshots to the run file")
    compression: bool = _field(True, "zlib compression of the run file's variables")


def missing_in_3d(numerics: "Numerics") -> list[str]:
    """The numerics options the 3-D step does not have, each named with what it has instead (the step's own
    ``StepSettings3.build`` refuses the same list, and a 3-D config is refused with it when read)."""
    refused = []
    if numerics.viscous_form is not ViscousForm.laplacian:
        refused.append(f"numerics.viscous_form '{numerics.viscous_form.value}' (3-D has 'laplacian' only)")
    if numerics.pressure_projection is not PressureProjection.total:
        refused.append(f"numerics.pressure_projection '{numerics.pressure_projection.value}' (3-D has 'total')")
    if numerics.divergence_relaxation:
        refused.append("numerics.divergence_relaxation (3-D removes the whole divergence in each step; allowed: "
                       "null)")
    if (numerics.viscous is ViscousIntegration.implicit
            and numerics.viscous_preconditioner is ViscousPreconditioner.stiff_block):
        refused.append("numerics.viscous_preconditioner 'stiff_block' (it solves the 2-D pair of components; "
                       "3-D has 'diagonal' and 'amg')")
    if numerics.particle_motion is not ParticleMotion.moving:
        refused.append(f"numerics.particle_motion '{numerics.particle_motion.value}' (3-D moves its particles; "
                       "allowed: 'moving')")
    if numerics.body_fill is not BodyFill.auto:
        refused.append(f"numerics.body_fill '{numerics.body_fill.value}' (a 2-D fill; a sphere is filled by its "
                       "shells: 'auto')")
    return refused


def _vector(values) -> str:
    return "[" + ", ".join(f"{float(v):g}" for v in values) + "]"


def dimension_problem(config: "CaseConfig") -> str | None:
    """The first key that does not belong to the case's dimension (2-D unless ``domain.depth`` is set), or an
    option the 3-D case does not have, as a message naming the key and the allowed values; None if none."""
    ph, dom = config.physics, config.domain
    if dom.depth is None:
        if len(ph.gravity) == 3:
            return (f"physics.gravity: {_vector(ph.gravity)} has three components (x, y, z), which need "
                    "domain.depth (a 3-D case); allowed in 2-D: two components (x, y)")
        for k, body in enumerate(config.bodies):
            if body.shape in SHAPES_3D:
                return (f"bodies.{k}.shape: '{body.shape.value}' needs domain.depth (a 3-D case); allowed in 2-D: "
                        + ", ".join(s.value for s in SHAPES_2D))
            if len(body.center) == 3:
                return (f"bodies.{k}.center: {_vector(body.center)} has three components, which need domain.depth "
                        "(a 3-D case); allowed in 2-D: (x, y)")
        return None
    if len(ph.gravity) != 3:
        return (f"physics.gravity: {_vector(ph.gravity)}: a 3-D case (domain.depth set) takes three components "
                "(x, y, z), z the vertical")
    for key, value in (("domain.periodic_x", dom.periodic_x), ("domain.periodic_y", dom.periodic_y)):
        if value:
            return f"{key}: the 3-D case is a closed box (walls on all six sides); allowed: false"
    for key, value in (("physics.wall_velocity_bottom", ph.wall_velocity_bottom),
                       ("physics.wall_velocity_top", ph.wall_velocity_top)):
        if value != 0.0:
            return f"{key}: {value:g}: the 3-D case has no moving walls; allowed: 0"
    if config.initial_flow.kind is not InitialFlowKind.rest:
        return f"initial_flow.kind: '{config.initial_flow.kind.value}': the 3-D case starts at rest; allowed: rest"
    if len(config.bodies) > 1:
        return f"bodies: {len(config.bodies)} bodies: the 3-D case takes one sphere or none"
    for k, body in enumerate(config.bodies):
        if body.shape not in SHAPES_3D:
            return (f"bodies.{k}.shape: '{body.shape.value}' is a 2-D shape; allowed in 3-D: "
                    + ", ".join(s.value for s in SHAPES_3D))
        if len(body.center) != 3:
            return (f"bodies.{k}.center: {_vector(body.center)}: a 3-D case takes three components (x, y, z), z the "
                    "height above the bottom wall")
        for key, value, allowed in (("motion", body.motion is not BodyMotion.free, "free"),
                                    ("velocity", any(v != 0.0 for v in body.velocity), "[0, 0]"),
                                    ("angular_velocity", body.angular_velocity != 0.0, "0"),
                                    ("angle", body.angle != 0.0, "0")):
            if value:
                return (f"bodies.{k}.{key}: the 3-D case releases a free sphere at rest; allowed: {allowed}")
    missing = missing_in_3d(config.numerics)
    if missing:
        return "the 3-D step does not have: " + "; ".join(missing)
    return None


def sphere_problem(config: "CaseConfig") -> str | None:
    """A 3-D case's sphere against the walls of the box (width × depth × height) and its resolution, as
    ``clearance.body_problems`` checks a 2-D body: clear of every wall by one particle spacing and at least
    ``MIN_PARTICLES_ACROSS`` particles across."""
    from .clearance import MIN_PARTICLES_ACROSS

    dom, dx = config.domain, config.numerics.dx
    box = (dom.width, dom.depth, dom.height)
    for k, body in enumerate(config.bodies):
        r = 0.5 * body.diameter
        for axis, key, c, length in zip("xyz", ("domain.width", "domain.depth", "domain.height"), body.center, box):
            if c - r < dx - 1e-12 * length or length - c - r < dx - 1e-12 * length:
                return (f"bodies.{k} ({body.name}): centre {axis} = {c:g} puts the sphere (d = {body.diameter:g}) "
                        f"closer than one particle spacing, Δx = {dx:.4g}, to a wall of {key} = {length:g}; "
                        f"allowed: {axis} from {r + dx:.4g} to {length - r - dx:.4g}")
        if body.diameter / dx < MIN_PARTICLES_ACROSS - 1e-9:
            return (f"bodies.{k} ({body.name}): {body.diameter / dx:.3g} particles across its diameter; at least "
                    f"{MIN_PARTICLES_ACROSS} are needed: numerics.resolution ≥ "
                    f"{MIN_PARTICLES_ACROSS / body.diameter:.4g}")
    return None


class CaseConfig(_Strict):
    case: str | None = _field(
        None, "a label of the case, shown in the run's start line, `isph info` and the figures' titles, and "
        "written to the run file; free text (it selects nothing: the initial flow is `initial_flow.kind`, a "
        "report's comparison its `--reference` or the study's `reference`)", min_length=1,
    )
    title: str = _field("", "free text carried into the run file")
    physics: Physics = Field(default_factory=Physics)
    domain: Domain = Field(default_factory=Domain)
    bodies: list[Body] = Field(default_factory=list, description="rigid bodies (solid particles)")
    contact: Contact = Field(default_factory=Contact, description="near contact between bodies and with walls")
    initial_flow: InitialFlow = Field(default_factory=InitialFlow, description="the fluid's velocity at t = 0")
    numerics: Numerics = Field(default_factory=Numerics)
    time: Time = Field(default_factory=Time)
    output: Output = Field(default_factory=Output)

    @property
    def label(self) -> str:
        """The case's label and title for headings ("sdr — a disc in shear"); empty when neither is given."""
        return " — ".join(part for part in (self.case, self.title) if part)

    @property
    def dimension(self) -> int:
        """2, or 3 where ``domain.depth`` is set."""
        return self.domain.dimension

    @model_validator(mode="after")
    def _dimension_is_consistent(self):
        problem = dimension_problem(self)
        if problem:
            raise ValueError(problem)
        return self

    @model_validator(mode="after")
    def _benchmark_flow_is_named(self):
        """``initial_flow.kind: case`` (configs and run files of earlier versions) becomes the benchmark's own
        flow by name, so that the resolved config states it; it needs ``case`` to name a benchmark."""
        if self.initial_flow.kind is InitialFlowKind.case:
            if self.case not in BENCHMARK_INITIAL_FLOW:
                got = f"case is {self.case!r}" if self.case is not None else "no case is given"
                raise ValueError(
                    f"initial_flow.kind: 'case' (the benchmark's own initial flow) needs `case` to name a benchmark "
                    f"({', '.join(BENCHMARK_INITIAL_FLOW)}), and {got}; name the flow instead, allowed values: "
                    + ", ".join(k.value for k in InitialFlowKind if k is not InitialFlowKind.case))
            self.initial_flow.kind = BENCHMARK_INITIAL_FLOW[self.case]
        return self

    @model_validator(mode="after")
    def _contact_defaults_resolved(self):
        """The contact lengths and the wall stiffness that default to multiples of Δx (or of the particle
        stiffness) take their values here, once: the resolved config that the run file stores carries every
        value the step uses."""
        c, dx = self.contact, self.numerics.dx
        if c.range is None:
            c.range = 1.5 * dx
        if c.wall_stiffness is None:
            c.wall_stiffness = 2.0 * c.particle_stiffness
        if c.lubrication_cutoff is None:
            c.lubrication_cutoff = dx
        if c.lubrication_min_gap is None:
            c.lubrication_min_gap = 0.01 * dx
        if c.no_overlap_gap is None:
            c.no_overlap_gap = 0.01 * dx
        return self

    @model_validator(mode="after")
    def _geometry_is_consistent(self):
        n = self.numerics
        dx = n.dx
        if self.dimension == 3:
            # the 3-D lattice rounds each side to whole sites (cases/space3d.py), so no side must be a whole number
            problem = sphere_problem(self)
            if problem:
                raise ValueError(problem)
            return self
        for axis, length in (("width", self.domain.width), ("height", self.domain.height)):
            cells = length / dx
            if abs(cells - round(cells)) > 1e-6:
                raise ValueError(
                    f"domain.{axis} × numerics.resolution = {cells:.6g} must be a whole number of particles"
                )
        reach = QUINTIC_SUPPORT * n.h * (1.0 + n.neighbor_skin / QUINTIC_SUPPORT)
        for axis, length, periodic in (
            ("width", self.domain.width, self.domain.periodic_x),
            ("height", self.domain.height, self.domain.periodic_y),
        ):
            if periodic and length < 2.0 * reach:
                raise ValueError(
                    f"periodic domain.{axis} = {length:g} must be at least twice the neighbour reach "
                    f"(3h + skin = {reach:.4g})"
                )
        names = [b.name for b in self.bodies]
        if len(set(names)) != len(names):
            raise ValueError(f"bodies: names must be unique, got {names}")
        problem = body_problems(self)  # outlines against walls and each other (config/clearance.py)
        if problem:
            raise ValueError(problem)
        return self

    def dimensionless_groups(self) -> dict[str, float]:
        g = math.hypot(*self.physics.gravity)
        groups = {
            "reynolds": self.physics.reynolds,
            "density_ratio": self.physics.density_ratio,
            "viscosity_ratio": self.numerics.viscosity_ratio,
        }
        if g > 0:
            groups["froude"] = 1.0 / math.sqrt(g)
        return groups


class SampleMethod(str, Enum):
    lhs = "lhs"
    sobol = "sobol"
    saltelli = "saltelli"


class Distribution(str, Enum):
    uniform = "uniform"
    loguniform = "loguniform"
    normal = "normal"


class SampledParameter(_Strict):
    """One sampled key: `low` and `high` for `uniform` and `loguniform`, `mean` and `std` for `normal`."""

    distribution: Distribution = _field(
        Distribution.uniform, "'uniform' on [low, high]; 'loguniform', uniform in log on [low, high] (low > 0); "
        "'normal' with `mean` and `std`",
    )
    low: float | None = _field(None, "lower end of the range (uniform, loguniform)", "the key's")
    high: float | None = _field(None, "upper end of the range (uniform, loguniform)", "the key's")
    mean: float | None = _field(None, "mean (normal)", "the key's")
    std: float | None = _field(None, "standard deviation (normal)", "the key's", gt=0)

    @model_validator(mode="after")
    def _has_its_distribution_s_numbers(self):
        d = self.distribution.value
        if self.distribution is Distribution.normal:
            if self.mean is None or self.std is None:
                raise ValueError("distribution 'normal' needs `mean` and `std`")
            if self.low is not None or self.high is not None:
                raise ValueError("distribution 'normal' takes `mean` and `std`, not `low` and `high`")
            return self
        if self.low is None or self.high is None:
            raise ValueError(f"distribution {d!r} needs `low` and `high`")
        if self.mean is not None or self.std is not None:
            raise ValueError(f"distribution {d!r} takes `low` and `high`, not `mean` and `std`")
        if not self.low < self.high:
            raise ValueError(f"low = {self.low:g} must be less than high = {self.high:g}")
        if self.distribution is Distribution.loguniform and self.low <= 0:
            raise ValueError(f"distribution 'loguniform' needs low > 0, got {self.low:g}")
        return self


class Sample(_Strict):
    """Points drawn from distributions of the varied keys, each point a case (docs/studies.md)."""

    method: SampleMethod = _field(
        SampleMethod.lhs,
        "'lhs', a Latin hypercube of `samples` points; 'sobol', the first `samples` points of a scrambled Sobol' "
        "sequence; 'saltelli', Saltelli's design for first-order and total Sobol' indices (SALib), "
        "samples × (k + 2) points for k parameters",
    )
    samples: int = _field(..., "number of points N (a power of 2 for 'sobol' and 'saltelli')", ge=1)
    seed: int = _field(0, "seed of the random generator (scrambling, Latin hypercube)", ge=0)
    parameters: dict[str, SampledParameter] = Field(
        ..., description="dotted config key -> its distribution", min_length=1,
    )
    quantities: list[Literal["x_c", "y_c", "u_c", "v_c", "omega"]] = Field(
        default_factory=lambda: ["y_c", "v_c"],
        description="reported quantities whose statistics and sensitivity indices the report gives",
        min_length=1,
    )

    @model_validator(mode="after")
    def _design_is_possible(self):
        n, method = self.samples, self.method
        if method is not SampleMethod.lhs and (n & (n - 1)) != 0:
            lower = 1 << (n.bit_length() - 1)
            raise ValueError(f"sample.samples: {n} must be a power of 2 for method {method.value!r} "
                             f"(e.g. {lower} or {2 * lower})")
        if method is SampleMethod.saltelli and n < 2:
            raise ValueError("sample.samples: method 'saltelli' needs at least 2 points")
        return self

    @property
    def runs(self) -> int:
        k = len(self.parameters)
        return self.samples * (k + 2) if self.method is SampleMethod.saltelli else self.samples


class StudyConfig(_Strict):
    base: str = _field(..., "case config the study varies, relative to the study file")
    name: str = _field("", "study name; default: the study file's stem")
    vary: dict[str, list] = Field(
        default_factory=dict, description="dotted config keys and the values to take (cartesian product)"
    )
    cases: list[dict[str, object]] = Field(
        default_factory=list, description="extra single cases, each a mapping of dotted keys to values"
    )
    set: dict[str, object] = Field(default_factory=dict, description="overrides applied to every case")
    sample_time: float = _field(30.0, "time at which the report reads its table", "L/U", gt=0)
    reference: str | None = _field(None, "published table to compare with (e.g. 'table1')")
    sample: Sample | None = Field(None, description="points drawn from distributions of some keys (docs/studies.md)")

