"""Reading a stored series at one time, for the benchmark columns."""

from __future__ import annotations

import math

import numpy as np


def sample_at(t: np.ndarray, f: np.ndarray, when: float) -> float:
    """f at ``when`` (linear between samples); NaN outside the samples, with 1e-9 of slack for the round-off that
    a run's sample times carry."""
    if t.size == 0 or when > t[-1] + 1e-9 or when < t[0] - 1e-9:
        return math.nan
    return float(np.interp(when, t, f))
