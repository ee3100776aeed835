"""The corrected operators (Eqs. 6, 13, 14, 17) over one view of the pairs, used by the step, the set-up, the
diagnostics, the pictures and the tests alike.

``PairCache`` is that view: the pairs of a neighbour list inside the support (0 < r < 3h), packed row by row with
W'(r)/r, computed once at the positions where the operators are evaluated and read by every later pass. Reading
the neighbours' positions and evaluating r and W'(r) is most of a pass (docs/results.md, Speed and memory of the
step), and a Verlet list with a skin holds about a third more pairs than the support. ``PairCache.fill`` computes ψ
and ĉ in the same pass. Each row starts with a slot for the diagonal, so that the cache's neighbour indices and row
pointers are also the column indices and row pointers of the matrices of ``sph/assembly.py``, which then hold only
their values. The pair formulas are ``sph/operators.py``'s.

``ParticleOperators`` fills a view at given positions and applies the operators to fields, for the pictures and
the tests (allocating; the time step calls the passes on its own arrays).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from .kernels import QUINTIC_SUPPORT, quintic_dwdr, quintic_w
from .neighbors import displacement, separation
from .operators import (DIM, VISCOUS_LAPLACIAN, add_tensor_terms, corrected, density_and_colour_pair,
                        density_and_colour_self, eta_squared, laplacian_factor, pair_form, store_inverse, viscous_pair,
                        wall_extrapolation)


def grown_capacity(capacity: int, need: int) -> int:
    """Capacity for ``need`` entries: kept while it suffices, else ``need`` and an eighth more, so that a slowly
    growing count (the support pairs, a body's band) reallocates rarely."""
    return capacity if need <= capacity else need + need // 8 + 16


class PackedPairs:
    """The support's pairs, packed: row i holds a diagonal slot at ``indptr[i]`` (neighbour i, W'/r = 0, never
    visited by the pair passes) and its ``count[i]`` pairs from ``first[i] = indptr[i] + 1``. The pair passes
    take (``first``, ``count``, ``neighbour``, ``dwr``); a matrix over the pairs is
    (values, ``neighbour[:nnz]``, ``indptr``). Regrown, an eighth above need, only when the support holds more
    pairs than ever before (never otherwise inside a step). The dimension's caches (``PairCache``, 2-D;
    ``space3d.pairs.PairCache3``) name their counting and filling passes, which take the positions and the box
    first."""

    @staticmethod
    def _count_pass(*args) -> None:
        """support_counts(*geometry, start, index, h, count) of the dimension."""
        raise NotImplementedError

    @staticmethod
    def _fill_pass(*args) -> int:
        """pair_geometry(*geometry, start, index, h, colour, first, count, neighbour, dwr, psi, ĉ) of the
        dimension: the number of rows whose count was short."""
        raise NotImplementedError

    def __init__(self, n: int):
        self.count = np.zeros(n, np.int32)
        self.first = np.zeros(n, np.int32)
        self.indptr = np.zeros(n + 1, np.int32)
        self.capacity = 0
        self.neighbour = np.zeros(0, np.int32)
        self.dwr = np.zeros(0)

    @property
    def nnz(self) -> int:
        """Entries of a matrix over the pairs: the diagonals and the pairs."""
        return int(self.indptr[-1])

    @property
    def pairs(self) -> int:
        return int(self.count.sum())

    @property
    def rows(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(``first``, ``count``, ``neighbour``), the pair passes' view of the rows."""
        return self.first, self.count, self.neighbour

    def _fill(self, geometry, start, index, h, colour, psi, colour_smoothed, counted: bool) -> None:
        """``fill`` at ``geometry`` (the positions and the box): ``counted``, ``count`` already holds each row's
        support pairs (the neighbour list's build counted them), so the counting pass is skipped; a row whose count
        turns out wrong is never overrun, and the cache is then counted and filled again."""
        if not counted:
            self._count_pass(*geometry, start, index, h, self.count)
        if self._pack(geometry, start, index, h, colour, psi, colour_smoothed) > 0:
            self._count_pass(*geometry, start, index, h, self.count)
            if self._pack(geometry, start, index, h, colour, psi, colour_smoothed) > 0:
                raise RuntimeError("pair cache: support counts disagree with the pairs found")

    def _pack(self, geometry, start, index, h, colour, psi, colour_smoothed) -> int:
        nnz = row_pointers(self.count, self.first, self.indptr)
        if nnz >= 2 ** 31:
            raise ValueError(f"{nnz} matrix entries exceed the 32-bit row pointers of the pair cache")
        capacity = grown_capacity(self.capacity, nnz)
        if capacity != self.capacity:
            self.capacity = capacity
            self.neighbour = np.zeros(capacity, np.int32)
            self.dwr = np.zeros(capacity)
        return self._fill_pass(*geometry, start, index, h, colour, self.first, self.count, self.neighbour, self.dwr,
                               psi, colour_smoothed)


class PairCache(PackedPairs):
    """The 2-D pairs (``PackedPairs``), with W'(r)/r released and restored around the pressure set-up."""

    @staticmethod
    def _count_pass(*args) -> None:
        support_counts(*args)

    @staticmethod
    def _fill_pass(*args) -> int:
        return pair_geometry(*args)

    def release_kernel_gradients(self) -> None:
        """Free W'(r)/r (two thirds of the cache) while something that needs no pair pass takes much memory: the
        pressure solve's AMG set-up, the step's peak. ``restore_kernel_gradients`` computes it again."""
        self.dwr = np.zeros(0)

    def restore_kernel_gradients(self, x, y, box, h) -> None:
        """W'(r)/r again at the positions of the last ``fill``, bitwise as ``fill`` computed it."""
        if self.dwr.shape[0] != self.capacity:
            self.dwr = np.zeros(self.capacity)
            kernel_gradients(x, y, box, self.first, self.count, self.neighbour, h, self.dwr)

    def fill(self, x, y, box, start, index, h, colour, psi, colour_smoothed, counted: bool = False) -> None:
        """Cache the support's pairs of the neighbour list (``start``, ``index``) at x, y, with ψ and ĉ
        (``pair_geometry``); ``counted`` as in ``PackedPairs._fill`` (``NeighborList.build`` counts them)."""
        self._fill((x, y, box), start, index, h, colour, psi, colour_smoothed, counted)


@njit(cache=True, parallel=True)
def support_counts(x, y, box, start, index, h, count):
    """The number of listed pairs with 0 < r < 3h in each row (``pair_geometry``'s test, on the same r)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    r_support = QUINTIC_SUPPORT * h
    for i in prange(x.shape[0]):
        c = 0
        for k in range(start[i], start[i + 1]):
            dx, dy = displacement(x, y, i, index[k], len_x, len_y, per_x, per_y)
            r = math.sqrt(dx * dx + dy * dy)
            if r > 0.0 and r < r_support:
                c += 1
        count[i] = c


@njit(cache=True)
def row_pointers(count, first, indptr):
    """The packed rows' pointers (a diagonal slot, then the pairs); returns the entries of a matrix over them."""
    n = count.shape[0]
    indptr[0] = 0
    for i in range(n):
        first[i] = indptr[i] + 1
        indptr[i + 1] = indptr[i] + 1 + count[i]
    return indptr[n]


@njit(cache=True, parallel=True)
def kernel_gradients(x, y, box, first, count, neighbour, h, dwr):
    """W'(r)/r of the cached pairs, with ``pair_geometry``'s arithmetic."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        for k in range(first[i], first[i] + count[i]):
            dx, dy = displacement(x, y, i, neighbour[k], len_x, len_y, per_x, per_y)
            r = math.sqrt(dx * dx + dy * dy)
            dwr[k] = quintic_dwdr(r, h) / r


@njit(cache=True, parallel=True)
def pair_geometry(x, y, box, start, index, h, colour, first, count, neighbour, dwr, psi, colour_smoothed):
    """Cache the pairs with 0 < r < 3h with W'(r)/r in the rows of ``row_pointers``; ψ_i = Σ_j W_ij with the self
    term and the Shepard-normalised colour ĉ_i (Eq. 6) from the same pass. The Laplacian factor F_ij of Eq. (15)
    is not stored: ``laplacian_factor`` gives it from W'(r)/r and r² in the passes that need it, which read r
    anyway. Returns the number of rows whose pairs did not match ``count`` (never written past their end)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    r_support = QUINTIC_SUPPORT * h
    mismatched = 0
    for i in prange(x.shape[0]):
        s, num, den = density_and_colour_self(colour[i], h)
        w = first[i]
        end = first[i] + count[i]
        found = 0
        neighbour[w - 1] = i
        dwr[w - 1] = 0.0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx, dy = displacement(x, y, i, j, len_x, len_y, per_x, per_y)
            r2 = dx * dx + dy * dy
            r = math.sqrt(r2)
            s, num, den = density_and_colour_pair(r, h, colour[j], s, num, den)
            if r > 0.0 and r < r_support:
                found += 1
                if w < end:
                    dw = quintic_dwdr(r, h)
                    neighbour[w] = j
                    dwr[w] = dw / r
                    w += 1
        psi[i] = s
        colour_smoothed[i] = num / den
        if found != count[i]:
            mismatched += 1
    return mismatched


@njit(cache=True, parallel=True)
def number_density_and_colour(x, y, box, start, index, h, colour, psi, colour_smoothed):
    """ψ_i and ĉ_i (Eq. 6) of ``pair_geometry`` straight from a neighbour list, caching nothing: the set-up's ψ⁰."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        s, num, den = density_and_colour_self(colour[i], h)
        for k in range(start[i], start[i + 1]):
            dx, dy, r = separation(x, y, i, index[k], len_x, len_y, per_x, per_y)
            s, num, den = density_and_colour_pair(r, h, colour[index[k]], s, num, den)
        psi[i] = s
        colour_smoothed[i] = num / den


@njit(cache=True, parallel=True)
def correction_tensor(x, y, box, start, count, neighbour, dwr, eta2, volume, by_moment, a_inv, a_trace, singular):
    """The inverse of the correction tensor a_i of Eq. (17) and the Laplacian normalisation (``store_inverse``)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        axx = 0.0
        axy = 0.0
        ayy = 0.0
        moment = 0.0
        for k in range(start[i], start[i] + count[i]):
            j = neighbour[k]
            dx, dy = displacement(x, y, i, j, len_x, len_y, per_x, per_y)
            lap_k = laplacian_factor(dwr[k], dx * dx + dy * dy, eta2)
            axx, axy, ayy, moment = add_tensor_terms(axx, axy, ayy, moment, volume[j], dwr[k], lap_k, dx, dy)
        store_inverse(i, axx, axy, ayy, moment, by_moment, a_inv, a_trace, singular)


@njit(cache=True, inline="always")
def _viscous_term(i, j, x, y, dx, dy, lap_k, own_wall, volume, mu, mu_base, form, band_omega, body_of, u, v,
                  wall_axis, wall_plane, beta_max):
    """Pair (i, j)'s term of ``viscous_force``: its form (``pair_form``) and, for i off the wall, the wall
    extrapolation of a wall neighbour's velocity."""
    beta = 1.0
    if not own_wall:
        beta = wall_extrapolation(x[i], y[i], x[j], y[j], wall_axis[j], wall_plane[j], beta_max)
    return viscous_pair(volume[j], mu[i], mu[j], mu_base, pair_form(form, body_of[i], body_of[j]), lap_k, beta, dx,
                        dy, u[i] - u[j], v[i] - v[j], 0.5 * (band_omega[i] + band_omega[j]))


@njit(cache=True, parallel=True)
def correction_tensor_and_viscous_force(x, y, box, start, count, neighbour, dwr, eta2, volume, by_moment, a_inv,
                                        a_trace, singular, mu, mu_base, form, band_omega, body_of, u, v,
                                        wall_axis, wall_plane, beta_max, out_x, out_y):
    """``correction_tensor`` and ``viscous_force`` in one pass: the viscous sum needs tr a_i only as a final
    scale."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        axx = 0.0
        axy = 0.0
        ayy = 0.0
        moment = 0.0
        sx = 0.0
        sy = 0.0
        own_wall = wall_axis[i] >= 0
        for k in range(start[i], start[i] + count[i]):
            j = neighbour[k]
            dx, dy = displacement(x, y, i, j, len_x, len_y, per_x, per_y)
            lap_k = laplacian_factor(dwr[k], dx * dx + dy * dy, eta2)
            axx, axy, ayy, moment = add_tensor_terms(axx, axy, ayy, moment, volume[j], dwr[k], lap_k, dx, dy)
            fx, fy = _viscous_term(i, j, x, y, dx, dy, lap_k, own_wall, volume, mu, mu_base, form, band_omega,
                                   body_of, u, v, wall_axis, wall_plane, beta_max)
            sx += fx
            sy += fy
        store_inverse(i, axx, axy, ayy, moment, by_moment, a_inv, a_trace, singular)
        scale = 2.0 * DIM / a_trace[i]
        out_x[i] = scale * sx
        out_y[i] = scale * sy


@njit(cache=True, parallel=True)
def viscous_force(x, y, box, start, count, neighbour, dwr, eta2, volume, a_trace, mu, mu_base, form, band_omega,
                  body_of, u, v, wall_axis, wall_plane, beta_max, out_x, out_y):
    """The viscous force of Eq. (14) with the operator of Eq. (15), (2d/tr a_i) Σ_j of ``operators.viscous_pair``,
    in the form ``form`` (``band_omega`` and ``body_of``, the band's angular velocity and each particle's body, are
    read by the body-relative form alone); wall neighbours carry the velocity extrapolated through the wall
    (``operators.wall_extrapolation``). With the Laplacian form, κ for μ, f for u and β = 1 (no walls) it is
    ∇·(κ∇f) of Eq. (15) (``ParticleOperators.laplacian``)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        sx = 0.0
        sy = 0.0
        own_wall = wall_axis[i] >= 0
        for k in range(start[i], start[i] + count[i]):
            j = neighbour[k]
            dx, dy = displacement(x, y, i, j, len_x, len_y, per_x, per_y)
            lap_k = laplacian_factor(dwr[k], dx * dx + dy * dy, eta2)
            fx, fy = _viscous_term(i, j, x, y, dx, dy, lap_k, own_wall, volume, mu, mu_base, form, band_omega,
                                   body_of, u, v, wall_axis, wall_plane, beta_max)
            sx += fx
            sy += fy
        scale = 2.0 * DIM / a_trace[i]
        out_x[i] = scale * sx
        out_y[i] = scale * sy


@njit(cache=True, parallel=True)
def gradient(x, y, box, start, count, neighbour, dwr, volume, a_inv, f, grad_x, grad_y):
    """The corrected gradient ∇f_i = (a_iᵀ)⁻¹ Σ_j V_j (f_j − f_i) ∇_i W_ij of Eq. (13)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        bx = 0.0
        by = 0.0
        for k in range(start[i], start[i] + count[i]):
            j = neighbour[k]
            dx, dy = displacement(x, y, i, j, len_x, len_y, per_x, per_y)
            c = volume[j] * (f[j] - f[i]) * dwr[k]
            bx += c * dx
            by += c * dy
        grad_x[i], grad_y[i] = corrected(a_inv, i, bx, by)


@njit(cache=True, parallel=True)
def kernel_average(x, y, box, start, count, neighbour, h, volume, f, out):
    """S f_i = Σ_j V_j f_j W_ij / Σ_j V_j W_ij over i itself and its cached neighbours (the quintic kernel): exact
    for a constant, and for a linear field where the support is full and symmetric."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    w_self = quintic_w(0.0, h)
    for i in prange(x.shape[0]):
        total = volume[i] * w_self * f[i]
        weight = volume[i] * w_self
        for k in range(start[i], start[i] + count[i]):
            j = neighbour[k]
            dx, dy = displacement(x, y, i, j, len_x, len_y, per_x, per_y)
            wk = volume[j] * quintic_w(math.sqrt(dx * dx + dy * dy), h)
            total += wk * f[j]
            weight += wk
        out[i] = total / weight


@njit(cache=True, inline="always")
def _divergence_row(i, x, y, len_x, len_y, per_x, per_y, start, count, neighbour, dwr, volume, a_inv, u, v):
    """∇·u_i = tr(B_i a_i⁻¹), B_i^{αβ} = Σ_j V_j (u_j − u_i)^α ∂W_ij/∂x_i^β."""
    bxx = 0.0
    bxy = 0.0
    byx = 0.0
    byy = 0.0
    for k in range(start[i], start[i] + count[i]):
        j = neighbour[k]
        dx, dy = displacement(x, y, i, j, len_x, len_y, per_x, per_y)
        c = volume[j] * dwr[k]
        du = c * (u[j] - u[i])
        dv = c * (v[j] - v[i])
        bxx += du * dx
        bxy += du * dy
        byx += dv * dx
        byy += dv * dy
    return bxx * a_inv[i, 0] + bxy * a_inv[i, 1] + byx * a_inv[i, 1] + byy * a_inv[i, 2]


@njit(cache=True, parallel=True)
def divergence(x, y, box, start, count, neighbour, dwr, volume, a_inv, u, v, div):
    """The corrected divergence of Eq. (13), ∇·u_i = tr(B_i a_i⁻¹)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        div[i] = _divergence_row(i, x, y, len_x, len_y, per_x, per_y, start, count, neighbour, dwr, volume, a_inv, u, v)


@njit(cache=True, parallel=True)
def divergence_of_two(x, y, box, start, count, neighbour, dwr, volume, a_inv, u_a, v_a, u_b, v_b, div_a, div_b):
    """``divergence`` of two velocity fields in one pass over the particles (each row's pairs are read again from
    cache for the second), bitwise as two calls."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        div_a[i] = _divergence_row(i, x, y, len_x, len_y, per_x, per_y, start, count, neighbour, dwr, volume, a_inv,
                                   u_a, v_a)
        div_b[i] = _divergence_row(i, x, y, len_x, len_y, per_x, per_y, start, count, neighbour, dwr, volume, a_inv,
                                   u_b, v_b)


@dataclass
class ParticleOperators:
    """The operators at fixed positions, on fields: the neighbour list, a filled ``PairCache``, ψ and ĉ (Eq. 6, self
    term included), V = 1/ψ and a⁻¹ (Eq. 17), as the step computes them; a near-singular a_i falls back to the
    uncorrected operator, as in the step. Build it with ``at``."""

    x: np.ndarray
    y: np.ndarray
    box: tuple  # sph.neighbors.Box.as_tuple()
    h: float
    neighbours: object  # sph.neighbors.NeighborList
    pairs: PairCache
    psi: np.ndarray
    colour_smoothed: np.ndarray
    volume: np.ndarray
    a_inv: np.ndarray
    a_trace: np.ndarray
    singular: np.ndarray

    @classmethod
    def at(cls, x, y, box, h: float, colour=None, by_moment: bool = False, skin: float = 0.0) -> ParticleOperators:
        """At the positions x, y in ``box`` (a ``neighbors.Box``), with the colour c (0 where None) for ĉ,
        ``by_moment`` the Laplacian normalisation by the second moment, and a Verlet ``skin`` (in h) on the
        neighbour list."""
        from .neighbors import NeighborList

        x = np.ascontiguousarray(x, np.float64)
        y = np.ascontiguousarray(y, np.float64)
        n = x.shape[0]
        nl = NeighborList(n, box, QUINTIC_SUPPORT * h, skin * h)
        nl.build(x, y)
        b = box.as_tuple()
        colour = np.zeros(n) if colour is None else np.ascontiguousarray(colour, np.float64)
        cache = PairCache(n)
        psi, chat = np.zeros(n), np.zeros(n)
        cache.fill(x, y, b, nl.start, nl.index, h, colour, psi, chat)
        volume = 1.0 / psi
        a_inv, a_trace, singular = np.zeros((n, 3)), np.zeros(n), np.zeros(n, np.bool_)
        correction_tensor(x, y, b, *cache.rows, cache.dwr, eta_squared(h), volume, by_moment, a_inv, a_trace,
                          singular)
        return cls(x, y, b, h, nl, cache, psi, chat, volume, a_inv, a_trace, singular)

    @property
    def n(self) -> int:
        return self.x.shape[0]

    def gradient(self, f) -> tuple[np.ndarray, np.ndarray]:
        """∇f at every particle (``gradient``)."""
        gx, gy = np.zeros(self.n), np.zeros(self.n)
        gradient(self.x, self.y, self.box, *self.pairs.rows, self.pairs.dwr, self.volume, self.a_inv,
                 np.ascontiguousarray(f, np.float64), gx, gy)
        return gx, gy

    def divergence(self, u, v) -> np.ndarray:
        """∇·u at every particle (``divergence``)."""
        out = np.zeros(self.n)
        divergence(self.x, self.y, self.box, *self.pairs.rows, self.pairs.dwr, self.volume, self.a_inv,
                   np.ascontiguousarray(u, np.float64), np.ascontiguousarray(v, np.float64), out)
        return out

    def kernel_average(self, f) -> np.ndarray:
        """S f at every particle (``kernel_average``)."""
        out = np.zeros(self.n)
        kernel_average(self.x, self.y, self.box, *self.pairs.rows, self.h, self.volume,
                       np.ascontiguousarray(f, np.float64), out)
        return out

    def vorticity(self, u, v) -> np.ndarray:
        """ω = ∂v/∂x − ∂u/∂y."""
        _, dudy = self.gradient(u)
        dvdx, _ = self.gradient(v)
        return dvdx - dudy

    def viscous_force(self, mu, u, v, form: int = VISCOUS_LAPLACIAN, mu_base: float | None = None, band_omega=0.0,
                      body_of=None, wall_axis=None, wall_plane=None, beta_max: float = 8.0):
        """``viscous_force`` of the fields: μ_b the smallest μ unless given, no bodies and no walls unless
        ``body_of`` (−1 off the bodies), ``wall_axis`` (−1 off the walls) and ``wall_plane`` are given."""
        n = self.n
        mu = np.ascontiguousarray(mu, np.float64)
        fx, fy = np.zeros(n), np.zeros(n)
        body_of = np.full(n, -1, np.int64) if body_of is None else np.asarray(body_of, np.int64)
        wall_axis = np.full(n, -1, np.int64) if wall_axis is None else np.asarray(wall_axis, np.int64)
        wall_plane = np.zeros(n) if wall_plane is None else np.asarray(wall_plane, np.float64)
        band = np.broadcast_to(np.asarray(band_omega, np.float64), (n,)).copy()
        viscous_force(self.x, self.y, self.box, *self.pairs.rows, self.pairs.dwr, eta_squared(self.h), self.volume,
                      self.a_trace, mu, float(mu.min()) if mu_base is None else mu_base, form, band, body_of,
                      np.ascontiguousarray(u, np.float64), np.ascontiguousarray(v, np.float64), wall_axis,
                      wall_plane, beta_max, fx, fy)
        return fx, fy

    def laplacian(self, kappa, f) -> np.ndarray:
        """∇·(κ∇f) of Eq. (15) with the harmonic pair mean of Eq. (16): ``viscous_force`` in the Laplacian form,
        κ for μ and f for u."""
        return self.viscous_force(kappa, f, np.zeros(self.n))[0]

    def laplacian_matrix(self, kappa, form: int = VISCOUS_LAPLACIAN, kappa_base: float = 0.0, body_of=None):
        """The graph Laplacian G of ``assembly.assemble_laplacian_matrix`` over the pairs, as a scipy CSR matrix:
        G f = −(V tr a / 2d) ∇·(κ∇f)."""
        import scipy.sparse as sp

        from .assembly import assemble_laplacian_matrix

        C = self.pairs
        body_of = np.full(self.n, -1, np.int64) if body_of is None else np.asarray(body_of, np.int64)
        data = np.zeros(C.nnz)
        assemble_laplacian_matrix(self.x, self.y, self.box, *C.rows, C.dwr, eta_squared(self.h), self.volume,
                                  np.ascontiguousarray(kappa, np.float64), form, kappa_base, body_of, data)
        return sp.csr_matrix((data, C.neighbour[:C.nnz].copy(), C.indptr.copy()), shape=(self.n, self.n))
