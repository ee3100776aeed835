"""The one table of the sampled series a run records: name, one value per body or one per sample, type,
unit and meaning. The run file (``output/runfile.py``), the study file (``studies/assemble.py``), the report
and the checkpoint read it; ``record.RunRecord`` holds one list per entry (a test keeps the two in step).
A new diagnostic is one row here and one field of the record."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Series:
    per_body: bool
    dtype: type
    units: str
    long_name: str
    required: bool  # part of the run-file layout every reader may rely on (docs/outputs.md)


F8, I4 = np.float64, np.int32

SERIES: dict[str, Series] = {
    "body_x": Series(True, F8, "L", "x of the centre of mass", True),
    "body_y": Series(True, F8, "L", "y of the centre of mass", True),
    "body_u": Series(True, F8, "U", "x-velocity of the centre of mass", True),
    "body_v": Series(True, F8, "U", "y-velocity of the centre of mass", True),
    "body_omega": Series(True, F8, "U/L", "angular velocity, counter-clockwise positive", True),
    "body_theta": Series(True, F8, "rad", "orientation, counter-clockwise from the initial orientation", True),
    "body_fx": Series(True, F8, "rho_f U^2 L", "x-force on the body (hydrodynamic and body force)", False),
    "body_fy": Series(True, F8, "rho_f U^2 L", "y-force on the body (hydrodynamic and body force)", False),
    "body_torque": Series(True, F8, "rho_f U^2 L^2", "torque on the body about its centre, counter-clockwise positive",
                          False),
    "body_contact_fx": Series(True, F8, "rho_f U^2 L", "near-contact force on the body, x (repulsion, lubrication, "
                              "no-overlap; not part of body_fx)", False),
    "body_contact_fy": Series(True, F8, "rho_f U^2 L", "near-contact force on the body, y", False),
    "body_contact_torque": Series(True, F8, "rho_f U^2 L^2", "torque of the near-contact force about the body's centre",
                                  False),
    "body_contact_fz": Series(True, F8, "rho_f U^2 L", "near-contact force on the body, z (3-D; against the walls)",
                              False),
    "body_gap": Series(True, F8, "L", "smallest surface gap to another body since the previous sample (NaN: one body)",
                       False),
    "body_wall_gap": Series(True, F8, "L", "smallest surface gap to a wall since the previous sample (NaN: no walls)",
                            False),
    # 3-D (domain.depth set): x, y, z across the width, the depth and the height; body_omega and body_torque hold
    # the z components there (their 2-D meaning: counter-clockwise in the x-y plane), body_theta is NaN
    "body_z": Series(True, F8, "L", "z of the centre of mass (3-D: the height above the bottom wall)", False),
    "body_w": Series(True, F8, "U", "z-velocity of the centre of mass (3-D)", False),
    "body_omega_x": Series(True, F8, "U/L", "angular velocity, x component (3-D)", False),
    "body_omega_y": Series(True, F8, "U/L", "angular velocity, y component (3-D)", False),
    "body_omega_z": Series(True, F8, "U/L", "angular velocity, z component (3-D)", False),
    "body_fz": Series(True, F8, "rho_f U^2 L", "z-force on the body (hydrodynamic and body force; 3-D)", False),
    "body_torque_x": Series(True, F8, "rho_f U^2 L^2", "torque on the body about its centre, x component (3-D)",
                            False),
    "body_torque_y": Series(True, F8, "rho_f U^2 L^2", "torque on the body about its centre, y component (3-D)",
                            False),
    "body_torque_z": Series(True, F8, "rho_f U^2 L^2", "torque on the body about its centre, z component (3-D)",
                            False),
    "body_bottom_gap": Series(True, F8, "L", "gap between the sphere's surface and the bottom wall z = 0 at the "
                              "sample (3-D)", False),
    "dt": Series(False, F8, "L/U", "time step in use at the sample", True),
    "pressure_iterations": Series(False, I4, "1", "iterations of the pressure solve at the sample's step", True),
    "pressure_residual": Series(False, F8, "1", "relative residual of the pressure solve at the sample's step", True),
    "viscous_iterations": Series(False, I4, "1", "iterations of the implicit viscous solve (0 when explicit)", False),
    "kinetic_energy": Series(False, F8, "rho_f U^2 L^2",
                             "kinetic energy of the fluid and the bodies, sum of m |u|^2 / 2 over non-wall particles",
                             False),
    "max_divergence": Series(False, F8, "U/L", "largest |div u| over fluid particles after the correction", False),
    "mean_divergence": Series(False, F8, "U/L", "mean |div u| over fluid particles after the correction", False),
    "contact_steps": Series(False, I4, "1", "steps so far in which a near-contact force acted", False),
}

BODY_SERIES = tuple(name for name, s in SERIES.items() if s.per_body)
TIME_SERIES = tuple(name for name, s in SERIES.items() if not s.per_body)

# particle snapshots, one value per particle per frame: name -> (units, long name)
PARTICLE_FIELDS: dict[str, tuple[str, str]] = {
    "particle_x": ("L", "particle x"),
    "particle_y": ("L", "particle y"),
    "particle_u": ("U", "particle x-velocity"),
    "particle_v": ("U", "particle y-velocity"),
    "particle_p": ("rho_f U^2", "particle pressure"),
}
# a 3-D run's snapshots (domain.depth set): the 2-D names with the same meaning, and z and the z-velocity
PARTICLE_FIELDS_3D: dict[str, tuple[str, str]] = {
    "particle_x": PARTICLE_FIELDS["particle_x"],
    "particle_y": PARTICLE_FIELDS["particle_y"],
    "particle_z": ("L", "particle z (3-D: the height above the bottom wall)"),
    "particle_u": PARTICLE_FIELDS["particle_u"],
    "particle_v": PARTICLE_FIELDS["particle_v"],
    "particle_w": ("U", "particle z-velocity (3-D)"),
    "particle_p": PARTICLE_FIELDS["particle_p"],
}


def particle_fields(dimension: int) -> dict[str, tuple[str, str]]:
    """The particle snapshot variables of a run of ``dimension`` (2 or 3), in the order a frame hands them."""
    return PARTICLE_FIELDS_3D if dimension == 3 else PARTICLE_FIELDS


__all__ = ["Series", "SERIES", "BODY_SERIES", "TIME_SERIES", "PARTICLE_FIELDS", "PARTICLE_FIELDS_3D",
           "particle_fields"]
