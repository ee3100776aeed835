"""A rigid motion u = U + ω × (r − X) of the sphere and the fluid together gives the viscous term of the step
(Eqs. 14, 15, the predictor's explicit force and the implicit solve's μ matrix) zero at the lattice particles of
the interior, those whose support holds the whole lattice stencil with the lattice's volumes: no wall or sphere
particle and no site cut for the sphere within 3h, and no neighbour whose own ψ_j the sphere perturbs.
Elsewhere it does not: the Laplacian form is exact for linear fields only on a symmetric neighbourhood, and it
resists a rotation where μ varies (docs/space3d.md, The body-relative form). The sphere, its band and the walls
are reported, not asserted."""

from __future__ import annotations

import numpy as np
import pytest

from isphcli.particles import FLUID

from .helpers import sphere_solver

U = np.array([0.3, -0.2, 0.5])
OMEGA = np.array([0.4, -0.7, 0.25])


@pytest.mark.parametrize("viscosity_ratio", [1.0, 100.0])
def test_a_rigid_motion_has_no_viscous_force_on_the_lattice_interior(viscosity_ratio):
    solver = sphere_solver(4, 4.0, viscous="explicit", viscosity_ratio=viscosity_ratio)
    P, F, V, s = solver.particles, solver.fields, solver.viscous, solver.settings
    X = solver.bodies.ref[0]
    r = np.stack([P.x - X[0], P.y - X[1], P.z - X[2]])
    rigid = U[:, None] + np.cross(OMEGA, r.T).T
    P.u[:], P.v[:], P.w[:] = rigid
    F.refresh(P.x, P.y, P.z)
    V.explicit_force(P.x, P.y, P.z)
    force = np.sqrt(V.visc_x ** 2 + V.visc_y ** 2 + V.visc_z ** 2) * s.h / (s.mu_fluid * np.linalg.norm(OMEGA))

    # the interior: lattice fluid particles with no wall or sphere particle in their support, no lattice site
    # removed from it (the cut at the sphere lies farther than 3h) and their own V_j = 1/ψ_j at every neighbour
    # (whose supports the sphere does not reach either)
    C = F.pairs
    lattice = P.phase == FLUID
    interior = lattice & (np.linalg.norm(r, axis=0) > solver.bodies.radius[0] + s.support + 1e-9)
    for i in np.nonzero(interior)[0]:
        row = C.neighbour[C.first[i]:C.first[i] + C.count[i]]
        interior[i] = bool(np.all(P.phase[row] == FLUID) and np.all(np.abs(F.vol[row] / F.vol[i] - 1.0) < 1e-12))
    G = F.matrix(F.mu, P.x, P.y, P.z)
    matrix_rows = np.sqrt(sum((G @ c) ** 2 for c in rigid)) * s.h / (s.mu_fluid * np.linalg.norm(OMEGA))
    scale = np.abs(G.data).max()
    print(f"lambda_mu {viscosity_ratio:g}: {interior.sum()} interior particles, force there max "
          f"{force[interior].max():.2e} mu|w|/h (matrix rows {matrix_rows[interior].max() / scale:.2e} of its "
          f"largest entry); elsewhere on the fluid {force[lattice & ~interior].max():.3f}")
    assert interior.sum() > 300
    assert force[interior].max() < 1e-12
    assert matrix_rows[interior].max() < 1e-12 * scale
