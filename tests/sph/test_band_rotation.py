"""The band's angular velocity of the body-relative viscous form (isphcli/sph/rigid.py::band_angular_velocity): a
body particle takes its own body's Ω, any other particle its nearest body's, measured to the outline."""

import numpy as np

from isphcli.sph import rigid
from isphcli.sph.neighbors import Box


def _band(x, y, body_of, centres, semi_major, semi_minor, phi, omega, periodic=False):
    box = Box(0.0, 0.0, 10.0, 4.0, periodic, False).as_tuple()
    cx, cy = np.array(centres, float).T
    out = np.full(x.size, np.nan)
    rigid.band_angular_velocity(x, y, box, np.asarray(body_of, np.int64), cx, cy, np.array(semi_major, float),
                                np.array(semi_minor, float), np.array(phi, float), np.array(omega, float), out)
    return out


def test_each_particle_takes_the_nearest_outline_and_a_body_particle_its_own():
    # a disc of radius 0.5 at (3, 2) turning at 1 and an ellipse 1.5 × 0.25 lying flat at (6, 2) turning at −2
    centres, a, b, phi, omega = [(3.0, 2.0), (6.0, 2.0)], [0.5, 1.5], [0.5, 0.25], [0.0, 0.0], [1.0, -2.0]
    x = np.array([3.0, 3.8, 4.6, 6.0, 3.0, 5.9, 4.45])
    y = np.array([2.0, 2.0, 2.0, 2.4, 2.8, 2.0, 2.0])
    # (4.6, 2) is 1.1 from the disc's outline and 0.1 from the ellipse's tip at 4.5; (6, 2.4) is 0.15 above the
    # ellipse; (4.45, 2) is a disc particle by membership, though nearer the ellipse's outline
    body_of = [0, -1, -1, -1, -1, 1, 0]
    band = _band(x, y, body_of, centres, a, b, phi, omega)
    assert list(band) == [1.0, 1.0, -2.0, -2.0, 1.0, -2.0, 1.0]


def test_the_outline_turns_with_the_body_and_the_distance_wraps_a_periodic_axis():
    # the same ellipse turned upright: (6, 2.4) is now inside it, (4.6, 2) 1.15 from its side, 1.1 from the disc
    centres, a, b, omega = [(3.0, 2.0), (6.0, 2.0)], [0.5, 1.5], [0.5, 0.25], [1.0, -2.0]
    x = np.array([4.6, 6.0])
    y = np.array([2.0, 2.4])
    band = _band(x, y, [-1, -1], centres, a, b, [0.0, np.pi / 2], omega)
    assert list(band) == [1.0, -2.0]
    # periodic along x over 10: a particle at x = 9.9 is 0.6 from the outline of the disc at 1, across the boundary
    band = _band(np.array([9.9]), np.array([2.0]), [-1], [(1.0, 2.0), (7.0, 2.0)], [0.5, 0.5], [0.5, 0.5],
                 [0.0, 0.0], [3.0, 4.0], periodic=True)
    assert list(band) == [3.0]


def test_without_bodies_the_band_does_not_turn():
    band = _band(np.array([1.0, 2.0]), np.array([1.0, 1.0]), [-1, -1], np.zeros((0, 2)), [], [], [], [])
    assert list(band) == [0.0, 0.0]
