"""Bodies checked by their outlines: support function and outline distance against brute force, and the
messages for a body too near a wall, too few particles across its minor axis, two bodies too close."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from isphcli.config.clearance import outline_distance, support
from isphcli.config.errors import ConfigError
from isphcli.config.loading import load_case
from tests.isph_testing import SMALL_CASE

ELLIPSE = "    shape: ellipse\n    aspect_ratio: 2\n"


def _outline(c, a, b, phi, n=12000):
    t = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
    x, y = a * np.cos(t), b * np.sin(t)
    return np.column_stack([c[0] + math.cos(phi) * x - math.sin(phi) * y,
                            c[1] + math.sin(phi) * x + math.cos(phi) * y])


def _inside(points, c, a, b, phi):
    rx, ry = points[:, 0] - c[0], points[:, 1] - c[1]
    u = math.cos(phi) * rx + math.sin(phi) * ry
    v = -math.sin(phi) * rx + math.cos(phi) * ry
    return (u / a) ** 2 + (v / b) ** 2 < 1.0


def test_support_is_the_outline_s_extent_along_the_direction():
    rng = np.random.default_rng(1)
    for _ in range(20):
        a = rng.uniform(0.2, 2.0)
        b = a / rng.uniform(1.0, 5.0)
        phi, theta = rng.uniform(0, 2 * math.pi, 2)
        n = np.array([math.cos(theta), math.sin(theta)])
        brute = float((_outline((0, 0), a, b, phi) @ n).max())
        assert support(a, b, phi, n[0], n[1]) == pytest.approx(brute, abs=1e-7)


def test_outline_distance_matches_brute_force_apart_and_is_negative_when_overlapping():
    rng = np.random.default_rng(2)
    apart = overlapping = 0
    for _ in range(60):
        shapes = []
        for _ in range(2):
            a = rng.uniform(0.3, 1.0)
            shapes.append((a, a / rng.uniform(1.0, 4.0), rng.uniform(0, math.pi)))
        ci = (0.0, 0.0)
        cj = tuple(rng.uniform(-2.0, 2.0, 2))
        (ai, bi, pi), (aj, bj, pj) = shapes
        gap = outline_distance(ci, ai, bi, pi, cj, aj, bj, pj)
        p, q = _outline(ci, ai, bi, pi), _outline(cj, aj, bj, pj)
        crossing = _inside(p, cj, aj, bj, pj).any() or _inside(q, ci, ai, bi, pi).any()
        if crossing:
            overlapping += 1
            assert gap < 0
        else:
            apart += 1
            brute = float(cKDTree(q).query(p)[0].min())
            assert gap == pytest.approx(brute, abs=2e-6)
    assert apart >= 10 and overlapping >= 10


def test_outline_distance_of_stacked_ellipses_and_discs_is_exact():
    # two equal ellipses stacked along their minor axes: the gap is the centre distance less 2b
    assert outline_distance((0, 0), 1.0, 0.5, 0.0, (0, 1.2), 1.0, 0.5, 0.0) == pytest.approx(0.2, abs=1e-12)
    assert outline_distance((0, 0), 1.0, 0.5, 0.0, (0, 0.8), 1.0, 0.5, 0.0) == pytest.approx(-0.2, abs=1e-12)
    # turned upright, side by side
    assert outline_distance((0, 0), 1.0, 0.5, math.pi / 2, (1.3, 0), 1.0, 0.5, math.pi / 2) == pytest.approx(
        0.3, abs=1e-12)
    assert outline_distance((0, 0), 0.5, 0.5, 0.0, (3, 4), 1.0, 1.0, 1.0) == 3.5


def _case(case_file, body: str, *, extra_body: str = "", domain: str = ""):
    text = SMALL_CASE.replace("  - name: disc\n    diameter: 1\n    center: [2, 6]\n", body + extra_body)
    if domain:
        text = text.replace("  height: 8\n", "  height: 8\n" + domain)
    return load_case(case_file(text))


def test_an_ellipse_lying_flat_may_come_closer_to_a_wall_than_its_major_semi_axis(case_file):
    # b = 0.25, Δx = 0.125: the centre may sit at y = 0.375; the circumscribed circle needed 0.625
    flat = _case(case_file, f"  - name: e\n{ELLIPSE}    center: [2, 0.4]\n")
    assert flat.bodies[0].center == (2.0, 0.4)
    with pytest.raises(ConfigError) as err:
        _case(case_file, f"  - name: e\n{ELLIPSE}    center: [2, 0.6]\n    angle: 90\n")
    message = str(err.value)
    for expected in ("case.yaml:", "bodies.0 (e)", "0.1 from the bottom wall (y = 0)", "Δx = 0.125",
                     "inside the domain [0, 4] × [0, 8]", "centre y from 0.625 to 7.375"):
        assert expected in message, message
    with pytest.raises(ConfigError, match="0.01 beyond the top wall"):
        _case(case_file, f"  - name: e\n{ELLIPSE}    center: [2, 7.76]\n")


def test_particles_are_counted_across_the_minor_axis(case_file):
    body = f"  - name: e\n{ELLIPSE}    center: [2, 4]\n"
    assert _case(case_file, body).numerics.resolution == 8  # 0.5 × 8 = 4 across
    with pytest.raises(ConfigError) as err:
        load_case(case_file(SMALL_CASE.replace("  - name: disc\n    diameter: 1\n    center: [2, 6]\n", body)
                            .replace("resolution: 8", "resolution: 6")))
    message = str(err.value)
    for expected in ("bodies.0 (e)", "3 particles across its minor axis", "aspect_ratio = 0.5 × numerics.resolution 6",
                     "at least 4 particles across it", "numerics.resolution ≥ 8"):
        assert expected in message, message


def test_ellipses_whose_circles_overlap_but_outlines_do_not_pass(case_file):
    config = _case(case_file, f"  - name: e1\n{ELLIPSE}    center: [2, 6]\n",
                   extra_body=f"  - name: e2\n{ELLIPSE}    center: [2, 6.75]\n")
    assert len(config.bodies) == 2
    with pytest.raises(ConfigError) as err:
        _case(case_file, f"  - name: e1\n{ELLIPSE}    center: [2, 6]\n",
              extra_body=f"  - name: e2\n{ELLIPSE}    center: [2, 6.55]\n")
    message = str(err.value)
    for expected in ("bodies.0 (e1) and bodies.1 (e2) are too close", "0.05 apart", "centre distance 0.55",
                     "smallest allowed distance between their outlines is one particle spacing, Δx = 0.125"):
        assert expected in message, message


def test_bodies_are_checked_across_a_periodic_boundary(case_file):
    disc = "  - name: {}\n    diameter: 1\n    center: [{}, 6]\n"
    with pytest.raises(ConfigError, match=r"overlap: their outlines cross by 0\.3 \(centre distance 0\.7\)"):
        _case(case_file, disc.format("d1", 0.3), extra_body=disc.format("d2", 3.6), domain="  periodic_x: true\n")
    with pytest.raises(ConfigError, match="its own periodic image"):
        _case(case_file, "  - name: d\n    diameter: 3.95\n    center: [2, 4]\n", domain="  periodic_x: true\n")
