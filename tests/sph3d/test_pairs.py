"""The 3-D pair cache (isphcli/sph/space3d/pairs.py) holds the list's pairs inside the support in the list's
order with W'(r)/r, the number density of the same pass, and a correction tensor that is the identity on a
lattice and flagged where it is singular."""

import numpy as np
import pytest

from isphcli.sph.space3d.kernels import lattice_number_density, quintic_dwdr, quintic_w
from isphcli.sph.space3d.neighbors import Box3
from isphcli.sph.space3d.pairs import ParticleOperators3


@pytest.mark.parametrize("periodic", [False, True])
def test_the_cache_packs_the_support_pairs_with_the_number_density(make_lattice, make_operators, periodic):
    n = 10
    dx = 1.0 / n
    h = 1.2 * dx
    x, y, z = make_lattice(n, dx, jitter=0.25, periodic=periodic)
    ops = make_operators(x, y, z, h, 1.0, periodic=periodic, skin=0.4)
    nl, C = ops.neighbours, ops.pairs
    pos = np.stack([x, y, z], axis=1)
    for i in range(ops.n):
        listed = nl.index[nl.start[i]:nl.start[i + 1]]
        d = pos[i] - pos[listed]
        if periodic:
            d -= np.round(d)
        r = np.sqrt((d * d).sum(axis=1))
        keep = (r > 0) & (r < 3 * h)
        assert C.neighbour[C.indptr[i]] == i and C.dwr[C.indptr[i]] == 0.0
        row = slice(C.first[i], C.first[i] + C.count[i])
        assert list(C.neighbour[row]) == list(listed[keep])  # the list's order kept
        assert np.allclose(C.dwr[row], [quintic_dwdr(v, h) / v for v in r[keep]], rtol=1e-13)
        assert ops.psi[i] == pytest.approx(quintic_w(0.0, h) + sum(quintic_w(v, h) for v in r), rel=1e-13)
    assert C.nnz == ops.n + C.pairs


def test_on_a_periodic_lattice_psi_is_the_lattice_value_and_a_is_the_identity(make_lattice, make_operators):
    n = 9
    dx = 1.0 / n
    h = 1.33 * dx
    ops = make_operators(*make_lattice(n, dx, periodic=True), h, 1.0, periodic=True)
    assert np.allclose(ops.psi, lattice_number_density(dx, h), rtol=1e-13)
    # a⁻¹ of the lattice's a = (tr a / 3) I, tr a = 3 to the lattice quadrature
    diag = ops.a_inv[:, [0, 3, 5]]
    assert np.allclose(ops.a_inv[:, [1, 2, 4]], 0.0, atol=1e-13)
    assert np.allclose(diag, diag[:, :1], rtol=1e-12)
    assert np.allclose(ops.a_trace * diag[:, 0], 3.0, rtol=1e-12)
    assert abs(ops.a_trace[0] - 3.0) < 1e-3
    assert not ops.singular.any()


def test_a_singular_tensor_falls_back_to_the_uncorrected_operator():
    # particles on one line: a_i has rank one; a lone particle has no pairs at all
    x = np.array([0.0, 0.1, 0.2, 0.3, 5.0])
    zero = np.zeros(5)
    ops = ParticleOperators3.at(x, zero, zero, Box3(-1, -1, -1, 7, 2, 2, False, False, False), 0.1)
    assert ops.singular.all()
    assert np.array_equal(ops.a_inv, np.tile([1.0, 0, 0, 1, 0, 1], (5, 1)))
    assert ops.a_trace[4] == 3.0  # no pairs: the normalisation of an empty row
