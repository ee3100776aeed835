"""Neighbour lists equal a brute-force search, with and without periodicity."""

import numpy as np
import pytest

from isphcli.sph.neighbors import Box, NeighborList


def brute_force(x, y, reach, lx, ly, px, py):
    out = []
    for i in range(x.size):
        dx = x[i] - x
        dy = y[i] - y
        if px:
            dx -= lx * np.round(dx / lx)
        if py:
            dy -= ly * np.round(dy / ly)
        r2 = dx * dx + dy * dy
        nb = np.nonzero(r2 < reach * reach)[0]
        out.append(set(nb[nb != i].tolist()))
    return out


@pytest.mark.parametrize("px,py", [(False, False), (True, False), (True, True)])
@pytest.mark.parametrize("lx", [1.0, 0.37])
def test_matches_brute_force(px, py, lx):
    rng = np.random.default_rng(3)
    ly = 0.8
    n = 700
    x = rng.uniform(0, lx, n)
    y = rng.uniform(0, ly, n)
    reach = 0.12 if lx > 0.5 else 0.15
    box = Box(0.0 if px else x.min(), 0.0 if py else y.min(), lx if px else np.ptp(x), ly if py else np.ptp(y), px, py)
    nl = NeighborList(n, box, reach, 0.0)
    nl.build(x, y)
    ref = brute_force(x, y, reach, lx, ly, px, py)
    for i in range(n):
        got = nl.index[nl.start[i]:nl.start[i + 1]].tolist()
        assert len(got) == len(set(got)), "duplicate neighbour"
        assert set(got) == ref[i]


def test_skin_triggers_rebuild_only_after_half_skin():
    """Relative motion: half the particles still, half moving by δ; the spread about the box centre is δ/2."""
    rng = np.random.default_rng(1)
    x = rng.uniform(0, 1, 200)
    y = rng.uniform(0, 1, 200)
    nl = NeighborList(200, Box(0, 0, 1, 1, True, True), 0.1, 0.02)
    assert nl.update(x, y)
    moving = np.arange(200) % 2 == 0
    assert not nl.update(np.where(moving, (x + 0.019) % 1.0, x), y)
    assert nl.update(np.where(moving, (x + 0.021) % 1.0, x), y)


def _missing_support_pairs(nl, x, y, support, lx, ly, px, py):
    """Pairs with r < support at x, y that the list does not hold."""
    ref = brute_force(x, y, support, lx, ly, px, py)
    missing = 0
    for i in range(x.size):
        missing += len(ref[i] - set(nl.index[nl.start[i]:nl.start[i + 1]].tolist()))
    return missing


@pytest.mark.parametrize("px,py", [(False, False), (True, False), (True, True)])
def test_a_rigid_translation_needs_no_rebuild(px, py):
    """Everything moved by several skins (walls included, across a periodic seam): no rebuild, and the list still
    holds every pair within the support."""
    rng = np.random.default_rng(5)
    n, lx, ly, support, skin = 600, 1.0, 0.8, 0.1, 0.02
    x = rng.uniform(0, lx, n)
    y = rng.uniform(0, ly, n)
    box = Box(0.0, 0.0, lx, ly, px, py)
    nl = NeighborList(n, box, support, skin)
    nl.build(x, y)
    shift_x, shift_y = 3.7 * skin, -2.3 * skin
    x2 = x + shift_x
    y2 = y + shift_y
    if px:
        x2 %= lx
    if py:
        y2 %= ly
    assert not nl.needs_rebuild(x2, y2)
    assert _missing_support_pairs(nl, x2, y2, support, lx, ly, px, py) == 0
    # the old test (c = 0) would have rebuilt here
    assert (shift_x ** 2 + shift_y ** 2) >= (0.5 * skin) ** 2


@pytest.mark.parametrize("seed", range(6))
def test_random_displacements_just_below_and_above_the_criterion(seed):
    """A random displacement field plus a common drift, scaled so that 2·max_k |d_k − c| is just below the skin:
    no rebuild, and no pair within the support is missing; scaled just above it: a rebuild. The particles are
    dense enough that some pair crosses from the skin into the support when nothing prevents it (checked on a
    field twice as large)."""
    rng = np.random.default_rng(seed)
    n, lx, ly, support, skin = 900, 1.0, 1.0, 0.08, 0.04
    px, py = bool(seed % 2), seed >= 3
    x = rng.uniform(0, lx, n)
    y = rng.uniform(0, ly, n)
    nl = NeighborList(n, Box(0.0, 0.0, lx, ly, px, py), support, skin)
    nl.build(x, y)
    angle = rng.uniform(0, 2 * np.pi, n)
    length = rng.uniform(0, 1, n) ** 0.3
    ex, ey = length * np.cos(angle), length * np.sin(angle)
    # the spread is measured about the centre of the displacements' bounding box
    cx = 0.5 * (ex.min() + ex.max())
    cy = 0.5 * (ey.min() + ey.max())
    spread = np.sqrt(((ex - cx) ** 2 + (ey - cy) ** 2).max())
    drift = rng.uniform(-3, 3, 2) * skin

    def moved(scale):
        a = scale * 0.5 * skin / spread
        x2, y2 = x + drift[0] + a * ex, y + drift[1] + a * ey
        return (x2 % lx if px else x2), (y2 % ly if py else y2)

    below = moved(1 - 1e-9)
    assert not nl.needs_rebuild(*below)
    assert _missing_support_pairs(nl, *below, support, lx, ly, px, py) == 0
    assert nl.needs_rebuild(*moved(1 + 1e-9))
    assert _missing_support_pairs(nl, *moved(2.0), support, lx, ly, px, py) > 0


def test_needs_rebuild_allocates_no_particle_array():
    """The criterion is two reductions in compiled code: no array over the particles on the Python side (what
    tracemalloc sees; numba's own allocations are not traced), one of which would be 8 n = 24 kB here."""
    import tracemalloc

    n = 3000
    rng = np.random.default_rng(2)
    x = rng.uniform(0, 1, n)
    y = rng.uniform(0, 1, n)
    nl = NeighborList(n, Box(0, 0, 1, 1, True, False), 0.05, 0.01)
    nl.build(x, y)
    x2 = (x + 0.001) % 1.0
    nl.needs_rebuild(x2, y)
    tracemalloc.start()
    try:
        for _ in range(5):
            nl.needs_rebuild(x2, y)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 4096
