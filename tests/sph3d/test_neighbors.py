"""The 3-D neighbour list (isphcli/sph/space3d/neighbors.py) equals a brute-force search, walled and periodic,
periodic axes with one or two cells included, and keeps its arrays and order from build to build."""

import numpy as np
import pytest

from isphcli.sph.space3d.neighbors import Box3, NeighborList3


def brute_force(pos, reach, lengths, periodic):
    out = []
    for i in range(pos.shape[0]):
        d = pos[i] - pos
        for a in range(3):
            if periodic[a]:
                d[:, a] -= lengths[a] * np.round(d[:, a] / lengths[a])
        nb = np.nonzero((d * d).sum(axis=1) < reach * reach)[0]
        out.append(set(nb[nb != i].tolist()))
    return out


# (periodic per axis, lengths): walled; one periodic axis; all periodic, y with two cells and z with one
CASES = [((False, False, False), (1.0, 0.8, 0.6)),
         ((True, False, False), (1.0, 0.8, 0.6)),
         ((True, True, True), (1.0, 0.33, 0.2))]


@pytest.mark.parametrize("periodic,lengths", CASES)
def test_matches_brute_force(periodic, lengths):
    rng = np.random.default_rng(3)
    n = 1500
    pos = rng.uniform(0, 1, (n, 3)) * np.array(lengths)
    x, y, z = (np.ascontiguousarray(pos[:, a]) for a in range(3))
    reach = 0.15
    lo = [0.0 if periodic[a] else pos[:, a].min() for a in range(3)]
    ln = [lengths[a] if periodic[a] else np.ptp(pos[:, a]) for a in range(3)]
    nl = NeighborList3(n, Box3(*lo, *ln, *periodic), reach, 0.0)
    if periodic[2]:
        assert nl.ncell[1] == 2 and nl.ncell[2] == 1
    nl.build(x, y, z)
    ref = brute_force(pos, reach, lengths, periodic)
    assert nl.pairs == sum(len(r) for r in ref)
    for i in range(n):
        got = nl.index[nl.start[i]:nl.start[i + 1]].tolist()
        assert len(got) == len(set(got)), "duplicate neighbour"
        assert set(got) == ref[i]


def test_support_counts_and_a_rebuild_keep_arrays_and_order():
    rng = np.random.default_rng(5)
    n = 800
    x, y, z = (rng.uniform(0, 1, n) for _ in range(3))
    nl = NeighborList3(n, Box3(0, 0, 0, 1, 1, 1, True, True, True), 0.12, 0.03)
    count = np.zeros(n, np.int32)
    nl.build(x, y, z, count)
    index, start = nl.index, nl.start[:].copy()
    rows = [nl.index[nl.start[i]:nl.start[i + 1]].copy() for i in range(n)]
    ref = brute_force(np.stack([x, y, z], axis=1), 0.12, (1, 1, 1), (True, True, True))
    assert count.tolist() == [len(r) for r in ref]
    nl.build(x, y, z)
    assert nl.index is index  # no regrowth at the same count
    assert np.array_equal(nl.start, start)
    assert all(np.array_equal(nl.index[nl.start[i]:nl.start[i + 1]], rows[i]) for i in range(n))


def test_skin_triggers_rebuild_only_after_half_skin():
    rng = np.random.default_rng(1)
    x, y, z = (rng.uniform(0, 1, 300) for _ in range(3))
    nl = NeighborList3(300, Box3(0, 0, 0, 1, 1, 1, True, True, True), 0.1, 0.02)
    assert nl.update(x, y, z)
    assert not nl.update(x, y, (z + 0.009) % 1.0)
    assert nl.update(x, y, (z + 0.011) % 1.0)  # wrapped: those carried across the face moved 0.011 by the image
