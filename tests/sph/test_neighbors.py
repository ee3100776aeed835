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
    rng = np.random.default_rng(1)
    x = rng.uniform(0, 1, 200)
    y = rng.uniform(0, 1, 200)
    nl = NeighborList(200, Box(0, 0, 1, 1, True, True), 0.1, 0.02)
    assert nl.update(x, y)
    x2 = (x + 0.009) % 1.0
    assert not nl.update(x2, y)
    x3 = (x + 0.011) % 1.0
    assert nl.update(x3, y)
