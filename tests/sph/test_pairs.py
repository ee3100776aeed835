"""The view of the pairs (isphcli/sph/pairs.py::PairCache) and the properties of the operators over it that hold
on any configuration: walls and bodies included, rigid motions feel no viscous force, the pair sums conserve
momentum, the fused and the paired passes are bitwise the separate ones."""

import numpy as np
import pytest

from isphcli.sph import operators as op
from isphcli.sph import pairs as pv


def _configuration(make_lattice, make_operators, periodic, by_moment, seed=4):
    """A 24 × 24 jittered lattice with a skin, a wall row along y = 0 where not periodic, and two bodies' particles
    mixed in: the operators, random fields, the bodies and the walls."""
    n = 24
    dx = 1.0 / n
    h = 1.2 * dx
    x, y = make_lattice(n, dx, jitter=0.25, periodic=periodic, seed=seed)
    N = x.size
    rng = np.random.default_rng(2)
    colour = (rng.uniform(size=N) < 0.3).astype(float)
    ops = make_operators(x, y, h, 1.0, periodic=periodic, skin=0.4, colour=colour, by_moment=by_moment)
    body_of = np.where(colour > 0, rng.integers(0, 2, N), -1).astype(np.int64)
    wall_axis = np.full(N, -1, np.int64)
    if not periodic:
        wall_axis[y < 3 * dx] = 1  # the bottom rows a wall whose no-slip plane is y = 3 Δx
    wall_plane = np.full(N, 3 * dx)
    fields = dict(colour=colour, mu=rng.uniform(1.0, 50.0, N), u=rng.normal(size=N), v=rng.normal(size=N),
                  f=rng.normal(size=N), omega=rng.normal(size=N))
    return ops, fields, body_of, wall_axis, wall_plane


@pytest.mark.parametrize("periodic", [False, True])
def test_the_cache_packs_the_support_pairs_of_the_list_with_the_number_density(make_lattice, make_operators,
                                                                                  periodic):
    ops, F, *_ = _configuration(make_lattice, make_operators, periodic, False)
    x, y, h, nl, cache, N = ops.x, ops.y, ops.h, ops.neighbours, ops.pairs, ops.n
    colour = F["colour"]
    psi, chat = np.empty(N), np.empty(N)
    pv.number_density_and_colour(x, y, ops.box, nl.start, nl.index, h, colour, psi, chat)
    again = pv.PairCache(N)
    psi_c, chat_c = np.empty(N), np.empty(N)
    again.fill(x, y, ops.box, nl.start, nl.index, h, colour, psi_c, chat_c)
    assert np.array_equal(psi_c, psi) and np.array_equal(chat_c, chat)  # one formula, skin pairs add exact zeros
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
    assert np.array_equal(psi, ops.psi) and np.all((chat >= 0) & (chat <= 1)) and 0 < chat.mean() < 1


@pytest.mark.parametrize("form", [op.VISCOUS_LAPLACIAN, op.VISCOUS_STRESS, op.VISCOUS_BODY_RELATIVE])
@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("by_moment", [False, True])
def test_the_fused_and_paired_passes_are_the_separate_ones_bitwise(make_lattice, make_operators, periodic, by_moment,
                                                                   form):
    ops, F, body_of, wall_axis, wall_plane = _configuration(make_lattice, make_operators, periodic, by_moment)
    x, y, box, C, N = ops.x, ops.y, ops.box, ops.pairs, ops.n
    eta2 = op.eta_squared(ops.h)
    vx, vy = ops.viscous_force(F["mu"], F["u"], F["v"], form, 1.0, F["omega"], body_of, wall_axis, wall_plane)
    a_inv, tr, sing, fx, fy = np.empty((N, 3)), np.empty(N), np.zeros(N, np.bool_), np.empty(N), np.empty(N)
    pv.correction_tensor_and_viscous_force(x, y, box, *C.rows, C.dwr, eta2, ops.volume, by_moment, a_inv, tr, sing,
                                           F["mu"], 1.0, form, F["omega"], body_of, F["u"], F["v"], wall_axis,
                                           wall_plane, 8.0, fx, fy)
    assert np.array_equal(a_inv, ops.a_inv) and np.array_equal(tr, ops.a_trace) and np.array_equal(sing, ops.singular)
    assert np.array_equal(fx, vx) and np.array_equal(fy, vy)
    da, db = np.empty(N), np.empty(N)
    pv.divergence_of_two(x, y, box, *C.rows, C.dwr, ops.volume, ops.a_inv, F["u"], F["v"], F["f"], F["u"], da, db)
    assert np.array_equal(da, ops.divergence(F["u"], F["v"])) and np.array_equal(db, ops.divergence(F["f"], F["u"]))


@pytest.mark.parametrize("form", [op.VISCOUS_LAPLACIAN, op.VISCOUS_STRESS, op.VISCOUS_BODY_RELATIVE])
@pytest.mark.parametrize("periodic", [False, True])
def test_a_rigid_translation_feels_no_viscous_force_walls_and_bodies_included(make_lattice, make_operators, periodic,
                                                                              form):
    ops, F, body_of, wall_axis, wall_plane = _configuration(make_lattice, make_operators, periodic, False)
    u, v = np.full(ops.n, 0.3), np.full(ops.n, -2.0)
    fx, fy = ops.viscous_force(F["mu"], u, v, form, 1.0, 0.0, body_of, wall_axis, wall_plane)
    scale = F["mu"].max() / ops.h ** 2
    assert np.abs(fx).max() < 1e-12 * scale and np.abs(fy).max() < 1e-12 * scale


@pytest.mark.parametrize("form", [op.VISCOUS_STRESS, op.VISCOUS_BODY_RELATIVE])
def test_the_stress_form_leaves_any_rigid_motion_inside_one_body_alone(make_lattice, make_operators, form):
    """All particles one body (body-relative) or the stress form with random μ: a rigid rotation's excess force is
    zero pair by pair, so the force is the base viscosity's Laplacian form (μ ≡ μ_b) to round-off."""
    ops, F, *_ = _configuration(make_lattice, make_operators, True, False)
    one_body = np.zeros(ops.n, np.int64)
    # a rigid rotation about a point, by the minimum image on the periodic square: smooth away from the seam
    cx, cy, omega = 0.5, 0.5, 0.8
    u, v = -omega * (ops.y - cy), omega * (ops.x - cx)
    sx, sy = ops.viscous_force(F["mu"], u, v, form, 1.0, F["omega"], one_body)
    bx, by = ops.viscous_force(np.ones(ops.n), u, v, op.VISCOUS_LAPLACIAN, 1.0)
    away = (np.abs(ops.x - 0.5) < 0.5 - 4 * ops.h) & (np.abs(ops.y - 0.5) < 0.5 - 4 * ops.h)
    scale = F["mu"].max() * omega / ops.h
    assert np.abs(np.hypot(sx - bx, sy - by)[away]).max() < 1e-12 * scale


@pytest.mark.parametrize("form", [op.VISCOUS_LAPLACIAN, op.VISCOUS_STRESS, op.VISCOUS_BODY_RELATIVE])
def test_the_viscous_pair_sums_add_no_momentum(make_lattice, make_operators, form):
    """Without walls, every pair's term is antisymmetric: Σ_i (V_i tr a_i / 2d) f_i = 0 on a periodic jittered
    lattice with random μ, u, bodies and band rates, while the terms themselves are not small."""
    ops, F, body_of, *_ = _configuration(make_lattice, make_operators, True, False)
    fx, fy = ops.viscous_force(F["mu"], F["u"], F["v"], form, 1.0, F["omega"], body_of)
    weight = ops.volume * ops.a_trace / (2 * op.DIM)
    for f in (fx, fy):
        assert abs(np.sum(weight * f)) < 1e-12 * np.sum(np.abs(weight * f))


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
    cache = pv.PairCache(N)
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
    pv.support_counts(x, y, box, nl.start, nl.index, h, own)
    assert np.array_equal(counted, own) and own.sum() > 0
    colour = np.zeros(N)
    plain = pv.PairCache(N)
    plain.fill(x, y, box, nl.start, nl.index, h, colour, np.empty(N), np.empty(N))
    for wrong in (own + 1, np.maximum(own - 1, 0)):
        cache = pv.PairCache(N)
        cache.count[:] = wrong
        cache.fill(x, y, box, nl.start, nl.index, h, colour, np.empty(N), np.empty(N), counted=True)
        assert np.array_equal(cache.count, plain.count) and np.array_equal(cache.indptr, plain.indptr)
        assert np.array_equal(cache.neighbour[:cache.nnz], plain.neighbour[:plain.nnz])
        assert np.array_equal(cache.dwr[:cache.nnz], plain.dwr[:plain.nnz])
