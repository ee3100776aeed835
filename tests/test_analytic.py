"""The exact solutions of isphcli/analytic.py satisfy their equations, checked by central differences: the
decaying Beltrami flow is divergence-free, its own curl up to k, and with its pressure a solution of the
Navier–Stokes equations."""

import numpy as np

from isphcli import analytic


def test_the_decaying_beltrami_flow_solves_the_navier_stokes_equations():
    """At 50 random points, k = 2π, Re = 3, t = 0.01, by central differences of step δ = 10⁻⁴ (error δ²k³ ≈ 2.5e-6
    of the terms' size k|u| ≈ 6..25, and round-off 10⁻¹⁶/δ): ∇·u = 0, ∇×u = k u, (u·∇)u = ∇(|u|²/2), and
    ∂u/∂t + (u·∇)u = −∇p + ∇²u/Re, each to 10⁻⁶ of k|u|max."""
    rng = np.random.default_rng(2)
    x, y, z = rng.uniform(0.0, 1.0, (3, 50))
    k, re, t, d = 2 * np.pi, 3.0, 0.01, 1e-4

    def field(f, *shift):
        return np.array(f(x + shift[0], y + shift[1], z + shift[2], t + shift[3], k, re))

    def partial(f, axis):
        step = np.zeros(4)
        step[axis] = d
        return (field(f, *step) - field(f, *(-step))) / (2 * d)

    def laplacian(f):
        step = np.zeros(4)
        total = -6.0 * field(f, *step)
        for axis in range(3):
            step[:] = 0.0
            step[axis] = d
            total += field(f, *step) + field(f, *(-step))
        return total / (d * d)

    u = field(analytic.beltrami, 0, 0, 0, 0)
    grad = [partial(analytic.beltrami, a) for a in range(3)]  # grad[a][c] = ∂u_c/∂x_a
    scale = k * np.abs(u).max()
    assert np.abs(grad[0][0] + grad[1][1] + grad[2][2]).max() < 1e-6 * scale
    curl = np.array([grad[1][2] - grad[2][1], grad[2][0] - grad[0][2], grad[0][1] - grad[1][0]])
    assert np.abs(curl - k * u).max() < 1e-6 * scale
    advection = field(analytic.beltrami_advection, 0, 0, 0, 0)
    assert np.abs(advection - sum(u[a] * grad[a] for a in range(3))).max() < 1e-6 * scale * np.abs(u).max()
    pressure_gradient = np.array([partial(analytic.beltrami_pressure, a) for a in range(3)])
    assert np.abs(advection + pressure_gradient).max() < 1e-6 * scale * np.abs(u).max()
    # Re = 3 and k = 2π: the viscous term's δ²-error is (δk)²/12 of k²|u| ≈ 1e-7 of it, its round-off 1e-8/δ²
    # ≈ 1e-8 of |u|
    residual = partial(analytic.beltrami, 3) + advection + pressure_gradient - laplacian(analytic.beltrami) / re
    print(f"residual {np.abs(residual).max() / (k * k * np.abs(u).max() / re):.2e} of k²|u|/Re")
    assert np.abs(residual).max() < 1e-6 * k * k * np.abs(u).max() / re
