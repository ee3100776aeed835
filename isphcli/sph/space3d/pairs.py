"""The corrected operators in 3-D (Eqs. 6, 13, 14, 15, 17) over one view of the pairs, ``PairCache3``: the
2-D ``sph.pairs`` with a third axis. The viscous term has the Laplacian, stress and body-relative forms, with the
walls' extrapolation (``space3d/walls.py``); the matrices of ``space3d/assembly.py`` have the Laplacian form only
(docs/space3d.md).

``PairCache3`` packs the pairs of a neighbour list inside the support (0 < r < 3h) row by row with W'(r)/r,
each row starting with a slot for the diagonal, so that its neighbour indices and row pointers are also the
column indices and row pointers of the matrix of ``space3d/assembly.py``. ``ParticleOperators3`` fills a view at
given positions and applies the operators to fields (allocating; for the tests and later the pictures).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from ..pairs import PackedPairs
from .kernels import QUINTIC_SUPPORT, quintic_dwdr
from .neighbors import displacement
from .operators import (VISCOUS_LAPLACIAN, add_tensor_terms, corrected, density_and_colour_pair,
                        density_and_colour_self, eta_squared, laplacian_factor, laplacian_scale, pair_form,
                        store_inverse, viscous_pair, wall_extrapolation)


class PairCache3(PackedPairs):
    """The 3-D support's pairs, packed as the 2-D ``sph.pairs.PackedPairs`` describes."""

    @staticmethod
    def _count_pass(*args) -> None:
        support_counts(*args)

    @staticmethod
    def _fill_pass(*args) -> int:
        return pair_geometry(*args)

    def fill(self, x, y, z, box, start, index, h, colour, psi, colour_smoothed, counted: bool = False) -> None:
        """Cache the support's pairs of the neighbour list (``start``, ``index``) at x, y, z with ψ and ĉ
        (``pair_geometry``); ``counted`` as in ``PackedPairs._fill`` (``NeighborList3.build`` with
        ``support_count``)."""
        self._fill((x, y, z, box), start, index, h, colour, psi, colour_smoothed, counted)


@njit(cache=True, parallel=True)
def support_counts(x, y, z, box, start, index, h, count):
    """The number of listed pairs with 0 < r < 3h in each row (``pair_geometry``'s test, on the same r)."""
    r_support = QUINTIC_SUPPORT * h
    for i in prange(x.shape[0]):
        c = 0
        for k in range(start[i], start[i + 1]):
            dx, dy, dz = displacement(x, y, z, i, index[k], box)
            r = math.sqrt(dx * dx + dy * dy + dz * dz)
            if r > 0.0 and r < r_support:
                c += 1
        count[i] = c


@njit(cache=True, parallel=True)
def pair_geometry(x, y, z, box, start, index, h, colour, first, count, neighbour, dwr, psi, colour_smoothed):
    """Cache the pairs with 0 < r < 3h with W'(r)/r in the rows of ``row_pointers``; the number density
    ψ_i = Σ_j W_ij with the self term, and the Shepard-normalised colour ĉ_i (Eq. 6), from the same pass. Returns
    the number of rows whose pairs did not match ``count`` (never written past their end)."""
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
            dx, dy, dz = displacement(x, y, z, i, j, box)
            r = math.sqrt(dx * dx + dy * dy + dz * dz)
            s, num, den = density_and_colour_pair(r, h, colour[j], s, num, den)
            if r > 0.0 and r < r_support:
                found += 1
                if w < end:
                    neighbour[w] = j
                    dwr[w] = quintic_dwdr(r, h) / r
                    w += 1
        psi[i] = s
        colour_smoothed[i] = num / den
        if found != count[i]:
            mismatched += 1
    return mismatched


@njit(cache=True, parallel=True)
def correction_tensor(x, y, z, box, start, count, neighbour, dwr, eta2, volume, by_moment, a_inv, a_trace, singular):
    """The 3×3 correction tensor a_i of Eq. (17), its inverse (six entries per particle, ``store_inverse``) and
    the Laplacian normalisation."""
    for i in prange(x.shape[0]):
        axx = 0.0
        axy = 0.0
        axz = 0.0
        ayy = 0.0
        ayz = 0.0
        azz = 0.0
        moment = 0.0
        for k in range(start[i], start[i] + count[i]):
            j = neighbour[k]
            dx, dy, dz = displacement(x, y, z, i, j, box)
            lap_k = laplacian_factor(dwr[k], dx * dx + dy * dy + dz * dz, eta2)
            axx, axy, axz, ayy, ayz, azz, moment = add_tensor_terms(axx, axy, axz, ayy, ayz, azz, moment, volume[j],
                                                                    dwr[k], lap_k, dx, dy, dz)
        store_inverse(i, axx, axy, axz, ayy, ayz, azz, moment, by_moment, a_inv, a_trace, singular)


@njit(cache=True, parallel=True)
def gradient(x, y, z, box, start, count, neighbour, dwr, volume, a_inv, f, grad_x, grad_y, grad_z):
    """The corrected gradient ∇f_i = (a_iᵀ)⁻¹ Σ_j V_j (f_j − f_i) ∇_i W_ij of Eq. (13)."""
    for i in prange(x.shape[0]):
        bx = 0.0
        by = 0.0
        bz = 0.0
        for k in range(start[i], start[i] + count[i]):
            j = neighbour[k]
            dx, dy, dz = displacement(x, y, z, i, j, box)
            c = volume[j] * (f[j] - f[i]) * dwr[k]
            bx += c * dx
            by += c * dy
            bz += c * dz
        grad_x[i], grad_y[i], grad_z[i] = corrected(a_inv, i, bx, by, bz)


@njit(cache=True, parallel=True)
def divergence(x, y, z, box, start, count, neighbour, dwr, volume, a_inv, u, v, w, div):
    """The corrected divergence of Eq. (13), ∇·u_i = tr(B_i a_i⁻¹) with
    B_i^{αβ} = Σ_j V_j (u_j − u_i)^α ∂W_ij/∂x_i^β: exact for a linear u, as the gradient is."""
    for i in prange(x.shape[0]):
        bxx = 0.0
        bxy = 0.0
        bxz = 0.0
        byx = 0.0
        byy = 0.0
        byz = 0.0
        bzx = 0.0
        bzy = 0.0
        bzz = 0.0
        for k in range(start[i], start[i] + count[i]):
            j = neighbour[k]
            dx, dy, dz = displacement(x, y, z, i, j, box)
            c = volume[j] * dwr[k]
            du = c * (u[j] - u[i])
            dv = c * (v[j] - v[i])
            dw = c * (w[j] - w[i])
            bxx += du * dx
            bxy += du * dy
            bxz += du * dz
            byx += dv * dx
            byy += dv * dy
            byz += dv * dz
            bzx += dw * dx
            bzy += dw * dy
            bzz += dw * dz
        # tr(B a⁻¹) = Σ_αβ B^{αβ} (a⁻¹)^{βα}, a⁻¹ symmetric
        div[i] = (bxx * a_inv[i, 0] + bxy * a_inv[i, 1] + bxz * a_inv[i, 2]
                  + byx * a_inv[i, 1] + byy * a_inv[i, 3] + byz * a_inv[i, 4]
                  + bzx * a_inv[i, 2] + bzy * a_inv[i, 4] + bzz * a_inv[i, 5])


@njit(cache=True, parallel=True)
def viscous_force(x, y, z, box, start, count, neighbour, dwr, eta2, volume, a_trace, mu, mu_base, form, band_omega,
                  body_of, u, v, w, wall_axis, wall_plane, beta_max, out_x, out_y, out_z):
    """The viscous force of Eq. (14) with the operator of Eq. (15), (2d/tr a_i) Σ_j of ``operators.viscous_pair``,
    d = 3 (``operators.laplacian_scale``), in the form ``form`` (Laplacian, stress or body-relative; a pair inside
    one body takes the stress form in the body-relative one, ``operators.pair_form``). ``band_omega`` (n × 3, the
    band's angular velocity of ``rigid.band_angular_velocity``; the pair takes the mean of its two rows) and
    ``body_of`` (−1 off the bodies) are read by the body-relative form alone. For i off the walls, a wall
    neighbour's velocity is extrapolated through its wall (β of ``operators.wall_extrapolation``), as in 2-D. With
    the Laplacian form, κ for μ, f for u and no walls it is the Laplacian ∇·(κ∇f) of Eq. (15)."""
    for i in prange(x.shape[0]):
        sx = 0.0
        sy = 0.0
        sz = 0.0
        own_wall = wall_axis[i] >= 0
        for k in range(start[i], start[i] + count[i]):
            j = neighbour[k]
            dx, dy, dz = displacement(x, y, z, i, j, box)
            lap_k = laplacian_factor(dwr[k], dx * dx + dy * dy + dz * dz, eta2)
            beta = 1.0
            if not own_wall:
                beta = wall_extrapolation(x[i], y[i], z[i], x[j], y[j], z[j], wall_axis[j], wall_plane[j], beta_max)
            fx, fy, fz = viscous_pair(volume[j], mu[i], mu[j], mu_base, pair_form(form, body_of[i], body_of[j]), lap_k,
                                      beta, dx, dy, dz, u[i] - u[j], v[i] - v[j], w[i] - w[j],
                                      0.5 * (band_omega[i, 0] + band_omega[j, 0]),
                                      0.5 * (band_omega[i, 1] + band_omega[j, 1]),
                                      0.5 * (band_omega[i, 2] + band_omega[j, 2]))
            sx += fx
            sy += fy
            sz += fz
        scale = laplacian_scale(a_trace[i])
        out_x[i] = scale * sx
        out_y[i] = scale * sy
        out_z[i] = scale * sz


@njit(cache=True, parallel=True)
def laplacian(x, y, z, box, start, count, neighbour, dwr, eta2, volume, a_trace, kappa, f, out):
    """∇·(κ∇f) of Eq. (15) with the harmonic pair mean of Eq. (16): ``viscous_force``'s row for one scalar
    field, with the same pair terms and the same order of summation."""
    for i in prange(x.shape[0]):
        s = 0.0
        for k in range(start[i], start[i] + count[i]):
            j = neighbour[k]
            dx, dy, dz = displacement(x, y, z, i, j, box)
            lap_k = laplacian_factor(dwr[k], dx * dx + dy * dy + dz * dz, eta2)
            fx, _, _ = viscous_pair(volume[j], kappa[i], kappa[j], 0.0, VISCOUS_LAPLACIAN, lap_k, 1.0, dx, dy, dz,
                                    f[i] - f[j], 0.0, 0.0, 0.0, 0.0, 0.0)
            s += fx
        out[i] = laplacian_scale(a_trace[i]) * s


@dataclass
class ParticleOperators3:
    """The 3-D operators at fixed positions, on fields: the neighbour list, a filled ``PairCache3``, ψ and ĉ
    (Eq. 6, self term included), V = 1/ψ and a⁻¹ (Eq. 17); a near-singular a_i falls back to the uncorrected
    operator. Build it with ``at``."""

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    box: tuple  # space3d.neighbors.Box3.as_tuple()
    h: float
    neighbours: object  # space3d.neighbors.NeighborList3
    pairs: PairCache3
    psi: np.ndarray
    colour_smoothed: np.ndarray
    volume: np.ndarray
    a_inv: np.ndarray
    a_trace: np.ndarray
    singular: np.ndarray

    @classmethod
    def at(cls, x, y, z, box, h: float, colour=None, by_moment: bool = False, skin: float = 0.0) -> ParticleOperators3:
        """At the positions x, y, z in ``box`` (a ``Box3``), with the colour c (0 where None) for ĉ, ``by_moment``
        the Laplacian normalisation by the second moment, and a Verlet ``skin`` (in h) on the neighbour list."""
        from .neighbors import NeighborList3

        x, y, z = (np.ascontiguousarray(a, np.float64) for a in (x, y, z))
        n = x.shape[0]
        nl = NeighborList3(n, box, QUINTIC_SUPPORT * h, skin * h)
        cache = PairCache3(n)
        nl.build(x, y, z, cache.count)
        b = box.as_tuple()
        colour = np.zeros(n) if colour is None else np.ascontiguousarray(colour, np.float64)
        psi, chat = np.zeros(n), np.zeros(n)
        cache.fill(x, y, z, b, nl.start, nl.index, h, colour, psi, chat, counted=True)
        volume = 1.0 / psi
        a_inv, a_trace, singular = np.zeros((n, 6)), np.zeros(n), np.zeros(n, np.bool_)
        correction_tensor(x, y, z, b, *cache.rows, cache.dwr, eta_squared(h), volume, by_moment, a_inv, a_trace,
                          singular)
        return cls(x, y, z, b, h, nl, cache, psi, chat, volume, a_inv, a_trace, singular)

    @property
    def n(self) -> int:
        return self.x.shape[0]

    def _field(self, f) -> np.ndarray:
        return np.ascontiguousarray(np.broadcast_to(np.asarray(f, np.float64), (self.n,)))

    def gradient(self, f) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """∇f at every particle (``gradient``)."""
        g = np.zeros((3, self.n))
        gradient(self.x, self.y, self.z, self.box, *self.pairs.rows, self.pairs.dwr, self.volume, self.a_inv,
                 self._field(f), g[0], g[1], g[2])
        return g[0], g[1], g[2]

    def divergence(self, u, v, w) -> np.ndarray:
        """∇·u at every particle (``divergence``)."""
        out = np.zeros(self.n)
        divergence(self.x, self.y, self.z, self.box, *self.pairs.rows, self.pairs.dwr, self.volume, self.a_inv,
                   self._field(u), self._field(v), self._field(w), out)
        return out

    def viscous_force(self, mu, u, v, w, wall_axis=None, wall_plane=None, beta_max: float = 8.0,
                      form: int = VISCOUS_LAPLACIAN, mu_base: float | None = None, band_omega=None,
                      body_of=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``viscous_force`` of the fields (μ a scalar or one value per particle) in the form ``form``: μ_b the
        smallest μ unless given, ``band_omega`` a 3-vector or one row per particle (zero unless given), no bodies
        unless ``body_of`` (−1 off the bodies), no walls unless ``wall_axis`` (−1 off the walls) and
        ``wall_plane`` are given (``walls.WalledLattice``)."""
        out = np.zeros((3, self.n))
        mu = self._field(mu)
        wall_axis = np.full(self.n, -1, np.int8) if wall_axis is None else np.ascontiguousarray(wall_axis, np.int8)
        wall_plane = np.zeros(self.n) if wall_plane is None else np.ascontiguousarray(wall_plane, np.float64)
        body_of = np.full(self.n, -1, np.int64) if body_of is None else np.ascontiguousarray(body_of, np.int64)
        band = np.zeros((self.n, 3)) if band_omega is None else np.ascontiguousarray(
            np.broadcast_to(np.asarray(band_omega, np.float64), (self.n, 3)))
        viscous_force(self.x, self.y, self.z, self.box, *self.pairs.rows, self.pairs.dwr, eta_squared(self.h),
                      self.volume, self.a_trace, mu, float(mu.min()) if mu_base is None else float(mu_base), form, band,
                      body_of, self._field(u), self._field(v), self._field(w), wall_axis, wall_plane, beta_max,
                      out[0], out[1], out[2])
        return out[0], out[1], out[2]

    def laplacian(self, kappa, f) -> np.ndarray:
        """∇·(κ∇f) of Eq. (15) (``laplacian``)."""
        out = np.zeros(self.n)
        laplacian(self.x, self.y, self.z, self.box, *self.pairs.rows, self.pairs.dwr, eta_squared(self.h),
                  self.volume, self.a_trace, self._field(kappa), self._field(f), out)
        return out

    def laplacian_matrix(self, kappa):
        """The graph Laplacian G of ``assembly.assemble_laplacian_matrix`` over the pairs, as a scipy CSR matrix:
        G f = −(V tr a / 2d) ∇·(κ∇f), d = 3."""
        import scipy.sparse as sp

        from .assembly import assemble_laplacian_matrix

        C = self.pairs
        data = np.zeros(C.nnz)
        assemble_laplacian_matrix(self.x, self.y, self.z, self.box, *C.rows, C.dwr, eta_squared(self.h), self.volume,
                                  self._field(kappa), data)
        return sp.csr_matrix((data, C.neighbour[:C.nnz].copy(), C.indptr.copy()), shape=(self.n, self.n))
