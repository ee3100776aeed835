"""Bodies in the ISPH step: buoyancy, rest, symmetry, rigidity, WHM against WAM, an SDD smoke run."""

import numpy as np
import pytest

from isphcli.simulation import run_simulation
from tests.validation.runner import load

QUICK = dict(numerics__resolution=8, numerics__viscous="implicit", output__particle_frames=False)


def test_held_disc_feels_its_buoyant_weight():
    cfg = load("sdd", numerics__resolution=12, numerics__viscous="implicit", time__end=1.0, time__interval=0.5,
               domain__height=8.0, output__particle_frames=False, bodies__0__motion="fixed",
               bodies__0__center=[4.0, 4.0])
    rec = run_simulation(cfg)
    assert rec.status == "completed"
    fy = np.asarray(rec.body_fy)[-1, 0]
    buoyant_weight = -(1.25 - 1.0) * 1.0 * np.pi * 0.5 ** 2
    print("held disc force", fy, "buoyant weight", buoyant_weight, "rel", fy / buoyant_weight - 1)
    assert fy == pytest.approx(buoyant_weight, rel=0.01)
    assert abs(np.asarray(rec.body_fx)[-1, 0]) < 1e-6


def test_a_released_disc_starts_with_the_added_mass_acceleration_of_potential_flow():
    """Released from rest, a cylinder first accelerates as in potential flow, its buoyant weight against its own mass
    and the fluid's added mass ρ_f A (coefficient 1): a = (λ_ρ − 1)/(λ_ρ + 1) g = 0.1111 g at λ_ρ = 1.25. Viscous
    (Basset) drag then grows as √t. The velocity correction of Eq. (25) divides each particle's pressure gradient by
    its own density: taken with the fluid's, the body's pressure force would be λ_ρ times too large and a about 10 %
    low. Measured (the shape's weight, D/Δx = 8, Δt = 0.0025, v(0.02)/0.02): 0.1092, −1.7 %; with the paper's
    masses 0.1107 at this step, 0.1140 at Δt = 0.005 and 0.1085 at D/Δx = 12: within 2.6 %, hence the 4 % band."""
    cfg = load("sdd", numerics__dt_max=0.0025, numerics__body_mass="geometric", time__end=0.02,
               time__interval=0.02, **QUICK)
    rec = run_simulation(cfg)
    acceleration = -float(np.asarray(rec.body_v)[-1, 0]) / 0.02
    potential_flow = (1.25 - 1.0) / (1.25 + 1.0)
    print("mean acceleration to t = 0.02:", acceleration, "potential flow:", potential_flow)
    assert acceleration == pytest.approx(potential_flow, rel=0.04)


def test_neutrally_buoyant_disc_stays_at_rest():
    rec = run_simulation(load("sdd", physics__density_ratio=1.0, time__end=2.0, **QUICK))
    assert rec.status == "completed"
    speed = np.hypot(np.asarray(rec.body_u), np.asarray(rec.body_v))
    assert speed.max() < 1e-10
    assert np.abs(np.asarray(rec.body_y)[:, 0] - 16.0).max() < 1e-10


def test_sdd_smoke_symmetry_and_rigidity():
    cfg = load("sdd", time__end=3.0, output__particle_frames=True, time__frame_interval=1.5,
               **{k: v for k, v in QUICK.items() if k != "output__particle_frames"})
    rec = run_simulation(cfg)
    assert rec.status == "completed"
    y = np.asarray(rec.body_y)[:, 0]
    v = np.asarray(rec.body_v)[:, 0]
    # released from rest it accelerates downwards, never upwards
    assert y[-1] < 16.0 - 0.2 and np.all(np.diff(v) < 1e-12)
    # the set-up is mirror symmetric about x = 4: the disc stays on it and does not spin
    # (to the level set by the linear solvers' tolerance, since AMG aggregates are not mirror symmetric)
    assert np.abs(np.asarray(rec.body_x)[:, 0] - 4.0).max() < 1e-7
    assert np.abs(np.asarray(rec.body_omega)[:, 0]).max() < 1e-7
    solid = rec.particle_phase == 1
    d = [np.hypot(px[solid][:, None] - px[solid][None], py[solid][:, None] - py[solid][None])
         for px, py in zip(rec.particle_x, rec.particle_y)]
    assert max(np.abs(dk - d[0]).max() for dk in d) < 1e-12


def _descent(scheme, viscosity_ratio):
    # the paper's body-force limit √(h/|g|): the 30 steps at which the values below were measured
    rec = run_simulation(load("sdd", numerics__scheme=scheme, numerics__viscosity_ratio=viscosity_ratio,
                              time__end=1.0, numerics__body_force_limit="full", **QUICK))
    assert rec.status == "completed" and rec.steps == 30
    return np.asarray(rec.body_y)[:, 0], np.asarray(rec.body_v)[:, 0]


def test_wam_falls_slower_than_whm_at_a_viscosity_contrast_and_equally_without_one():
    # Without contrast (λ_μ = 1) both means give the fluid's viscosity everywhere: identical runs, the
    # control. At λ_μ = 100 the arithmetic mean spreads the solid's viscosity into the fluid band around
    # the disc, which then falls more slowly (the paper's trend; docs/results.md, Table 1).
    whm_1, wam_1 = _descent("WHM", 1.0), _descent("WAM", 1.0)
    assert np.array_equal(whm_1[0], wam_1[0]) and np.array_equal(whm_1[1], wam_1[1])
    (y_whm, v_whm), (y_wam, v_wam) = _descent("WHM", 100.0), _descent("WAM", 100.0)
    assert v_wam[-1] > 0.8 * v_whm[-1]  # at t = 1: WAM 26 % slower than WHM (-0.0595 against -0.0801)
    assert y_wam[-1] > y_whm[-1]
    # the values at t = 1 (D/Δx = 8, implicit, 30 steps, the stress form of the viscous term), measured; the
    # contrast moves them off λ_μ = 1
    assert v_whm[-1] == pytest.approx(-0.08014241, rel=1e-6)
    assert v_wam[-1] == pytest.approx(-0.05945919, rel=1e-6)
    assert whm_1[1][-1] == pytest.approx(-0.08677819, rel=1e-6)
    assert y_whm[-1] == pytest.approx(15.95635197, abs=1e-7)
    assert y_wam[-1] == pytest.approx(15.96729400, abs=1e-7)


def _solver(case, resolution, **overrides):
    from isphcli.cases.builders import build
    from isphcli.step import StepSolver

    cfg = load(case, numerics__resolution=resolution, output__particle_frames=False, **overrides)
    return StepSolver(cfg, build(cfg))


def _disc_masses(resolution, body_mass):
    solver = _solver("sdd", resolution, numerics__body_mass=body_mass)
    b = solver.bodies
    return solver, solver.fields.mass[b.particles[b.start[0]:b.start[1]]]


def test_geometric_body_mass_gives_the_disc_the_mass_of_its_shape():
    disc_mass = 1.25 * np.pi * 0.5 ** 2
    plain, m_plain = _disc_masses(8, "particles")
    geometric, m_geo = _disc_masses(8, "geometric")
    # m_i = ρ_s/ψ_i⁰: at D/Δx = 8 the kernel sums make the disc 3 % too large (its weight with it)
    assert plain.fields.body_volume_ratio[0] == pytest.approx(m_plain.sum() / disc_mass, rel=1e-12)
    assert abs(plain.fields.body_volume_ratio[0] - 1.0) > 0.02
    assert m_geo.sum() == pytest.approx(disc_mass, rel=1e-12)
    assert np.allclose(m_geo, m_plain / plain.fields.body_volume_ratio[0], rtol=1e-14, atol=0)
    # only the body's particles change
    fluid = plain.particles.phase != 1
    assert np.array_equal(plain.fields.mass[fluid], geometric.fields.mass[fluid])


def test_lattice_fluid_mass_is_the_bulk_particles_mass_everywhere():
    from isphcli.sph.kernels import lattice_number_density

    plain, lattice = _solver("sdd", 8), _solver("sdd", 8, numerics__fluid_mass="lattice")
    fluid = plain.particles.phase == 0
    # the paper's m_i = ρ_f/ψ_i⁰ starts every fluid particle at ρ_f; the particles beside the disc, where ψ_i⁰ is
    # not the lattice's, get masses off by several per cent
    assert np.allclose(plain.fields.rho[fluid], 1.0, rtol=1e-13, atol=0)
    m_bulk = np.median(plain.fields.mass[fluid])
    assert np.max(np.abs(plain.fields.mass[fluid] / m_bulk - 1.0)) > 0.05
    # the lattice's number density is what the bulk particles of the built case sum (an independent sum)
    psi_l = lattice_number_density(plain.settings.dx, plain.settings.h)
    assert 1.0 / m_bulk == pytest.approx(psi_l, rel=1e-12)
    assert np.all(lattice.fields.mass[fluid] == 1.0 / psi_l)
    # the bodies' and walls' masses are the same in both
    assert np.array_equal(plain.fields.mass[~fluid], lattice.fields.mass[~fluid])


def test_uniform_body_mass_is_the_shape_s_mass_spread_evenly_wherever_the_body_meets_the_lattice():
    # The ellipse of the SED released a quarter of a spacing higher meets the fluid lattice elsewhere: the paper's
    # (and the geometric) masses follow the kernel sums there and move its centre of mass and its inertia; the
    # uniform masses do not (docs/method.md, Body mass)
    def ellipse(body_mass, lift):
        solver = _solver("sed", 8, numerics__body_mass=body_mass,
                         bodies=[{"name": "ellipse", "shape": "ellipse", "diameter": 1.0, "aspect_ratio": 2.0,
                                  "center": [2.0, 24.0 + lift / 8], "angle": 45.0}])
        b = solver.bodies
        idx = b.particles[b.start[0]:b.start[1]]
        m = solver.fields.mass[idx]
        P = solver.particles
        centre = (np.sum(m * P.offset_x[idx]) / m.sum(), np.sum(m * P.offset_y[idx]) / m.sum())
        return m, centre, solver.fields.body_inertia[0], b.area[0]

    m0, c0, i0, area = ellipse("uniform", 0.0)
    m1, c1, i1, _ = ellipse("uniform", 0.25)
    assert np.all(m0 == m0[0]) and m0.sum() == pytest.approx(1.1 * area, rel=1e-12)
    assert np.array_equal(m0, m1) and i0 == i1
    assert np.allclose(c0, 0.0, atol=1e-12) and np.allclose(c1, 0.0, atol=1e-12)
    g0, gc0, gi0, _ = ellipse("geometric", 0.0)
    g1, gc1, gi1, _ = ellipse("geometric", 0.25)
    assert g0.sum() == pytest.approx(g1.sum(), rel=1e-12)  # the same weight, distributed differently
    # measured at A/Δx = 8: the inertia moves by 0.94 %, the centre of mass by 0.0094 A
    assert abs(gi1 / gi0 - 1.0) > 5e-3
    assert np.hypot(*np.subtract(gc1, gc0)) > 5e-3
