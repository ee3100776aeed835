"""A time step allocates nothing per particle after warm-up: the memory a step takes (traced by tracemalloc)
does not grow with the number of particles, and none of it is kept from one step to the next.

(numba's own allocations inside compiled kernels are not traced; the kernels write into preallocated
arrays. What a step still allocates, the sparse-matrix wrappers and the stiff block's LU factors, is sized
by the body, not by the fluid.)"""

import tracemalloc

import numpy as np
import pytest

from isphcli.cases.builders import build
from isphcli.step import StepSolver
from tests.validation.runner import load


def _step_memory(viscous, width, height, form="stress", **more):
    cfg = load("sdd", numerics__resolution=8, numerics__viscous=viscous, domain__width=width, domain__height=height,
               numerics__viscous_form=form, **more,
               bodies__0__center=[width / 2, height * 2 / 3], output__particle_frames=False)
    solver = StepSolver(cfg, build(cfg))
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


@pytest.mark.parametrize("viscous, form", [("explicit", "stress"), ("implicit", "stress"),
                                           ("implicit", "body_relative")])
def test_a_step_allocates_nothing_per_particle(viscous, form):
    n_small, peak_small, kept_small = _step_memory(viscous, 4.0, 8.0, form)
    n_large, peak_large, kept_large = _step_memory(viscous, 8.0, 16.0, form)
    print(f"{viscous}: {n_small} particles {peak_small} B per step, {n_large} particles {peak_large} B per step")
    assert n_large > 3 * n_small
    # one float64 array over the extra particles would be 8 (n_large − n_small) bytes
    assert abs(peak_large - peak_small) < 0.1 * 8 * (n_large - n_small)
    assert max(kept_small, kept_large) < 4096  # nothing accumulates from step to step


def test_a_step_with_the_filtered_carried_pressure_allocates_nothing_per_particle():
    more = dict(numerics__pressure_projection="incremental", numerics__carried_pressure="filtered")
    n_small, peak_small, kept_small = _step_memory("implicit", 4.0, 8.0, **more)
    n_large, peak_large, kept_large = _step_memory("implicit", 8.0, 16.0, **more)
    assert n_large > 3 * n_small
    assert abs(peak_large - peak_small) < 0.1 * 8 * (n_large - n_small)
    assert max(kept_small, kept_large) < 4096


def test_the_pressure_set_up_runs_without_the_kernel_gradients(monkeypatch):
    """The AMG set-up, the step's memory peak, runs with W'/r released: the traced peak of the first pressure solve
    is lower by about that array (8 bytes per cached pair) than with it held, and the step is bitwise the same."""
    from isphcli.sph.pairs import PairCache

    def first_step(release):
        if not release:
            monkeypatch.setattr(PairCache, "release_kernel_gradients", lambda self: None)
        cfg = load("sdd", numerics__resolution=8, numerics__viscous="implicit", output__particle_frames=False)
        tracemalloc.start()  # before the solver, so that its arrays are traced too
        try:
            solver = StepSolver(cfg, build(cfg))
            solve = solver.projection.solver.solve
            peaks = []

            def traced_solve(*args):
                tracemalloc.reset_peak()
                out = solve(*args)
                peaks.append(tracemalloc.get_traced_memory()[1])
                return out

            solver.projection.solver.solve = traced_solve
            solver.advance(solver.time_step())
        finally:
            tracemalloc.stop()
            monkeypatch.undo()
        assert solver.projection.solver.setups == 1
        return peaks[0], solver.pairs.capacity, solver.particles.u.copy(), solver.particles.p.copy()

    first_step(release=True)  # compiles every kernel of both paths outside the comparison
    held_peak, capacity, u_held, p_held = first_step(release=False)
    freed_peak, _, u_freed, p_freed = first_step(release=True)
    assert np.array_equal(u_held, u_freed) and np.array_equal(p_held, p_freed)
    assert held_peak - freed_peak > 0.8 * 8 * capacity


def test_the_step_matrices_hold_values_only_and_the_pair_cache_the_support():
    """The pair cache is packed to the support (an eighth of headroom at most) and the step's matrices take their
    column indices and row pointers from it (docs/method.md, Memory)."""
    cfg = load("sdd", numerics__resolution=8, numerics__viscous="implicit", output__particle_frames=False)
    solver = StepSolver(cfg, build(cfg))
    solver.advance(solver.time_step())
    C = solver.pairs
    assert C.nnz == C.pairs + solver.n <= C.capacity <= C.nnz + C.nnz // 8 + 16
    assert C.capacity < 0.9 * (solver.nl.pairs + solver.n)  # the skin's pairs are not held
    G = solver.fields.matrix(solver.projection.kappa, solver.positions.xs, solver.positions.ys)
    assert np.shares_memory(G.indices, C.neighbour) and np.shares_memory(G.indptr, C.indptr)
    assert np.shares_memory(G.data, solver.fields.mat_data)
