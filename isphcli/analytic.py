"""Exact solutions of the analytic validation cases, and the error measures that compare a run with them.

Plane Poiseuille and Couette start-up flows between walls at y = 0 and y = 1 (docs/method.md and the
configs ``configs/poiseuille.yaml``, ``configs/couette.yaml``), as Fourier series in y; used by the
validation tests and by ``benchmarks/analytic_convergence.py``. The decaying Beltrami (ABC) flow on a triply
periodic cube, the 3-D step's time-dependent check (tests/step3d/test_beltrami.py). Only numpy: no solver needed.
"""

from __future__ import annotations

import numpy as np


def poiseuille(y, t, re=1.0, terms=200):
    """u(y, t) of the start-up of plane Poiseuille flow (unit driving force, steady profile 4y(1 − y))."""
    n = np.arange(terms)[:, None]
    k = 2 * n + 1
    series = np.sum(32.0 / (np.pi ** 3 * k ** 3) * np.sin(k * np.pi * y[None, :])
                    * np.exp(-k ** 2 * np.pi ** 2 * t / re), axis=0)
    return 4 * y * (1 - y) - series


def couette(y, t, re=1.0, terms=400):
    """u(y, t) of the start-up of plane Couette flow (top wall at unit speed from t = 0)."""
    if t <= 0:
        return np.where(y >= 1, 1.0, 0.0)
    n = np.arange(1, terms + 1)[:, None]
    series = np.sum(2.0 * (-1.0) ** n / (n * np.pi) * np.sin(n * np.pi * y[None, :])
                    * np.exp(-n ** 2 * np.pi ** 2 * t / re), axis=0)
    return y + series


def beltrami(x, y, z, t, k, re=1.0):
    """The ABC flow with A = B = C = 1, u = (sin kz + cos ky, sin kx + cos kz, sin ky + cos kx) e^{−k²t/Re}
    (ρ = μ = 1, ν = 1/Re): ∇·u = 0 and ∇×u = k u, so u × (∇×u) = 0, the advection term is the gradient
    ∇(|u|²/2) that the pressure of ``beltrami_pressure`` balances, and ν∇²u = −νk² u decays each mode at the same
    rate (Dombre et al., J. Fluid Mech. 167 (1986), for the steady Euler flow). Returns (u, v, w)."""
    decay = np.exp(-k * k * t / re)
    return ((np.sin(k * z) + np.cos(k * y)) * decay, (np.sin(k * x) + np.cos(k * z)) * decay,
            (np.sin(k * y) + np.cos(k * x)) * decay)


def beltrami_advection(x, y, z, t, k, re=1.0):
    """(u·∇)u of ``beltrami`` from its velocity gradient, term by term (not from the identity it satisfies)."""
    u, v, w = beltrami(x, y, z, t, k, re)
    decay = np.exp(-k * k * t / re)
    ux_y, ux_z = -k * np.sin(k * y) * decay, k * np.cos(k * z) * decay
    uy_x, uy_z = k * np.cos(k * x) * decay, -k * np.sin(k * z) * decay
    uz_x, uz_y = -k * np.sin(k * x) * decay, k * np.cos(k * y) * decay
    return v * ux_y + w * ux_z, u * uy_x + w * uy_z, u * uz_x + v * uz_y


def beltrami_pressure(x, y, z, t, k, re=1.0):
    """p = −|u|²/2 of ``beltrami`` (ρ = 1), up to a constant: ∇p = −(u·∇)u, the Bernoulli pressure of a
    Beltrami field."""
    u, v, w = beltrami(x, y, z, t, k, re)
    return -0.5 * (u * u + v * v + w * w)


def relative_l2(numeric, exact):
    """‖numeric − exact‖₂ / ‖exact‖₂."""
    return float(np.sqrt(np.sum((numeric - exact) ** 2) / np.sum(exact ** 2)))


def observed_order(errors, resolutions):
    """Order p between successive resolutions: ln(e_i / e_{i+1}) / ln(n_{i+1} / n_i)."""
    return [float(np.log(errors[i] / errors[i + 1]) / np.log(resolutions[i + 1] / resolutions[i]))
            for i in range(len(errors) - 1)]


def frame_at(record, t):
    """Index of the particle frame of ``record`` at time ``t`` (which must be one of its frame times)."""
    k = int(np.argmin(np.abs(np.asarray(record.frame_time) - t)))
    assert abs(record.frame_time[k] - t) < 1e-9, (record.frame_time[k], t)
    return k
