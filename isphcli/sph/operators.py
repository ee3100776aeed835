"""Number density and the corrected SPH operators (Eqs. 13, 14, 15, 16, 17): the pair formulas the time step
uses through ``sph/pair_cache.py`` (``laplacian_pair_factor``, ``harmonic_mean``, ``wall_extrapolation``,
``viscous_pair``), and the direct forms that evaluate the kernel pair by pair at any positions, for the set-up
(ψ⁰), the diagnostics and the pictures (number density, correction tensor, gradient, divergence). The direct
Laplacian, viscous force and matrix are test oracles in ``tests/sph/direct_operators.py``.

The direct forms take positions ``x, y``, the periodic ``box`` tuple and the CSR neighbour list
``start, index`` (self excluded, Verlet skin included: pairs beyond 3h contribute nothing).
Vectors are returned through ``out`` arrays so that the time loop allocates nothing.

Conventions: r_ij = r_i − r_j; ∇_i W_ij = W'(r) r_ij / r; V_j = 1/ψ_j; d = 2.
"""


from numba import njit, prange

from .kernels import cubic_w, quintic_dwdr, quintic_w
from .neighbors import separation

DIM = 2
ETA2_FACTOR = 0.01  # η² = 0.01 h² in the Laplacian's denominator (Eq. 15)
SINGULAR_DETERMINANT = 1e-6  # det(a)/(tr a / 2)² below which a_i counts as near singular
# the viscous term's forms (numerics.viscous_form; ``viscous_pair``)
VISCOUS_LAPLACIAN, VISCOUS_STRESS, VISCOUS_BODY_RELATIVE = 0, 1, 2


@njit(cache=True, parallel=True)
def number_density_and_colour(x, y, box, start, index, h, colour, psi, colour_smoothed):
    """ψ_i = Σ_j W_ij with the self term (docs/method.md, Kernel and h), and ĉ_i, the Shepard-normalised colour
    (Eq. 6)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    w0 = quintic_w(0.0, h)
    c0 = cubic_w(0.0, h)
    for i in prange(x.shape[0]):
        s = w0
        num = colour[i] * c0
        den = c0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx, dy, r = separation(x, y, i, j, len_x, len_y, per_x, per_y)
            s += quintic_w(r, h)
            wc = cubic_w(r, h)
            num += colour[j] * wc
            den += wc
        psi[i] = s
        colour_smoothed[i] = num / den


@njit(cache=True, inline="always")
def laplacian_pair_factor(r, h):
    """F_ij = r_ij·∇_i W_ij / (r_ij² + η²) of Eq. (15) (≤ 0)."""
    return quintic_dwdr(r, h) * r / (r * r + ETA2_FACTOR * h * h)


@njit(cache=True, inline="always")
def harmonic_mean(a, b):
    """κ_ij = 2 κ_i κ_j / (κ_i + κ_j) (Eq. 16)."""
    return 2.0 * a * b / (a + b)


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
def viscous_pair(volume_j, mu_i, mu_j, mu_base, form, lap_k, beta, dx, dy, du, dv, omega_ij):
    """One pair's term of the viscous force, before the 2d/tr a_i scale, in the form ``form``.

    ``VISCOUS_LAPLACIAN`` (Eq. 14): V_j μ_ij F_ij β u_ij. ``VISCOUS_STRESS``, the divergence of τ = μ(∇u + ∇uᵀ) of
    Eq. (3): the base viscosity μ_b = min(μ_f, μ_s) in the same form, and the excess μ_ij − μ_b in the central form
    (d + 2) V_j (μ_ij − μ_b) F_ij (e_ij·u_ij) e_ij, zero for any rigid motion pair by pair (u_ij ⊥ e_ij).
    ``VISCOUS_BODY_RELATIVE``, on the band's pairs (``pair_form``): the Laplacian form with its excess taken on the
    velocity relative to the band's rigid rotation, V_j F_ij [μ_ij β u_ij − (μ_ij − μ_b)(Ω_ij × r_ij)], zero for a
    rigid motion at the body's rate Ω_ij (``omega_ij``, the pair's mean of ``rigid.band_angular_velocity``). β,
    the wall extrapolation, enters the velocity differences only (docs/method.md, **Viscous term**)."""
    mu_ij = harmonic_mean(mu_i, mu_j)
    if form != VISCOUS_STRESS:
        c = volume_j * mu_ij * lap_k * beta
        fx = c * du
        fy = c * dv
        if form == VISCOUS_BODY_RELATIVE:
            excess = mu_ij - mu_base
            if excess > 0.0:
                q = volume_j * excess * lap_k * omega_ij
                fx += q * dy
                fy -= q * dx
        return fx, fy
    c = volume_j * mu_base * lap_k * beta
    fx = c * du
    fy = c * dv
    excess = mu_ij - mu_base
    if excess > 0.0:
        p = (DIM + 2) * volume_j * excess * lap_k * (dx * du + dy * dv) / (dx * dx + dy * dy)
        fx += p * dx
        fy += p * dy
    return fx, fy


@njit(cache=True, inline="always")
def _store_inverse(i, axx, axy, ayy, moment, by_moment, a_inv, a_trace, singular):
    """Store a_i⁻¹ and the Laplacian normalisation trace: tr a_i (Eq. 15 as written) or, with
    ``by_moment``, the regularised second moment m_i = Σ_j V_j (−W'_ij) r_ij³/(r_ij² + η²), for which the
    operator of Eq. (15) returns exactly 2d for f = |r − r_i|² whatever the neighbourhood."""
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


@njit(cache=True, parallel=True)
def correction_tensor(x, y, box, start, index, h, volume, by_moment, a_inv, a_trace, singular):
    """Inverse of a_i^{αβ} = Σ_j V_j (x_j − x_i)^α ∂W_ij/∂x_i^β (Eq. 17), stored as (xx, xy, yy).

    a_i is symmetric (an outer product of r_ij with itself). Where it is near singular the
    uncorrected operator is used (a_inv = identity) and ``singular[i]`` is set.
    """
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        axx = 0.0
        axy = 0.0
        ayy = 0.0
        moment = 0.0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx, dy, r = separation(x, y, i, j, len_x, len_y, per_x, per_y)
            if r <= 0.0:
                continue
            f = -volume[j] * quintic_dwdr(r, h) / r
            axx += f * dx * dx
            axy += f * dx * dy
            ayy += f * dy * dy
            moment += f * r ** 4 / (r * r + ETA2_FACTOR * h * h)
        _store_inverse(i, axx, axy, ayy, moment, by_moment, a_inv, a_trace, singular)


@njit(cache=True, parallel=True)
def gradient(x, y, box, start, index, h, volume, a_inv, f, grad_x, grad_y):
    """Corrected gradient ∇f_i = (a_iᵀ)⁻¹ Σ_j V_j (f_j − f_i) ∇_i W_ij (Eq. 13)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        bx = 0.0
        by = 0.0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx, dy, r = separation(x, y, i, j, len_x, len_y, per_x, per_y)
            if r <= 0.0:
                continue
            c = volume[j] * (f[j] - f[i]) * quintic_dwdr(r, h) / r
            bx += c * dx
            by += c * dy
        grad_x[i] = a_inv[i, 0] * bx + a_inv[i, 1] * by
        grad_y[i] = a_inv[i, 1] * bx + a_inv[i, 2] * by


@njit(cache=True, parallel=True)
def divergence(x, y, box, start, index, h, volume, a_inv, u, v, div):
    """Corrected divergence ∇·u_i = tr(B_i a_i⁻¹), B_i^{αβ} = Σ_j V_j (u_j − u_i)^α ∂W_ij/∂x_i^β (Eq. 13)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        bxx = 0.0
        bxy = 0.0
        byx = 0.0
        byy = 0.0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx, dy, r = separation(x, y, i, j, len_x, len_y, per_x, per_y)
            if r <= 0.0:
                continue
            c = volume[j] * quintic_dwdr(r, h) / r
            du = c * (u[j] - u[i])
            dv = c * (v[j] - v[i])
            bxx += du * dx
            bxy += du * dy
            byx += dv * dx
            byy += dv * dy
        div[i] = bxx * a_inv[i, 0] + bxy * a_inv[i, 1] + byx * a_inv[i, 1] + byy * a_inv[i, 2]
