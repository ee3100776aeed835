"""Exact solutions of the analytic validation cases (CASES.md §A)."""

import numpy as np


def poiseuille(y, t, re=1.0, terms=200):
    n = np.arange(terms)[:, None]
    k = 2 * n + 1
    series = np.sum(32.0 / (np.pi ** 3 * k ** 3) * np.sin(k * np.pi * y[None, :]) * np.exp(-k ** 2 * np.pi ** 2 * t / re), axis=0)
    return 4 * y * (1 - y) - series


def couette(y, t, re=1.0, terms=400):
    if t <= 0:
        return np.where(y >= 1, 1.0, 0.0)
    n = np.arange(1, terms + 1)[:, None]
    series = np.sum(2.0 * (-1.0) ** n / (n * np.pi) * np.sin(n * np.pi * y[None, :]) * np.exp(-n ** 2 * np.pi ** 2 * t / re), axis=0)
    return y + series


def relative_l2(numeric, exact):
    return float(np.sqrt(np.sum((numeric - exact) ** 2) / np.sum(exact ** 2)))
