"""Body fills (numerics.body_fill; docs/method.md, Body geometry): the offset fill of an ellipse against the
shape's area and inertia, its spacing and symmetry, its number density against the fluid's; the disc's
default stays the paper's rings. Tolerances are those measured by benchmarks/body_fill.py (docs/results.md,
Body fill), rounded up."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from isphcli.cases.builders import body_particles, build
from isphcli.cases.geometry import disc_rings, ellipse_rings, offset_fill
from isphcli.config.loading import load_case
from isphcli.config.models import BodyFill, BodyShape, CaseConfig
from isphcli.particles import FLUID
from tests.isph_testing import REPO

SHAPES = [(aspect, res) for aspect in (1, 2, 3, 4) for res in (10, 18, 24, 36)]


def _measure(aspect: float, resolution: float, fill: str, angle: float = 0.0) -> dict:
    """V/A = Σ 1/ψ⁰_i/A, I/I₀ and the body's ψ⁰ over the fluid bulk's, from the solver's own set-up."""
    from isphcli.step import StepSolver

    config = CaseConfig.model_validate({
        "case": "sed", "domain": {"width": 3.0, "height": 3.0},
        "bodies": [{"name": "body", "shape": "disc" if aspect == 1 else "ellipse", "diameter": 1.0,
                    "aspect_ratio": aspect, "center": [1.5, 1.5], "angle": angle}],
        "numerics": {"resolution": resolution, "body_fill": fill}, "output": {"particle_frames": False}})
    setup = build(config)
    solver = StepSolver(config, setup)
    p, B = setup.particles, setup.bodies
    on = B.particles[B.start[0]:B.start[1]]
    vol = solver.fields.mass / p.rest_density
    a, b = config.bodies[0].semi_axes
    r2 = (p.x[on] - 1.5) ** 2 + (p.y[on] - 1.5) ** 2
    bulk = ((p.phase == FLUID) & (np.hypot(p.x - 1.5, p.y - 1.5) > a + solver.settings.support)
            & (np.minimum.reduce([p.x, 3 - p.x, p.y, 3 - p.y]) > solver.settings.support))
    psi_f = np.median(1.0 / vol[bulk])
    return {"volume": solver.fields.body_volume_ratio[0],
            "inertia": np.sum(vol[on] * r2) / (math.pi * a * b * (a * a + b * b) / 4),
            "psi_mean": np.mean(1.0 / vol[on]) / psi_f, "psi_spread": np.std(1.0 / vol[on]) / psi_f}


@pytest.mark.parametrize("aspect, res", SHAPES)
def test_offset_fill_keeps_its_particles_apart_and_inside(aspect, res):
    dx = 1.0 / res
    a, b = 0.5, 0.5 / aspect
    x, y = offset_fill(a, b, dx)
    pts = np.c_[x, y]
    nn = cKDTree(pts).query(pts, 2)[0][:, 1]
    assert nn.min() >= 0.8 * dx  # measured: 0.81 Δx at the least (ellipses), 0.91 Δx (discs)
    assert np.all((x / a) ** 2 + (y / b) ** 2 < 1.0)
    if res >= 18:
        # one particle per Δx², the fluid lattice's number density (measured 0.967 to 1.009)
        assert 0.96 <= x.size * dx * dx / (math.pi * a * b) <= 1.01


@pytest.mark.parametrize("aspect, res", SHAPES)
def test_offset_fill_is_symmetric_about_both_axes(aspect, res):
    x, y = offset_fill(0.5, 0.5 / aspect, 1.0 / res)
    tree = cKDTree(np.c_[x, y])
    for mx, my in ((-x, y), (x, -y)):
        d, _ = tree.query(np.c_[mx, my])
        assert d.max() < 1e-12


def test_the_old_ellipse_rings_crowd_the_flat_sides_and_the_offset_fill_does_not():
    dx = 1.0 / 18
    area = math.pi * 0.5 * 0.25
    assert ellipse_rings(0.5, 0.25, dx)[0].size * dx * dx / area > 1.7  # 221 particles for 127 Δx²
    assert offset_fill(0.5, 0.25, dx)[0].size == 125


def test_auto_keeps_the_disc_rings_and_fills_an_ellipse_along_its_offsets():
    dx = 1.0 / 18
    for fill in (BodyFill.auto, BodyFill.rings):
        x, y = body_particles(BodyShape.disc, 0.5, 0.5, dx, fill)
        rx, ry = disc_rings(0.5, dx)
        assert np.array_equal(x, rx) and np.array_equal(y, ry)  # bitwise: Table 1 depends on it
    x, _ = body_particles(BodyShape.ellipse, 0.5, 0.25, dx, BodyFill.auto)
    assert np.array_equal(x, offset_fill(0.5, 0.25, dx)[0])
    x, _ = body_particles(BodyShape.ellipse, 0.5, 0.25, dx, BodyFill.rings)
    assert np.array_equal(x, ellipse_rings(0.5, 0.25, dx)[0])
    sdd = build(load_case(REPO / "configs" / "sdd_quick.yaml"))
    rings = build(load_case(REPO / "configs" / "sdd_quick.yaml", {"numerics.body_fill": "rings"}))
    assert np.array_equal(sdd.particles.x, rings.particles.x) and np.array_equal(sdd.particles.y, rings.particles.y)


@pytest.mark.parametrize("aspect, res, angle, volume_tol, inertia_tol", [
    (2, 18, 45.0, 0.02, 0.04),   # the SED set-up at A/Δx = 18: measured V/A 0.9825, I/I₀ 0.9655
    (2, 36, 0.0, 0.005, 0.005),  # measured 0.9981, 0.9966
    (3, 24, 0.0, 0.01, 0.025),   # measured 0.9948, 0.9777
    (1, 18, 0.0, 0.002, 0.007),  # a disc under 'offset': measured 0.9985, 0.9937
])
def test_offset_fill_has_the_shapes_area_and_inertia(aspect, res, angle, volume_tol, inertia_tol):
    m = _measure(aspect, res, "offset", angle)
    assert m["volume"] == pytest.approx(1.0, abs=volume_tol)
    assert m["inertia"] == pytest.approx(1.0, abs=inertia_tol)


def test_offset_fill_has_the_fluids_number_density_where_the_rings_do_not():
    new = _measure(2, 18, "offset")
    old = _measure(2, 18, "rings")
    # measured: ψ_s/ψ_f 1.035 ± 0.104 (offset) against 1.775 ± 0.339 (rings)
    assert new["psi_mean"] == pytest.approx(1.0, abs=0.05) and new["psi_spread"] < 0.12
    assert old["psi_mean"] > 1.7 and old["psi_spread"] > 0.3
