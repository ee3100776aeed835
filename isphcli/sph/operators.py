"""The pair-level formulas of the corrected SPH operators (Eqs. 6, 13, 14, 15, 16, 17): what one pair adds to a
sum, and what a row's sums become. Each formula is written here once; the passes over the pairs that use them
are ``sph/pairs.py`` (the operators) and ``sph/assembly.py`` (the matrices of the implicit solves).

Conventions: r_ij = r_i − r_j; ∇_i W_ij = W'(r) r_ij / r; V_j = 1/ψ_j; d = 2.
"""


from numba import njit

from .kernels import cubic_w, quintic_w

DIM = 2
ETA2_FACTOR = 0.01  # η² = 0.01 h² in the Laplacian's denominator (Eq. 15)
SINGULAR_DETERMINANT = 1e-6  # det(a)/(tr a / 2)² below which a_i counts as near singular
# the viscous term's forms (numerics.viscous_form; ``viscous_pair``)
VISCOUS_LAPLACIAN, VISCOUS_STRESS, VISCOUS_BODY_RELATIVE = 0, 1, 2


@njit(cache=True, inline="always")
def density_and_colour_self(colour_i, h):
    """The self terms of ψ_i = Σ_j W_ij (docs/method.md, Kernel and h) and of the two sums of the
    Shepard-normalised colour ĉ_i = Σ_j c_j W^c_ij / Σ_j W^c_ij (Eq. 6): the row's sums start from them."""
    c0 = cubic_w(0.0, h)
    return quintic_w(0.0, h), colour_i * c0, c0


@njit(cache=True, inline="always")
def density_and_colour_pair(r, h, colour_j, psi_sum, colour_sum, weight_sum):
    """The row sums of ``density_and_colour_self`` with neighbour j at distance r added; ĉ_i is then
    ``colour_sum / weight_sum``."""
    wc = cubic_w(r, h)
    return psi_sum + quintic_w(r, h), colour_sum + colour_j * wc, weight_sum + wc


def eta_squared(h: float) -> float:
    """η² of the Laplacian factor (Eq. 15), for the passes' ``eta2`` argument."""
    return ETA2_FACTOR * h * h


@njit(cache=True, inline="always")
def laplacian_factor(dwr_k, r2, eta2):
    """F_ij = r_ij·∇_i W_ij / (r_ij² + η²) = W'(r) r/(r² + η²) of Eq. (15) (≤ 0), from W'(r)/r and r²."""
    return dwr_k * r2 / (r2 + eta2)


@njit(cache=True, inline="always")
def harmonic_mean(a, b):
    """κ_ij = 2 κ_i κ_j / (κ_i + κ_j) (Eq. 16)."""
    return 2.0 * a * b / (a + b)


@njit(cache=True, inline="always")
def add_tensor_terms(axx, axy, ayy, moment, volume_j, dwr_k, lap_k, dx, dy):
    """The row sums of a_i^{αβ} = Σ_j V_j (x_j − x_i)^α ∂W_ij/∂x_i^β (Eq. 17), stored as (xx, xy, yy), and of the
    second moment m_i of ``store_inverse``, with neighbour j's terms added."""
    f = -volume_j * dwr_k
    return axx + f * dx * dx, axy + f * dx * dy, ayy + f * dy * dy, moment - volume_j * lap_k * (dx * dx + dy * dy)


@njit(cache=True, inline="always")
def store_inverse(i, axx, axy, ayy, moment, by_moment, a_inv, a_trace, singular):
    """Store a_i⁻¹ and the Laplacian normalisation trace: tr a_i (Eq. 15 as written) or, with
    ``by_moment``, the regularised second moment m_i = Σ_j V_j (−W'_ij) r_ij³/(r_ij² + η²), for which the
    operator of Eq. (15) returns exactly 2d for f = |r − r_i|² whatever the neighbourhood. a_i is symmetric (an
    outer product of r_ij with itself); where it is near singular the uncorrected operator is used
    (a_inv = identity) and ``singular[i]`` is set."""
    tr = axx + ayy
    det = axx * ayy - axy * axy
    norm = moment if by_moment else tr
    a_trace[i] = norm if norm > 0.0 else float(DIM)
    if tr > 0.0 and det > SINGULAR_DETERMINANT * (0.5 * tr) ** 2:
        a_inv[i, 0] = ayy / det
        a_inv[i, 1] = -axy / det
        a_inv[i, 2] = axx / det
        singular[i] = False
    else:
        a_inv[i, 0] = 1.0
        a_inv[i, 1] = 0.0
        a_inv[i, 2] = 1.0
        singular[i] = True


@njit(cache=True, inline="always")
def corrected(a_inv, i, bx, by):
    """(a_iᵀ)⁻¹ b of the corrected gradient (Eq. 13), a_i⁻¹ stored as (xx, xy, yy)."""
    return a_inv[i, 0] * bx + a_inv[i, 1] * by, a_inv[i, 1] * bx + a_inv[i, 2] * by


@njit(cache=True, inline="always")
def wall_extrapolation(xi, yi, xj, yj, wall_axis_j, wall_plane_j, beta_max):
    """Morris-type factor β for a pair (i off the wall, j a wall particle): the wall particle carries the
    velocity u_w − (d_j/d_i)(u_i − u_w) extrapolated through the no-slip plane, so that
    u_i − u_j = β (u_i − u_w) with β = min(β_max, 1 + d_j/d_i). β = 1 for any other pair."""
    if wall_axis_j < 0:
        return 1.0
    if wall_axis_j == 0:
        di = abs(xi - wall_plane_j)
        dj = abs(xj - wall_plane_j)
    else:
        di = abs(yi - wall_plane_j)
        dj = abs(yj - wall_plane_j)
    if di <= 0.0:
        return beta_max
    return min(beta_max, 1.0 + dj / di)


@njit(cache=True, inline="always")
def pair_form(form, body_i, body_j):
    """The form of one pair's term: the body-relative form takes a pair inside one body (``body_i == body_j ≥ 0``,
    the particles' bodies, −1 for none) in the stress form, whose excess is zero for any rigid motion, the body's
    new rate included; the rotation term, whose Ω is lagged, then acts on the band alone."""
    if form == VISCOUS_BODY_RELATIVE and body_i >= 0 and body_i == body_j:
        return VISCOUS_STRESS
    return form


@njit(cache=True, inline="always")
def laplacian_coefficient(form_ij, kappa_i, kappa_j, kappa_base):
    """The coefficient of a pair's Laplacian-form term in the pair's form ``form_ij`` (``pair_form``): κ_ij of
    Eq. (16), or the base viscosity μ_b in the stress form, which carries the excess in its central part."""
    if form_ij == VISCOUS_STRESS:
        return kappa_base
    return harmonic_mean(kappa_i, kappa_j)


@njit(cache=True, inline="always")
def viscous_pair(volume_j, mu_i, mu_j, mu_base, form, lap_k, beta, dx, dy, du, dv, omega_ij):
    """One pair's term of the viscous force of Eq. (14), before the 2d/tr a_i scale, in the form ``form``.

    ``VISCOUS_LAPLACIAN``: V_j μ_ij F_ij β u_ij. ``VISCOUS_STRESS``, the divergence of τ = μ(∇u + ∇uᵀ) of
    Eq. (3): the base viscosity μ_b = min(μ_f, μ_s) in the same form, and the excess μ_ij − μ_b in the central form
    (d + 2) V_j (μ_ij − μ_b) F_ij (e_ij·u_ij) e_ij, zero for any rigid motion pair by pair (u_ij ⊥ e_ij).
    ``VISCOUS_BODY_RELATIVE``, on the band's pairs (``pair_form``): the Laplacian form with its excess taken on the
    velocity relative to the band's rigid rotation, V_j F_ij [μ_ij β u_ij − (μ_ij − μ_b)(Ω_ij × r_ij)], zero for a
    rigid motion at the body's rate Ω_ij (``omega_ij``, the pair's mean of ``rigid.band_angular_velocity``). β,
    the wall extrapolation, enters the velocity differences only (docs/method.md, **Viscous term**)."""
    mu_ij = harmonic_mean(mu_i, mu_j)
    c = volume_j * laplacian_coefficient(form, mu_i, mu_j, mu_base) * lap_k * beta
    fx = c * du
    fy = c * dv
    excess = mu_ij - mu_base
    if form == VISCOUS_BODY_RELATIVE:
        if excess > 0.0:
            q = volume_j * excess * lap_k * omega_ij
            fx += q * dy
            fy -= q * dx
    elif form == VISCOUS_STRESS:
        if excess > 0.0:
            p = (DIM + 2) * volume_j * excess * lap_k * (dx * du + dy * dv) / (dx * dx + dy * dy)
            fx += p * dx
            fy += p * dy
    return fx, fy
