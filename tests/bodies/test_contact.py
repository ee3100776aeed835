"""Near contact: surface gaps of discs and ellipses, the repulsion and the lubrication impulse
(isphcli/sph/contact.py), against closed-form geometry, Newton's third law and the lubrication formula."""

import math

import numpy as np
import pytest

from isphcli.config.models import CaseConfig
from isphcli.simulation import run_simulation
from isphcli.sph import contact
from isphcli.step.settings import step_acceleration
from tests.validation.runner import load

OPEN_BOX = (0.0, 0.0, 100.0, 100.0, False, False)


def _brute_force_gap(xi, yi, ai, bi, pi, xj, yj, aj, bj, pj, n=4000):
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)

    def curve(x, y, a, b, p):
        ex, ey = a * np.cos(t), b * np.sin(t)
        return x + np.cos(p) * ex - np.sin(p) * ey, y + np.sin(p) * ex + np.cos(p) * ey

    px, py = curve(xi, yi, ai, bi, pi)
    qx, qy = curve(xj, yj, aj, bj, pj)
    return np.sqrt(((px[:, None] - qx[None]) ** 2 + (py[:, None] - qy[None]) ** 2).min())


def test_disc_pair_gap_is_centre_distance_less_radii():
    g, nx, ny, px, py, ri, rj = contact.pair_gap(1.0, 2.0, 0.5, 0.5, 0.0, 1.6, 3.0, 0.3, 0.3, 0.0)
    d = math.hypot(0.6, 1.0)
    assert g == pytest.approx(d - 0.8, abs=1e-15)
    assert (nx, ny) == pytest.approx((-0.6 / d, -1.0 / d))
    assert (ri, rj) == (0.5, 0.3)
    # the contact point lies midway between the two surfaces on the centre line
    assert math.hypot(px - 1.6, py - 3.0) == pytest.approx(0.3 + 0.5 * g)


@pytest.mark.parametrize("phi_i, phi_j, sep", [(0.0, 0.0, (2.5, 0.0)), (0.0, 0.0, (0.0, 1.4)),
                                                (0.7, -0.3, (1.6, 1.1)), (1.2, 0.4, (-0.9, 1.8))])
def test_ellipse_pair_gap_matches_closed_form_and_dense_sampling(phi_i, phi_j, sep):
    a, b = 0.5, 0.25
    g, nx, ny, px, py, ri, rj = contact.pair_gap(0.0, 0.0, a, b, phi_i, sep[0], sep[1], a, b, phi_j)
    if phi_i == phi_j == 0.0 and sep[1] == 0.0:
        assert g == pytest.approx(sep[0] - 2 * a, abs=1e-12)  # tip to tip
        assert ri == pytest.approx(b * b / a)  # curvature radius at the tip
    elif phi_i == phi_j == 0.0:
        assert g == pytest.approx(sep[1] - 2 * b, abs=1e-12)  # flank to flank
        assert ri == pytest.approx(a * a / b)
    brute = _brute_force_gap(0.0, 0.0, a, b, phi_i, sep[0], sep[1], a, b, phi_j)
    assert g == pytest.approx(brute, abs=2e-6) and g <= brute + 1e-12
    assert math.hypot(nx, ny) == pytest.approx(1.0)
    # n points from j towards i
    assert nx * (0.0 - sep[0]) + ny * (0.0 - sep[1]) > 0.0


def test_ellipse_and_disc_along_the_major_axis():
    g, *_ = contact.pair_gap(0.0, 0.0, 0.5, 0.2, 0.0, 1.3, 0.0, 0.4, 0.4, 0.0)
    assert g == pytest.approx(1.3 - 0.5 - 0.4, abs=1e-12)


def test_overlapping_pairs_have_a_negative_gap():
    g, *_ = contact.pair_gap(0.0, 0.0, 0.5, 0.5, 0.0, 0.9, 0.0, 0.5, 0.5, 0.0)
    assert g == pytest.approx(-0.1)
    g, *_ = contact.pair_gap(0.0, 0.0, 0.5, 0.25, 0.0, 0.9, 0.0, 0.5, 0.25, 0.0)
    assert g < -0.05


@pytest.mark.parametrize("phi", [0.0, 0.3, math.pi / 4, 1.3, math.pi / 2])
def test_wall_gap_of_a_tilted_ellipse_is_its_support_function(phi):
    a, b = 0.5, 0.25
    g, nx, ny, px, py, r = contact.wall_gap(2.0, 1.0, a, b, phi, 1, 0.0)
    extent = math.sqrt(a * a * math.sin(phi) ** 2 + b * b * math.cos(phi) ** 2)
    assert g == pytest.approx(1.0 - extent, abs=1e-14)
    assert (nx, ny) == (0.0, 1.0)
    assert py == pytest.approx(1.0 - extent, abs=1e-14)  # the support point is the lowest point
    c, s = math.cos(phi), math.sin(phi)
    bx, by = c * (px - 2.0) + s * (py - 1.0), -s * (px - 2.0) + c * (py - 1.0)
    assert (bx / a) ** 2 + (by / b) ** 2 == pytest.approx(1.0)
    # against the right wall x = 3 the normal points to −x
    g, nx, ny, *_ = contact.wall_gap(2.0, 1.0, a, b, phi, 0, 3.0)
    assert nx == -1.0 and g == pytest.approx(1.0 - math.sqrt(a * a * c * c + b * b * s * s))


def _geometry(xs, ys, a, b, phi, walls=()):
    n = len(xs)
    pg, pgeo, wg, wgeo = contact.empty_geometry(n, len(walls))
    contact.contact_geometry(np.array(xs, float), np.array(ys, float), np.array(a, float), np.array(b, float),
                             np.array(phi, float), OPEN_BOX, np.array([w[0] for w in walls], np.int64),
                             np.array([w[1] for w in walls], float), pg, pgeo, wg, wgeo)
    return pg, pgeo, wg, wgeo


def test_repulsion_obeys_newtons_third_law_and_vanishes_beyond_its_range():
    xs, ys, a, b, phi = [1.0, 1.9], [1.0, 1.35], [0.5, 0.5], [0.25, 0.3], [0.4, -0.8]
    geo = _geometry(xs, ys, a, b, phi)
    zeta = 1.5 * geo[0][0]
    fx, fy, tq = np.zeros(2), np.zeros(2), np.zeros(2)
    assert contact.repulsion(np.array(xs), np.array(ys), OPEN_BOX, *geo, zeta, 2.0, 4.0, fx, fy, tq)
    f = contact.repulsion_magnitude(geo[0][0], zeta, 2.0)
    assert f == pytest.approx(2.0 / 9.0)
    assert fx.sum() == pytest.approx(0.0, abs=1e-15) and fy.sum() == pytest.approx(0.0, abs=1e-15)
    # angular momentum about the origin: Σ τ_b + X_b × F_b = 0 (the pair's forces act along one line)
    total = sum(tq[k] + xs[k] * fy[k] - ys[k] * fx[k] for k in range(2))
    assert total == pytest.approx(0.0, abs=1e-14)
    assert abs(tq[0]) > 1e-3  # an ellipse touched off its axes turns
    assert not contact.repulsion(np.array(xs), np.array(ys), OPEN_BOX, *geo, 0.9 * geo[0][0], 2.0, 4.0, fx, fy, tq)
    assert not fx.any() and not fy.any() and not tq.any()


def test_wall_repulsion_acts_through_the_mirror_image():
    xs, ys = [2.0], [0.55]
    geo = _geometry(xs, ys, [0.5], [0.5], [0.0], walls=[(1, 0.0)])
    fx, fy, tq = np.zeros(1), np.zeros(1), np.zeros(1)
    zeta = 0.2
    contact.repulsion(np.array(xs), np.array(ys), OPEN_BOX, *geo, zeta, 1.0, 3.0, fx, fy, tq)
    assert fy[0] == pytest.approx(3.0 * ((zeta - 2 * 0.05) / zeta) ** 2) and fx[0] == 0.0 and tq[0] == 0.0


def test_lubrication_coefficient_is_the_cylinder_formula_less_its_cutoff_value():
    mu, r, hc = 0.01, 0.25, 0.1
    for h in (0.02, 0.05):
        c = contact.lubrication_coefficient(h, r, hc, 1e-4, mu)
        assert c == pytest.approx(3 * math.sqrt(2) * math.pi * mu * r ** 1.5 * (h ** -1.5 - hc ** -1.5))
    assert contact.lubrication_coefficient(hc, r, hc, 1e-4, mu) == 0.0
    assert contact.lubrication_coefficient(1e-6, r, hc, 1e-4, mu) == contact.lubrication_coefficient(1e-4, r, hc,
                                                                                                      1e-4, mu)


def test_lubrication_impulse_is_implicit_and_conserves_momentum():
    xs, ys = np.array([1.0, 2.04]), np.array([1.0, 1.0])
    geo = _geometry(xs, ys, [0.5, 0.5], [0.5, 0.5], [0.0, 0.0])
    u, v, w = np.array([0.3, -0.1]), np.array([0.2, -0.05]), np.zeros(2)
    mass, inertia = np.array([0.8, 1.6]), np.array([0.05, 0.1])
    on = np.ones(2, np.bool_)
    fx, fy, tq = np.zeros(2), np.zeros(2), np.zeros(2)
    dt, mu, hc = 0.5, 0.05, 0.1
    p0 = (mass * u).sum(), (mass * v).sum()
    assert contact.lubrication(xs, ys, OPEN_BOX, u, v, w, mass, inertia, on, on, *geo, hc, 1e-4, mu, dt, fx, fy, tq)
    c = contact.lubrication_coefficient(0.04, 0.25, hc, 1e-4, mu)
    # n points from disc 1 to disc 0 (−x): the normal relative velocity w = −(u₀ − u₁), by backward Euler
    w_new = -0.4 / (1.0 + c * dt * (1 / 0.8 + 1 / 1.6))
    assert -(u[0] - u[1]) == pytest.approx(w_new)
    assert v.tolist() == [0.2, -0.05]  # the tangential motion is untouched
    assert (mass * u).sum() == pytest.approx(p0[0]) and (mass * v).sum() == pytest.approx(p0[1])
    assert fx[0] == pytest.approx(-fx[1]) and fx[0] < 0.0  # approaching discs are pushed apart
    assert not w.any()


def _keep_apart(xs, ys, old, new, mass, inertia, walls=(), floor=0.01, dt=0.1, a=None, b=None, phi=None):
    n = len(xs)
    a = [0.5] * n if a is None else a
    geo = _geometry(xs, ys, a, a if b is None else b, [0.0] * n if phi is None else phi, walls=walls)
    on = np.ones(n, np.bool_)
    fx, fy, tq = np.zeros(n), np.zeros(n), np.zeros(n)
    old = [np.array(c, float) for c in old]
    new = [np.array(c, float) for c in new]
    acted = contact.keep_apart(np.array(xs, float), np.array(ys, float), OPEN_BOX, *old, *new, np.array(mass, float),
                               np.array(inertia, float), on, on, *geo, floor, dt, fx, fy, tq, 20)
    return acted, geo, new, (fx, fy, tq)


def test_keep_apart_stops_a_landing_disc_at_the_smallest_gap_without_a_bounce():
    # a disc 0.05 above the floor y = 0, falling at 0.3 and (after the projection) 0.32: unchecked it would
    # reach 0.05 − 0.1 · 0.31 = 0.019 this step and −0.013 the next; the constraint leaves it room to stop at
    # the floor 0.01 in the next step without a bounce, so this step's speed is (0.01 − 0.05 + 0.015)/0.1 = −0.25
    dt, floor = 0.1, 0.01
    acted, geo, (u, v, w), (fx, fy, tq) = _keep_apart([2.0], [0.55], ([0.1], [-0.3], [0.2]), ([0.1], [-0.32], [0.2]),
                                                      [0.8], [0.05], walls=[(1, 0.0)], floor=floor, dt=dt)
    assert acted
    assert v[0] == pytest.approx((floor - 0.05 + 0.5 * dt * 0.3) / dt)
    gap_after = 0.05 + 0.5 * dt * (-0.3 + v[0])
    assert gap_after > floor and gap_after + 0.5 * dt * v[0] == pytest.approx(floor)
    assert u[0] == 0.1 and w[0] == 0.2  # the tangential motion and the spin of a disc are untouched
    assert fy[0] == pytest.approx(0.8 * (v[0] + 0.32) / dt) and fx[0] == 0.0 and tq[0] == 0.0
    # far from the floor, or moving away from it, nothing acts
    assert not _keep_apart([2.0], [0.9], ([0.0], [-0.3], [0.0]), ([0.0], [-0.32], [0.0]), [0.8], [0.05],
                           walls=[(1, 0.0)], floor=floor, dt=dt)[0]
    assert not _keep_apart([2.0], [0.505], ([0.0], [0.1], [0.0]), ([0.0], [0.1], [0.0]), [0.8], [0.05],
                           walls=[(1, 0.0)], floor=floor, dt=dt)[0]


def test_keep_apart_conserves_the_pairs_momentum_and_holds_every_constraint():
    # two ellipses closing fast, off their axes, the lower one landing on the floor at the same time (the
    # floor's constraint binds only with the pair's impulse, which the pair's constraint must survive): after
    # the sweeps no gap may close below the floor, and the pair's impulses are equal and opposite
    xs, ys, a, b, phi = [1.0, 1.8], [0.8, 1.15], [0.5, 0.5], [0.25, 0.25], [0.3, -0.5]
    mass, inertia = [0.8, 1.6], [0.03, 0.07]
    old = ([0.4, -0.4], [-0.1, -1.0], [0.1, -0.2])
    dt, floor = 0.1, 0.01
    acted, geo, new, (fx, fy, tq) = _keep_apart(xs, ys, old, [list(c) for c in old], mass, inertia,
                                                walls=[(1, 0.5)], floor=floor, dt=dt, a=a, b=b, phi=phi)
    assert acted
    pg, pgeo, wg, wgeo = geo
    u, v, w = new

    def normal_speed(vel, nx, ny, px, py, k):
        return (vel[0][k] - vel[2][k] * (py - ys[k])) * nx + (vel[1][k] + vel[2][k] * (px - xs[k])) * ny

    nx, ny, px, py = pgeo[0, :4]
    w_old = normal_speed(old, nx, ny, px, py, 0) - normal_speed(old, nx, ny, px, py, 1)
    w_new = normal_speed(new, nx, ny, px, py, 0) - normal_speed(new, nx, ny, px, py, 1)
    assert pg[0] + 0.5 * dt * (w_old + w_new) >= min(pg[0], floor) - 1e-12
    assert pg[0] + 0.5 * dt * w_old + dt * w_new >= min(pg[0], floor) - 1e-12
    for k in range(2):
        nx, ny, px, py = wgeo[k, 0, :4]
        wk_old, wk_new = normal_speed(old, nx, ny, px, py, k), normal_speed(new, nx, ny, px, py, k)
        assert wg[k, 0] + 0.5 * dt * wk_old + dt * wk_new >= min(wg[k, 0], floor) - 1e-12
    # the floor (normal +y) takes momentum along y only, so the x-momentum of the pair is kept
    assert sum(m * (un - uo) for m, un, uo in zip(mass, u, old[0])) == pytest.approx(0.0, abs=1e-14)
    assert fx.sum() == pytest.approx(0.0, abs=1e-13)


def test_body_force_limit_uses_the_acceleration_that_acts():
    cfg = load("sdd", numerics__resolution=8)
    assert step_acceleration(cfg, 0.0, -1.0, True) == pytest.approx(1.0 - 1.0 / 1.25)
    full = CaseConfig.model_validate({**cfg.model_dump(mode="json"), "numerics": {
        **cfg.numerics.model_dump(mode="json"), "body_force_limit": "full"}})
    assert step_acceleration(full, 0.0, -1.0, True) == 1.0
    # along a periodic axis there is no hydrostatic pressure to take out: the fluid feels all of g
    chan = load("poiseuille")
    assert step_acceleration(chan, *chan.physics.gravity, True) == pytest.approx(math.hypot(*chan.physics.gravity))


@pytest.mark.parametrize("model", ["repulsion", "lubrication", "none"])
def test_a_disc_settling_onto_the_bottom_never_overlaps_it(model):
    # the wall's repulsion at zero gap, 2 × 1.0, is ten times the disc's buoyant weight 0.25 π/4 (with 0.1, less
    # than the weight, the disc was measured to sink 0.05 D into the wall)
    cfg = load("sdd", numerics__resolution=8, numerics__viscous="implicit", output__particle_frames=False,
               bodies__0__center=[4.0, 1.0], domain__height=6.0, time__end=8.0, time__interval=0.25,
               contact__model=model, contact__particle_stiffness=1.0)
    rec = run_simulation(cfg)
    assert rec.status == "completed"
    gap = np.asarray(rec.body_wall_gap)[:, 0]
    y = np.asarray(rec.body_y)[:, 0]
    print(model, "smallest wall gap", gap.min(), "final y", y[-1], "contact steps", rec.contact_steps[-1])
    assert gap.min() > 0.0
    # the bottom wall is the nearest, and the recorded gap is the smallest since the previous sample
    assert 0.0 <= (y[-1] - 0.5) - gap[-1] < 0.01
    assert gap[-1] < 0.2 and rec.contact_steps[-1] > 0  # it came down and the contact force acted
    assert np.isnan(np.asarray(rec.body_gap)).all()  # one body: no pair gap
    if model == "repulsion":
        # a force that holds the disc off the wall leaves the no-overlap constraint idle: bitwise the force alone
        alone = run_simulation(cfg.model_copy(update={"contact": cfg.contact.model_copy(update={"no_overlap": False})}))
        for name in ("body_y", "body_v", "body_wall_gap", "body_contact_fy"):
            assert np.array_equal(np.asarray(getattr(rec, name)), np.asarray(getattr(alone, name))), name


@pytest.mark.parametrize("no_overlap", [False, True])
def test_a_soft_wall_repulsion_lets_a_disc_sink_unless_no_overlap_holds_it(no_overlap):
    # the wall's repulsion at zero gap, 2 × 0.05, is half the disc's buoyant weight 0.25 π/4 · 1: the force
    # alone lets the disc sink into the wall; the no-overlap constraint stops it at 0.01 Δx
    cfg = load("sdd", numerics__resolution=8, numerics__viscous="implicit", output__particle_frames=False,
               bodies__0__center=[4.0, 1.0], domain__height=6.0, time__end=6.0, time__interval=0.25,
               contact__model="repulsion", contact__particle_stiffness=0.05, contact__no_overlap=no_overlap)
    rec = run_simulation(cfg)
    assert rec.status == "completed"
    gap = np.asarray(rec.body_wall_gap)[:, 0]
    print("no_overlap", no_overlap, "smallest wall gap", gap.min(), "last", gap[-1])
    if no_overlap:
        assert gap.min() >= 0.01 / 8 * (1.0 - 1e-9)
        assert gap[-1] < 0.01  # it came down onto the floor and rests there
    else:
        assert gap.min() < -0.01


def test_bodies_driven_into_each_other_fail_the_run_naming_both():
    """No overlap with every contact model ('none' here): two held discs prescribed to move into each other cannot
    be stopped; the run ends failed with both names and the overlap, and keeps what it had."""
    discs = [dict(name="driven", diameter=1.0, center=[2.4, 3.0], motion="fixed", velocity=[0.5, 0.0]),
             dict(name="other", diameter=1.0, center=[3.65, 3.0], motion="fixed", velocity=[-0.5, 0.0])]
    cfg = load("sdd", numerics__resolution=8, numerics__viscous="implicit", output__particle_frames=False,
               domain__width=6.0, domain__height=6.0, bodies=discs, physics__gravity=[0.0, 0.0], time__end=1.0,
               time__interval=0.05)
    assert cfg.contact.model.value == "none"
    rec = run_simulation(cfg)
    print(rec.status)
    assert rec.status.startswith("failed: bodies driven and other overlap by")
    t_contact = 0.25 / 1.0  # the gap closes at the relative speed 1, and the step after it overlaps
    step = float(np.asarray(rec.dt)[-1])
    assert t_contact <= float(rec.status.split("(t = ")[1].split(",")[0]) + step < t_contact + 2.5 * step
    assert len(rec.time) > 4  # what it had is kept
