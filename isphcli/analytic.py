"""Exact solutions of the analytic validation cases, and the error measures that compare a run with them.

Plane Poiseuille and Couette start-up flows between walls at y = 0 and y = 1 (docs/method.md and the
configs ``configs/poiseuille.yaml``, ``configs/couette.yaml``), as Fourier series in y; used by the
validation tests and by ``benchmarks/analytic_convergence.py``. Only numpy: no solver needed.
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
