"""A free body turns with the fluid whatever the penalty viscosity (the stress form of the viscous term), a
disc held in a rigidly rotating fluid feels no viscous torque, and a run that runs away says so."""

import numpy as np
import pytest

from isphcli.cases.builders import build
from isphcli.particles import SOLID
from isphcli.simulation import run_simulation
from isphcli.step import StepSolver
from tests.validation.runner import load

SHEAR = dict(numerics__viscous="implicit", time__end=1.0, time__interval=0.5, output__particle_frames=False)


def _viscous_torque(form, ratio, omega=0.8):
    """Viscous torque on a disc (D = 1, D/Δx = 10) held rotating with the fluid around it at Ω, all of it in
    rigid rotation about the disc's centre; the walls lie beyond the kernel's reach of the disc."""
    cfg = load("sdd", domain__width=6.0, domain__height=6.0, bodies__0__center=[3.0, 3.0],
               bodies__0__motion="fixed", bodies__0__angular_velocity=omega, numerics__resolution=10,
               numerics__viscosity_ratio=ratio, numerics__viscous_form=form, physics__gravity=[0.0, 0.0])
    setup = build(cfg)
    P = setup.particles
    P.u[:] = -omega * (P.y - 3.0)
    P.v[:] = omega * (P.x - 3.0)
    solver = StepSolver(cfg, setup)
    solver.nl.update(P.x, P.y)
    solver.viscous.update_band_rotation(P.x, P.y)
    solver.fields.refresh(P.x, P.y, viscous_force=solver.viscous.explicit_force())
    disc = P.phase == SOLID
    fx = solver.fields.vol[disc] * solver.viscous.visc_x[disc]
    fy = solver.fields.vol[disc] * solver.viscous.visc_y[disc]
    return float(np.sum((P.x[disc] - 3.0) * fy - (P.y[disc] - 3.0) * fx)) / cfg.physics.reynolds


def test_disc_held_in_a_rigidly_rotating_fluid_feels_no_viscous_torque():
    base = _viscous_torque("laplacian", 1.0)  # no contrast: only the lattice's own discretisation error
    stress = _viscous_torque("stress", 1000.0)
    relative = _viscous_torque("body_relative", 1000.0)
    laplacian = _viscous_torque("laplacian", 1000.0)
    # the Stokes torque 4π μ Ω R² of a disc turning in fluid at rest, for scale
    stokes = 4.0 * np.pi * 0.8 * 0.25 / 39.15
    print(f"torque: laplacian λ=1000 {laplacian:.3e}, stress λ=1000 {stress:.3e}, no contrast {base:.3e}, "
          f"Stokes scale {stokes:.3e}")
    assert abs(laplacian) > 0.5 * stokes  # the Laplacian form brakes the rigid rotation ...
    assert abs(stress - base) < 1e-10 * stokes  # ... the stress form's excess viscosity adds nothing
    assert abs(relative - base) < 1e-10 * stokes  # ... nor the body-relative form's, turning with the band
    assert abs(base) < 0.05 * stokes  # measured 0.030: the Laplacian's error at the ring-lattice interface


def _two_disc_forces(form, ratio, omega=0.8, centre=(3.0, 3.0)):
    """Viscous force on every particle with two discs (D = 1, D/Δx = 10) a tenth of a diameter apart, held moving
    as parts of one rigid rotation about ``centre`` with the fluid around them."""
    cx, cy = centre
    discs = []
    for k, (bx, by) in enumerate([(2.45, 3.0), (3.55, 3.0)]):
        discs.append(dict(name=f"disc{k}", diameter=1.0, center=[bx, by], motion="fixed",
                          velocity=[-omega * (by - cy), omega * (bx - cx)], angular_velocity=omega))
    cfg = load("sdd", domain__width=6.0, domain__height=6.0, bodies=discs, numerics__resolution=10,
               numerics__viscosity_ratio=ratio, numerics__viscous_form=form, physics__gravity=[0.0, 0.0])
    setup = build(cfg)
    P = setup.particles
    P.u[:] = -omega * (P.y - cy)
    P.v[:] = omega * (P.x - cx)
    solver = StepSolver(cfg, setup)
    solver.nl.update(P.x, P.y)
    solver.viscous.update_band_rotation(P.x, P.y)
    solver.fields.refresh(P.x, P.y, viscous_force=solver.viscous.explicit_force())
    return solver.viscous.visc_x.copy(), solver.viscous.visc_y.copy(), P.phase == SOLID


def test_two_discs_turning_with_the_fluid_between_them_feel_no_excess_viscosity():
    """Pairs across two bodies' bands and between the bodies: with everything in one rigid rotation the
    body-relative form at λ_μ = 1000 gives the force of the uniform viscosity on every particle, to round-off; the
    Laplacian form brakes the rotation."""
    rx, ry, solid = _two_disc_forces("body_relative", 1000.0)
    bx, by, _ = _two_disc_forces("laplacian", 1.0)
    lx, ly, _ = _two_disc_forces("laplacian", 1000.0)
    scale = 1000.0 * 0.8 * 10
    assert np.abs(np.hypot(lx - bx, ly - by)).max() > 0.05 * scale
    assert np.abs(np.hypot(rx - bx, ry - by)).max() < 1e-11 * scale


@pytest.fixture(scope="module", params=["stress", "body_relative"])
def shear_rates(request):
    out = {}
    for ratio in (10, 100, 1000):
        rec = run_simulation(load("sdr", numerics__viscosity_ratio=ratio, numerics__viscous_form=request.param,
                                  **SHEAR))
        assert rec.status == "completed", rec.status
        out[ratio] = np.asarray(rec.body_omega)[-1, 0] / 0.5
    return out


def test_free_disc_in_shear_turns_at_a_rate_independent_of_the_viscosity_ratio(shear_rates):
    """Both forms that leave a rigid motion alone: the stress form everywhere, the body-relative form inside the
    body (its band's term is relative to the body's own, lagged, rate)."""
    rates = shear_rates
    print("ω/γ̇ at t = 1:", rates)
    assert -0.5 < rates[100] < -0.35  # turning with the shear's vorticity (clockwise), below the Stokes 1/2
    for ratio in (10, 1000):
        assert rates[ratio] == pytest.approx(rates[100], rel=0.01)


def test_the_laplacian_form_stops_the_disc_turning():
    rec = run_simulation(load("sdr", numerics__viscosity_ratio=100, numerics__viscous_form="laplacian", **SHEAR))
    rate = np.asarray(rec.body_omega)[-1, 0] / 0.5
    assert abs(rate) < 0.1


def test_a_runaway_body_fails_the_run_and_keeps_what_it_had():
    # a held disc driven at a surface speed |Ω|R = 25 U: beyond the default bound of 20 U
    rec = run_simulation(load("sdr", bodies__0__motion="fixed", bodies__0__angular_velocity=50.0,
                              physics__wall_velocity_bottom=0.0, physics__wall_velocity_top=0.0, **SHEAR))
    assert rec.status.startswith("failed: body disc runs away"), rec.status
    assert "exceed numerics.max_speed = 20" in rec.status
    assert rec.time == [0.0] and rec.steps == 0  # failed in its first step; the initial sample is kept


def test_a_collapsing_time_step_fails_the_run():
    # a disc 20 times as dense as the fluid falls ever faster and its advective step shrinks; a factor of 1.5
    # on the step count projected at the first step stands in for a flow that runs away
    rec = run_simulation(load("sdd", physics__density_ratio=20.0, time__max_step_factor=1.5, time__end=3.0,
                              time__interval=0.1, numerics__resolution=8, numerics__viscous="implicit",
                              output__particle_frames=False))
    assert rec.status.startswith("failed: the time step collapsed"), rec.status
    assert 0.0 < rec.time[-1] < 3.0


ROTATING = dict(domain__width=6.0, domain__height=6.0, bodies__0__center=[3.0, 3.0], bodies__0__motion="rotating",
                physics__gravity=[0.0, 0.0], physics__density_ratio=1.0, physics__reynolds=1.0,
                numerics__resolution=8, numerics__viscous="implicit", time__end=0.5, time__interval=0.1,
                time__frame_interval=0.5)


def test_rotate_only_disc_in_fluid_at_rest_stays_at_rest():
    rec = run_simulation(load("sdd", **ROTATING))
    assert rec.status == "completed"
    assert np.abs(np.asarray(rec.body_omega)).max() < 1e-12
    assert np.abs(np.asarray(rec.body_x)[:, 0] - 3.0).max() == 0.0


def test_rotate_only_disc_takes_up_the_rotation_of_the_fluid_around_it():
    omega = 0.5
    rec = run_simulation(load("sdd", initial_flow__kind="rigid_rotation", initial_flow__angular_velocity=omega,
                              initial_flow__center=[3.0, 3.0], **ROTATING))
    assert rec.status == "completed"
    x, y = rec.particle_x[-1] - 3.0, rec.particle_y[-1] - 3.0
    u, v = rec.particle_u[-1], rec.particle_v[-1]
    r = np.hypot(x, y)
    # the fluid spins down from the walls (at r = 2–2.5 it turns at 0.22 by t = 0.5): compare with the ring
    # just outside the disc
    ring = (rec.particle_phase == 0) & (r > 0.55) & (r < 0.75)
    fluid_rate = np.sum(x[ring] * v[ring] - y[ring] * u[ring]) / np.sum(r[ring] ** 2)
    disc_rate = np.asarray(rec.body_omega)[-1, 0]
    torque = np.asarray(rec.body_torque)[-1, 0]
    print(f"disc ω {disc_rate:.5f}, fluid ring {fluid_rate:.5f}, torque {torque:.3e}")
    assert np.abs(np.asarray(rec.body_u)).max() == 0.0 and np.abs(np.asarray(rec.body_v)).max() == 0.0
    assert disc_rate == pytest.approx(fluid_rate, rel=0.02)
    assert np.asarray(rec.body_omega)[1, 0] > 0.5 * omega  # it spins up within the first tenth
