"""The 3-D set-up of the ten Cate box (``cases/space3d.py``) at d/Δx = 6: counts, spacing, the walls around the
fluid, the sphere's place and volume, the volumes' sum, and the neighbour list with full supports next to the
sphere. The measured figures (benchmarks/tencate_setup.py, docs/space3d.md, The ten Cate set-up) are stated at
each assertion."""

from __future__ import annotations

import math

import numpy as np
import pytest

from isphcli.cases.space3d import TEN_CATE_BOX, TEN_CATE_CENTRE_HEIGHT, Setup3, periodic_cube, sphere_in_box
from isphcli.particles import FLUID, SOLID, WALL
from isphcli.sph.space3d.kernels import QUINTIC_SUPPORT
from isphcli.sph.space3d.neighbors import NeighborList3
from isphcli.sph.space3d.operators import eta_squared
from isphcli.sph.space3d.pairs import PairCache3, correction_tensor
from isphcli.studies.comparisons import ten_cate

RESOLUTION = 6


@pytest.fixture(scope="module")
def setup() -> Setup3:
    return sphere_in_box(RESOLUTION)


@pytest.fixture(scope="module")
def supports(setup):
    """The neighbour list, the pair cache and the correction tensor (Eq. 17) with the set-up's volumes."""
    s = setup
    nl = NeighborList3(s.n, s.box, QUINTIC_SUPPORT * s.h, 0.0)
    cache = PairCache3(s.n)
    nl.build(s.x, s.y, s.z, cache.count)
    box = s.box.as_tuple()
    psi, chat = np.zeros(s.n), np.zeros(s.n)
    cache.fill(s.x, s.y, s.z, box, nl.start, nl.index, s.h, np.zeros(s.n), psi, chat, counted=True)
    a_inv, a_trace, singular = np.zeros((s.n, 6)), np.zeros(s.n), np.zeros(s.n, np.bool_)
    correction_tensor(s.x, s.y, s.z, box, *cache.rows, cache.dwr, eta_squared(s.h), s.volume, False, a_inv, a_trace,
                      singular)
    return nl, cache, a_trace, singular


def test_the_constants_are_ten_cate_s():
    d = ten_cate.SPHERE_DIAMETER
    assert TEN_CATE_BOX == pytest.approx(tuple(b / d for b in ten_cate.BOX), rel=1e-15)
    assert TEN_CATE_CENTRE_HEIGHT == pytest.approx(ten_cate.RELEASE_CENTRE_HEIGHT / d, rel=1e-15)


def test_the_counts_add_up(setup):
    s = setup
    c = s.counts_by_phase()
    assert s.counts == (40, 40, 64)  # 100/15 and 160/15 d at d/Δx = 6, exactly
    assert s.layers == 3
    assert c["fluid"] + c["wall"] + c["solid"] == s.n
    walled = tuple(n + 2 * s.layers for n in s.counts)
    assert c["wall"] == math.prod(walled) - math.prod(s.counts) == 45_720
    assert c["solid"] == s.body_start[-1] == s.body_particles.shape[0] == 113
    assert c["fluid"] == 102_264  # 136 sites of the 40 × 40 × 64 lattice lie inside the sphere
    assert np.array_equal(s.body_particles, np.flatnonzero(s.phase == SOLID))
    assert np.array_equal(s.body == 0, s.phase == SOLID) and np.all(s.body[s.phase != SOLID] == -1)
    assert np.array_equal(s.wall_axis >= 0, s.phase == WALL)
    for a in (s.x, s.y, s.z, s.volume, s.offset_x, s.wall_plane):
        assert a.dtype == np.float64 and a.flags.c_contiguous and a.shape == (s.n,)


def test_no_two_particles_are_close(setup, supports):
    """Measured: the least distance is 0.7046 Δx, between a fluid and a sphere particle (fluid–fluid and
    fluid–wall Δx, sphere–sphere 0.878 Δx, the fill's innermost shells)."""
    s = setup
    nl = supports[0]
    i = np.repeat(np.arange(s.n), np.diff(nl.start))
    j = nl.index[:nl.pairs]
    r = np.sqrt((s.x[i] - s.x[j]) ** 2 + (s.y[i] - s.y[j]) ** 2 + (s.z[i] - s.z[j]) ** 2) / s.dx
    assert r.min() > 0.6
    lattice = (s.phase[i] != SOLID) & (s.phase[j] != SOLID)
    assert r[lattice].min() == pytest.approx(1.0, rel=1e-12)
    assert r[(s.phase[i] == SOLID) & (s.phase[j] == SOLID)].min() > 0.85


def test_the_walls_lie_outside_the_fluid_box_and_the_fluid_inside(setup):
    s = setup
    r = np.c_[s.x, s.y, s.z]
    top = np.asarray(s.fluid_box)
    inside = np.all((r > 0.0) & (r < top), axis=1)
    assert np.all(inside[s.phase == FLUID]) and np.all(inside[s.phase == SOLID])
    assert not np.any(inside[s.phase == WALL])
    # each wall particle lies behind its own plane, at most `layers` sites deep; the box holds them all
    wall = s.phase == WALL
    coord = r[wall, s.wall_axis[wall]]
    plane = s.wall_plane[wall]
    depth = np.where(plane == 0.0, -coord, coord - plane) / s.dx
    assert depth.min() == pytest.approx(0.5) and depth.max() == pytest.approx(s.layers - 0.5)
    lo = np.array([s.box.lo_x, s.box.lo_y, s.box.lo_z])
    length = np.array([s.box.len_x, s.box.len_y, s.box.len_z])
    assert np.all(r >= lo) and np.all(r <= lo + length)
    assert np.allclose(lo, -(s.layers + 1) * s.dx) and np.allclose(length, top + 2 * (s.layers + 1) * s.dx)


def test_the_sphere_sits_where_ten_cate_releases_it(setup):
    """Centre in the middle across and 8.5 d above the bottom; the fill's centroid is 8.0e-4 d from it (measured)."""
    s = setup
    assert s.ref[0] == pytest.approx([TEN_CATE_BOX[0] / 2, TEN_CATE_BOX[1] / 2, 8.5], abs=1e-14)
    solid = s.phase == SOLID
    centroid = np.array([np.average(a[solid], weights=s.volume[solid]) for a in (s.x, s.y, s.z)])
    assert np.abs(centroid - s.ref[0]).max() < 1e-3
    offsets = np.c_[s.offset_x, s.offset_y, s.offset_z]
    assert np.allclose(np.c_[s.x, s.y, s.z][solid], s.ref[0] + offsets[solid], atol=1e-14)
    assert np.all(offsets[~solid] == 0.0)
    assert np.all(np.linalg.norm(offsets[solid], axis=1) < 0.5 * s.diameter)


def test_the_sphere_s_volume_is_exact(setup):
    volume = float(setup.volume[setup.phase == SOLID].sum())
    assert volume == pytest.approx(math.pi / 6.0, rel=1e-14)  # measured 2.2e-16


def test_the_fluid_and_the_sphere_fill_the_box(setup):
    """Fluid volume (one Δx³ per site) + πd³/6 − the box's = −0.2025 V₀ measured (136 sites cut, 1.2025 V₀/Δx³):
    the lattice's discreteness at the sphere's surface, under a quarter of the surface's layer πd²Δx."""
    s = setup
    v0 = math.pi / 6.0
    excess = s.volume[s.phase == FLUID].sum() + s.volume[s.phase == SOLID].sum() - math.prod(s.fluid_box)
    assert excess / v0 == pytest.approx(-0.2025, abs=1e-3)
    assert abs(excess) < 0.25 * math.pi * s.diameter ** 2 * s.dx


def test_the_supports_next_to_the_sphere_are_full(setup, supports):
    """The whole set-up's neighbour list builds; at the 776 fluid particles within 3h of the sphere no a_i is
    singular, each has at least 91 support neighbours (an interior lattice particle 92 to 119: the 30 lattice
    pairs at r = 3h fall either side of the cut by round-off, where W = 0) and tr a_i, 3 on a full support, is
    2.79–3.00 (measured)."""
    s = setup
    nl, cache, a_trace, singular = supports
    assert nl.pairs > 0 and cache.pairs > 0
    assert not singular.any()
    c = s.ref[0]
    dist = np.sqrt((s.x - c[0]) ** 2 + (s.y - c[1]) ** 2 + (s.z - c[2]) ** 2)
    near = (s.phase == FLUID) & (dist < 0.5 * s.diameter + QUINTIC_SUPPORT * s.h)
    assert near.sum() == 776
    assert cache.count[near].min() >= 91
    assert a_trace[near].min() > 2.7 and a_trace[near].max() < 3.1


@pytest.mark.parametrize("jitter", [0.0, 0.1])
def test_the_periodic_cube_is_fluid_with_every_support_full(jitter):
    """8³ fluid particles in the periodic unit cube, none moved by more than the jitter, and every particle's
    support (r < 3h, h = Δx) holds what it holds inside an unbounded lattice: on the lattice the sites with
    0 < |m| < 3 (92), jittered the brute-force count by the minimum image."""
    n = 8
    s = periodic_cube(n, jitter=jitter, seed=3)
    assert s.n == n ** 3 and np.all(s.phase == FLUID) and np.all(s.body == -1) and np.all(s.wall_axis == -1)
    assert s.box.periodic_x and s.box.periodic_y and s.box.periodic_z and s.walls == () and s.ref.shape == (0, 3)
    dx = 1.0 / n
    assert s.dx == dx and s.h == dx and np.allclose(s.volume, dx ** 3)
    lattice = periodic_cube(n)
    moved = np.array([(a - b + 0.5) % 1.0 - 0.5 for a, b in ((s.x, lattice.x), (s.y, lattice.y), (s.z, lattice.z))])
    assert np.abs(moved).max() <= jitter * dx + 1e-15
    nl = NeighborList3(s.n, s.box, QUINTIC_SUPPORT * s.h, 0.0)
    count = np.zeros(s.n, np.int32)
    nl.build(s.x, s.y, s.z, count)
    r = np.array([[(a[i] - a + 0.5) % 1.0 - 0.5 for i in range(s.n)] for a in (s.x, s.y, s.z)])
    distance = np.sqrt(np.sum(r ** 2, axis=0))
    expected = np.sum((distance > 0.0) & (distance < QUINTIC_SUPPORT * s.h), axis=1)
    assert np.array_equal(count, expected)
    if not jitter:
        m = np.arange(-3, 4)
        offsets = np.sqrt(np.add.outer(np.add.outer(m ** 2, m ** 2), m ** 2))
        assert np.all(count == np.sum((offsets > 0) & (offsets < 3))) and count[0] == 92


def test_the_periodic_cube_refuses_a_jitter_that_could_swap_sites():
    with pytest.raises(ValueError, match="jitter in"):
        periodic_cube(8, jitter=0.5)
