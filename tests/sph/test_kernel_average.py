"""The kernel average S f = Σ V_j f_j W_ij / Σ V_j W_ij (isphcli/sph/pairs.py::kernel_average), and the filter
p − (I − S)² p that numerics.carried_pressure 'filtered' carries (docs/method.md, Carried pressure): it keeps a smooth
field and drops the part of a field that is rough on the particle scale."""

import numpy as np
import pytest


def _ops(make_lattice, make_operators, n=40, jitter=0.2, periodic=False):
    dx = 1.0 / n
    h = 1.33 * dx
    x, y = make_lattice(n, dx, jitter=jitter, periodic=periodic)
    return make_operators(x, y, h, 1.0, periodic=periodic), h, dx


def _filtered(ops, f):
    rough = f.copy()
    for _ in range(2):
        rough = rough - ops.kernel_average(rough)
    return f - rough


def test_the_kernel_average_keeps_a_constant_everywhere(make_lattice, make_operators):
    ops, _, _ = _ops(make_lattice, make_operators)
    assert np.max(np.abs(ops.kernel_average(np.full(ops.n, 2.5)) - 2.5)) < 1e-13


def test_the_kernel_average_keeps_a_linear_field_where_the_support_is_full_and_symmetric(make_lattice,
                                                                                       make_operators):
    ops, h, dx = _ops(make_lattice, make_operators, jitter=0.0)
    f = 1.5 * ops.x - 0.75 * ops.y + 0.2
    # the neighbours' own supports full too, so that their volumes 1/ψ_j are the lattice's
    inner = np.minimum.reduce([ops.x, ops.y, 1 - ops.x, 1 - ops.y]) > 6 * h + dx
    assert np.max(np.abs(ops.kernel_average(f) - f)[inner]) < 1e-13
    # at the patch's edge the one-sided support shifts the average by a fraction of the spacing's gradient
    assert np.max(np.abs(ops.kernel_average(f) - f)[~inner]) > 0.1 * dx


@pytest.mark.parametrize("jitter", [0.0, 0.2])
def test_the_filter_keeps_a_smooth_field_and_drops_a_checkerboard(make_lattice, make_operators, jitter):
    ops, _, _ = _ops(make_lattice, make_operators, n=32, jitter=jitter, periodic=True)
    smooth = np.sin(2 * np.pi * ops.x) * np.cos(2 * np.pi * ops.y)
    i = np.floor(ops.x * 32).astype(int)
    j = np.floor(ops.y * 32).astype(int)
    checkerboard = np.where((i + j) % 2 == 0, 1.0, -1.0)
    kept = _filtered(ops, smooth)
    once = ops.kernel_average(smooth)
    # measured: 1.04e-3 (lattice) and 1.10e-2 (jittered) of the amplitude for a mode 32 spacings long, against
    # 0.032 and 0.035 for one average
    assert np.max(np.abs(kept - smooth)) < (1.65e-2 if jitter else 1.6e-3)
    assert np.max(np.abs(kept - smooth)) < 0.35 * np.max(np.abs(once - smooth))
    # measured: rms 6.3e-5 (lattice) and 0.059 (jittered, where the average no longer cancels it) of the amplitude
    assert np.sqrt(np.mean(_filtered(ops, checkerboard) ** 2)) < (0.09 if jitter else 1e-4)
