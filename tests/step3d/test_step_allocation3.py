"""A 3-D step allocates nothing per particle after warm-up, measured as tests/test_step_allocation.py does for
2-D: the memory a step takes (tracemalloc) does not grow with the number of particles, and none of it is kept from
one step to the next. What a step allocates is the sparse-matrix wrappers, the Krylov solvers' scalars and a few
per-body temporaries (numba's allocations inside compiled kernels are not traced; the kernels write into
preallocated arrays)."""

import tracemalloc

import pytest

from .helpers import sphere_solver


def _step_memory(box, viscous):
    solver = sphere_solver(4, box, density_ratio=2.0, reynolds=10.0, viscous=viscous)
    for _ in range(2):
        solver.advance(solver.time_step())
    peaks, kept = [], []
    tracemalloc.start()
    try:
        for _ in range(3):
            base = tracemalloc.get_traced_memory()[0]
            tracemalloc.reset_peak()
            solver.advance(solver.time_step())
            current, peak = tracemalloc.get_traced_memory()
            peaks.append(peak - base)
            kept.append(current - base)
    finally:
        tracemalloc.stop()
    return solver.n, max(peaks), max(kept)


@pytest.mark.parametrize("viscous", ["explicit", "implicit"])
def test_a_3d_step_allocates_nothing_per_particle(viscous):
    n_small, peak_small, kept_small = _step_memory(2.0, viscous)
    n_large, peak_large, kept_large = _step_memory(4.0, viscous)
    print(f"{viscous}: {n_small} particles {peak_small} B per step, {n_large} particles {peak_large} B per step")
    assert n_large > 3 * n_small
    # one float64 array over the extra particles would be 8 (n_large − n_small) bytes
    assert abs(peak_large - peak_small) < 0.1 * 8 * (n_large - n_small)
    assert max(kept_small, kept_large) < 4096  # nothing accumulates from step to step
