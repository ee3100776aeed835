"""The pair-level formulas of the corrected SPH operators in 3-D (Eqs. 6, 13, 14, 15, 17): what one pair adds
to a sum, and what a row's sums become; the passes over the pairs are ``space3d/pairs.py`` and
``space3d/assembly.py``. The dimension-free formulas (the Laplacian factor F_ij and η² of Eq. 15, the harmonic
mean of Eq. 16, the near-singular threshold, the viscous forms' codes, ``pair_form`` and
``laplacian_coefficient``) are the 2-D ``sph.operators``' own.

Conventions as in 2-D: r_ij = r_i − r_j; ∇_i W_ij = W'(r) r_ij / r; V_j = 1/ψ_j; here d = 3. A symmetric 3×3
tensor is stored as (xx, xy, xz, yy, yz, zz).
"""

from numba import njit

from ..operators import (ETA2_FACTOR, SINGULAR_DETERMINANT, VISCOUS_BODY_RELATIVE, VISCOUS_LAPLACIAN, VISCOUS_STRESS,
                         eta_squared, harmonic_mean, laplacian_coefficient, laplacian_factor, pair_form)
from .kernels import cubic_w, quintic_w

__all__ = ["DIM", "ETA2_FACTOR", "SINGULAR_DETERMINANT", "VISCOUS_BODY_RELATIVE", "VISCOUS_LAPLACIAN", "VISCOUS_STRESS",
           "add_tensor_terms", "corrected", "density_and_colour_pair", "density_and_colour_self", "eta_squared",
           "harmonic_mean", "laplacian_coefficient", "laplacian_factor", "laplacian_scale", "pair_form",
           "store_inverse", "viscous_pair", "wall_extrapolation"]

DIM = 3


@njit(cache=True, inline="always")
def density_and_colour_self(colour_i, h):
    """The self terms of ψ_i = Σ_j W_ij and of the two sums of the Shepard-normalised colour
    ĉ_i = Σ_j c_j W^c_ij / Σ_j W^c_ij (Eq. 6), with the 3-D kernels."""
    c0 = cubic_w(0.0, h)
    return quintic_w(0.0, h), colour_i * c0, c0


@njit(cache=True, inline="always")
def density_and_colour_pair(r, h, colour_j, psi_sum, colour_sum, weight_sum):
    """The row sums of ``density_and_colour_self`` with neighbour j at distance r added."""
    wc = cubic_w(r, h)
    return psi_sum + quintic_w(r, h), colour_sum + colour_j * wc, weight_sum + wc


@njit(cache=True, inline="always")
def add_tensor_terms(axx, axy, axz, ayy, ayz, azz, moment, volume_j, dwr_k, lap_k, dx, dy, dz):
    """The row sums of a_i^{αβ} = Σ_j V_j (x_j − x_i)^α ∂W_ij/∂x_i^β (Eq. 17), as (xx, xy, xz, yy, yz, zz), and
    of the second moment m_i of ``store_inverse``, with neighbour j's terms added."""
    f = -volume_j * dwr_k
    return (axx + f * dx * dx, axy + f * dx * dy, axz + f * dx * dz, ayy + f * dy * dy, ayz + f * dy * dz,
            azz + f * dz * dz, moment - volume_j * lap_k * (dx * dx + dy * dy + dz * dz))


@njit(cache=True, inline="always")
def store_inverse(i, xx, xy, xz, yy, yz, zz, moment, by_moment, a_inv, a_trace, singular):
    """Store a_i⁻¹ (the adjugate over the determinant; a_i is symmetric, an outer product of r_ij with itself)
    and the Laplacian normalisation: tr a_i, or with ``by_moment`` the regularised second moment
    m_i = Σ_j V_j (−W'_ij) r_ij³/(r_ij² + η²), as in 2-D. Near singular, det a_i ≤ 10⁻⁶ (tr a_i / 3)³ (the 2-D
    threshold relative to the isotropic tensor of the same trace, now cubed), the uncorrected operator is used
    (a_inv = identity) and ``singular[i]`` is set."""
    cxx = yy * zz - yz * yz
    cxy = xz * yz - xy * zz
    cxz = xy * yz - xz * yy
    cyy = xx * zz - xz * xz
    cyz = xy * xz - xx * yz
    czz = xx * yy - xy * xy
    det = xx * cxx + xy * cxy + xz * cxz
    tr = xx + yy + zz
    norm = moment if by_moment else tr
    a_trace[i] = norm if norm > 0.0 else float(DIM)
    third = tr / 3.0
    if tr > 0.0 and det > SINGULAR_DETERMINANT * third * third * third:
        a_inv[i, 0] = cxx / det
        a_inv[i, 1] = cxy / det
        a_inv[i, 2] = cxz / det
        a_inv[i, 3] = cyy / det
        a_inv[i, 4] = cyz / det
        a_inv[i, 5] = czz / det
        singular[i] = False
    else:
        a_inv[i, 0] = 1.0
        a_inv[i, 1] = 0.0
        a_inv[i, 2] = 0.0
        a_inv[i, 3] = 1.0
        a_inv[i, 4] = 0.0
        a_inv[i, 5] = 1.0
        singular[i] = True


@njit(cache=True, inline="always")
def corrected(a_inv, i, bx, by, bz):
    """(a_iᵀ)⁻¹ b of the corrected gradient (Eq. 13); a_i is symmetric, so this is a_i⁻¹ b."""
    return (a_inv[i, 0] * bx + a_inv[i, 1] * by + a_inv[i, 2] * bz,
            a_inv[i, 1] * bx + a_inv[i, 3] * by + a_inv[i, 4] * bz,
            a_inv[i, 2] * bx + a_inv[i, 4] * by + a_inv[i, 5] * bz)


@njit(cache=True, inline="always")
def laplacian_scale(a_trace_i):
    """The row scale 2d/tr a_i of Eq. (15), d = 3 (``a_trace`` holds m_i instead with the second-moment
    normalisation). Why 2d: for f = |r − r_i|², f_i − f_j = −r_ij², so the pair sum Σ_j V_j F_ij (f_i − f_j) is
    m_i, ≈ −∫ W'(r) r dV = d ∫ W dV = d in d dimensions (tr a_i is the same integral without η²), while
    ∇²|r|² = 2d: the sum times 2 is the Laplacian, and 2d/tr a_i is that factor 2 with the row's own
    quadrature of the integral d in place of d. The 2-D code's 2·DIM/tr a_i is the same expression at d = 2."""
    return 2.0 * DIM / a_trace_i


@njit(cache=True, inline="always")
def wall_extrapolation(xi, yi, zi, xj, yj, zj, wall_axis_j, wall_plane_j, beta_max):
    """Morris-type factor β for a pair (i off the wall, j a wall particle), the 2-D ``sph.operators``' rule with
    a third axis: the wall particle carries u_w − (d_j/d_i)(u_i − u_w), extrapolated through its wall's plane
    (axis ``wall_axis_j``, at ``wall_plane_j``), so that u_i − u_j = β (u_i − u_w) with
    β = min(β_max, 1 + d_j/d_i). β = 1 for any other pair. Walls lie on non-periodic axes, so the raw
    coordinates give the distances."""
    if wall_axis_j < 0:
        return 1.0
    if wall_axis_j == 0:
        di = abs(xi - wall_plane_j)
        dj = abs(xj - wall_plane_j)
    elif wall_axis_j == 1:
        di = abs(yi - wall_plane_j)
        dj = abs(yj - wall_plane_j)
    else:
        di = abs(zi - wall_plane_j)
        dj = abs(zj - wall_plane_j)
    if di <= 0.0:
        return beta_max
    return min(beta_max, 1.0 + dj / di)


@njit(cache=True, inline="always")
def viscous_pair(volume_j, mu_i, mu_j, mu_base, form, lap_k, beta, dx, dy, dz, du, dv, dw, ox, oy, oz):
    """One pair's term of the viscous force of Eq. (14), before the 2d/tr a_i scale, in the form ``form`` (the 2-D
    ``sph.operators.viscous_pair`` with a third axis and Ω a vector; r_ij = (dx, dy, dz), u_ij = (du, dv, dw)).

    ``VISCOUS_LAPLACIAN``: V_j μ_ij F_ij β u_ij, μ_ij the harmonic mean of Eq. (16). ``VISCOUS_STRESS``: the base
    viscosity μ_b in the same form and the excess in the central form (d + 2) V_j (μ_ij − μ_b) F_ij (e_ij·u_ij) e_ij,
    d = 3 (the isotropic fourth moment of e_ij in 3-D is 1/(d(d + 2)) of δδ + δδ + δδ, as 1/8 in 2-D), zero for any
    rigid motion pair by pair. ``VISCOUS_BODY_RELATIVE`` (on the band's pairs, ``pair_form``):
    V_j F_ij [μ_ij β u_ij − (μ_ij − μ_b)(Ω_ij × r_ij)], Ω_ij = (ox, oy, oz) the pair's mean band rate
    (``rigid.band_angular_velocity``), zero excess for fluid and body turning together at Ω_ij. β, the wall
    extrapolation (``wall_extrapolation``; 1 off the walls), enters the velocity differences only."""
    mu_ij = harmonic_mean(mu_i, mu_j)
    c = volume_j * laplacian_coefficient(form, mu_i, mu_j, mu_base) * lap_k * beta
    fx = c * du
    fy = c * dv
    fz = c * dw
    excess = mu_ij - mu_base
    if form == VISCOUS_BODY_RELATIVE:
        if excess > 0.0:
            q = volume_j * excess * lap_k
            fx -= q * (oy * dz - oz * dy)
            fy -= q * (oz * dx - ox * dz)
            fz -= q * (ox * dy - oy * dx)
    elif form == VISCOUS_STRESS:
        if excess > 0.0:
            p = (DIM + 2) * volume_j * excess * lap_k * (dx * du + dy * dv + dz * dw) / (dx * dx + dy * dy + dz * dz)
            fx += p * dx
            fy += p * dy
            fz += p * dz
    return fx, fy, fz
