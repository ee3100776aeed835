"""The step's cached operators agree with the direct ones of ``operators`` (isphcli/sph/pair_cache.py)."""

import numpy as np
import pytest
import scipy.sparse as sp

from isphcli.sph import operators as op
from tests.sph import direct_operators as oracle
from isphcli.sph import pair_cache as pc


def _close(a, b):
    scale = max(np.abs(b).max(), 1e-300)
    return np.abs(a - b).max() <= 1e-12 * scale


@pytest.mark.parametrize("form", [op.VISCOUS_LAPLACIAN, op.VISCOUS_STRESS, op.VISCOUS_BODY_RELATIVE])
@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("by_moment", [False, True])
def test_cached_operators_match_the_direct_forms(make_lattice, make_neighbours, periodic, by_moment, form):
    n = 24
    dx = 1.0 / n
    h = 1.2 * dx
    x, y = make_lattice(n, dx, jitter=0.25, periodic=periodic, seed=4)
    box, nl = make_neighbours(x, y, h, 1.0, periodic=periodic, skin=0.4)  # a skin, so there is something to drop
    N = x.size
    rng = np.random.default_rng(2)
    colour = (rng.uniform(size=N) < 0.3).astype(float)
    mu = rng.uniform(1.0, 50.0, N)
    u, v, f = rng.normal(size=N), rng.normal(size=N), rng.normal(size=N)
    omega = rng.normal(size=N)
    body_of = np.where(colour > 0, rng.integers(0, 2, N), -1).astype(np.int64)  # two bodies' particles, mixed
    wall_axis = np.where(rng.uniform(size=N) < 0.1, 1, -1).astype(np.int64)
    wall_plane = np.zeros(N)

    psi, chat = np.empty(N), np.empty(N)
    op.number_density_and_colour(x, y, box, nl.start, nl.index, h, colour, psi, chat)
    cache = pc.PairCache(N)
    psi_c, chat_c = np.empty(N), np.empty(N)
    cache.fill(x, y, box, nl.start, nl.index, h, colour, psi_c, chat_c)
    assert _close(psi_c, psi) and _close(chat_c, chat)
    assert 0 < cache.pairs < nl.pairs  # the skin's pairs are gone
    # packed rows, each a diagonal slot and then its pairs; the capacity is the entries and an eighth
    assert cache.nnz == cache.pairs + N and cache.nnz <= cache.capacity <= cache.nnz + cache.nnz // 8 + 16
    assert np.array_equal(cache.first, cache.indptr[:-1] + 1)
    assert np.array_equal(cache.neighbour[cache.indptr[:-1]], np.arange(N))
    for i in (0, N // 2, N - 1):
        listed = nl.index[nl.start[i]:nl.start[i + 1]]
        cached = cache.neighbour[cache.first[i]:cache.first[i] + cache.count[i]]
        assert set(cached) <= set(listed) and i not in set(cached)
        if not periodic:
            r = np.hypot(x[listed] - x[i], y[listed] - y[i])
            assert list(cached) == list(listed[(r > 0) & (r < 3 * h)])  # the list's order kept
    vol = 1.0 / psi
    eta2 = pc.eta_squared(h)

    def direct(fn, *args):
        return fn(x, y, box, nl.start, nl.index, h, *args)

    a_inv, tr, sing = np.empty((N, 3)), np.empty(N), np.zeros(N, np.bool_)
    direct(op.correction_tensor, vol, by_moment, a_inv, tr, sing)
    a_inv_c, tr_c, sing_c = np.empty((N, 3)), np.empty(N), np.zeros(N, np.bool_)
    C = (cache.first, cache.count, cache.neighbour)
    pc.correction_tensor(x, y, box, *C, cache.dwr, eta2, vol, by_moment, a_inv_c, tr_c, sing_c)
    assert _close(a_inv_c, a_inv) and _close(tr_c, tr) and np.array_equal(sing_c, sing)

    vx, vy = np.empty(N), np.empty(N)
    direct(oracle.viscous_force, vol, tr, mu, 1.0, form, omega, body_of, u, v, wall_axis, wall_plane, 8.0, vx, vy)
    vx_c, vy_c = np.empty(N), np.empty(N)
    pc.viscous_force(x, y, box, *C, cache.dwr, eta2, vol, tr, mu, 1.0, form, omega, body_of, u, v, wall_axis,
                     wall_plane, 8.0, vx_c, vy_c)
    assert _close(vx_c, vx) and _close(vy_c, vy)
    pc.correction_tensor_and_viscous_force(x, y, box, *C, cache.dwr, eta2, vol, by_moment, a_inv_c, tr_c,
                                           sing_c, mu, 1.0, form, omega, body_of, u, v, wall_axis, wall_plane, 8.0,
                                           vx_c, vy_c)
    assert _close(vx_c, vx) and _close(vy_c, vy) and _close(a_inv_c, a_inv)

    gx, gy, gx_c, gy_c = (np.empty(N) for _ in range(4))
    direct(op.gradient, vol, a_inv, f, gx, gy)
    pc.gradient(x, y, box, *C, cache.dwr, vol, a_inv, f, gx_c, gy_c)
    assert _close(gx_c, gx) and _close(gy_c, gy)

    div, div_c = np.empty(N), np.empty(N)
    direct(op.divergence, vol, a_inv, u, v, div)
    pc.divergence(x, y, box, *C, cache.dwr, vol, a_inv, u, v, div_c)
    assert _close(div_c, div)

    nnz = nl.pairs + N
    data, indices, indptr = np.empty(nnz), np.empty(nnz, np.int32), np.empty(N + 1, np.int32)
    direct(oracle.assemble_laplacian_matrix, vol, mu, data, indices, indptr)
    G = sp.csr_matrix((data, indices, indptr), shape=(N, N))
    data_c = np.empty(cache.nnz)
    pc.assemble_laplacian_matrix(x, y, box, cache.first, cache.count, cache.neighbour, cache.dwr, eta2, vol, mu, data_c)
    indptr_c, indices_c = cache.indptr, cache.neighbour[:cache.nnz]
    G_c = sp.csr_matrix((data_c, indices_c, indptr_c), shape=(N, N))
    assert abs(G_c - G).max() <= 1e-12 * abs(G).max()
    assert np.all(data_c[indptr_c[:-1]] == G_c.diagonal())  # the diagonal stays first in each row


def _jittered_lattice(make_lattice, make_neighbours, periodic, seed):
    """A 20 × 20 jittered lattice of the unit square with h = 1.2 Δx and a skin: x, y, box, list, h, N."""
    n = 20
    dx = 1.0 / n
    h = 1.2 * dx
    x, y = make_lattice(n, dx, jitter=0.3, periodic=periodic, seed=seed)
    box, nl = make_neighbours(x, y, h, 1.0, periodic=periodic, skin=0.4)
    return x, y, box, nl, h, x.size


def test_kernel_gradients_are_recomputed_bitwise_after_release(make_lattice, make_neighbours):
    x, y, box, nl, h, N = _jittered_lattice(make_lattice, make_neighbours, periodic=True, seed=7)
    cache = pc.PairCache(N)
    cache.fill(x, y, box, nl.start, nl.index, h, np.zeros(N), np.empty(N), np.empty(N))
    kept = cache.dwr.copy()
    cache.release_kernel_gradients()
    assert cache.dwr.size == 0
    cache.restore_kernel_gradients(x, y, box, h)
    assert cache.dwr.shape == kept.shape
    used = np.concatenate([np.arange(f, f + c) for f, c in zip(cache.first, cache.count)])
    assert np.array_equal(cache.dwr[used], kept[used]) and np.all(cache.dwr[cache.indptr[:-1]] == 0.0)


def test_support_counts_from_the_neighbour_build_and_wrong_counts_are_recovered(make_lattice, make_neighbours):
    """The neighbour list's build counts the support's pairs as the cache's own counting pass does, and a fill
    told that wrong counts are right finds out, writes no row past its end and refills (same cache as a plain
    fill)."""
    x, y, box, nl, h, N = _jittered_lattice(make_lattice, make_neighbours, periodic=False, seed=5)
    counted = np.zeros(N, np.int32)
    nl.build(x, y, support_count=counted)
    own = np.zeros(N, np.int32)
    pc.support_counts(x, y, box, nl.start, nl.index, h, own)
    assert np.array_equal(counted, own) and own.sum() > 0
    colour = np.zeros(N)
    plain = pc.PairCache(N)
    plain.fill(x, y, box, nl.start, nl.index, h, colour, np.empty(N), np.empty(N))
    for wrong in (own + 1, np.maximum(own - 1, 0)):
        cache = pc.PairCache(N)
        cache.count[:] = wrong
        cache.fill(x, y, box, nl.start, nl.index, h, colour, np.empty(N), np.empty(N), counted=True)
        assert np.array_equal(cache.count, plain.count) and np.array_equal(cache.indptr, plain.indptr)
        assert np.array_equal(cache.neighbour[:cache.nnz], plain.neighbour[:plain.nnz])
        assert np.array_equal(cache.dwr[:cache.nnz], plain.dwr[:plain.nnz])
