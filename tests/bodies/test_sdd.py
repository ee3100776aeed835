"""Bodies in the ISPH step: buoyancy, rest, symmetry, rigidity, WHM/WAM agreement, an SDD smoke run."""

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


def test_whm_and_wam_agree_without_contrast():
    base = dict(physics__density_ratio=1.0, numerics__viscosity_ratio=1.0, time__end=0.5,
                bodies__0__velocity=[0.0, -0.3], **QUICK)
    a = run_simulation(load("sdd", numerics__scheme="WHM", **base))
    b = run_simulation(load("sdd", numerics__scheme="WAM", **base))
    assert np.array_equal(np.asarray(a.body_y), np.asarray(b.body_y))
    assert np.array_equal(np.asarray(a.body_v), np.asarray(b.body_v))


def _disc_masses(resolution, body_mass):
    from isphcli.cases.builders import build
    from isphcli.step import StepSolver

    cfg = load("sdd", numerics__resolution=resolution, numerics__body_mass=body_mass, output__particle_frames=False)
    solver = StepSolver(cfg, build(cfg))
    b = solver.bodies
    return solver, solver.mass[b.particles[b.start[0]:b.start[1]]]


def test_geometric_body_mass_gives_the_disc_the_mass_of_its_shape():
    disc_mass = 1.25 * np.pi * 0.5 ** 2
    plain, m_plain = _disc_masses(8, "particles")
    geometric, m_geo = _disc_masses(8, "geometric")
    # m_i = ρ_s/ψ_i⁰: at D/Δx = 8 the kernel sums make the disc 3 % too large (its weight with it)
    assert plain.body_volume_ratio[0] == pytest.approx(m_plain.sum() / disc_mass, rel=1e-12)
    assert abs(plain.body_volume_ratio[0] - 1.0) > 0.02
    assert m_geo.sum() == pytest.approx(disc_mass, rel=1e-12)
    assert np.allclose(m_geo, m_plain / plain.body_volume_ratio[0], rtol=1e-14, atol=0)
    # only the body's particles change
    fluid = plain.p.phase != 1
    assert np.array_equal(plain.mass[fluid], geometric.mass[fluid])
