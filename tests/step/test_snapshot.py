"""The step's diagnostics come from ``StepSolver.snapshot``, which leaves the step's state as it was: a run that
samples after every step computes bitwise the same as one that never samples, and the snapshot's gap minima
include the present gaps without changing the running minima."""

from __future__ import annotations

import numpy as np

from isphcli.simulation import build_setup
from isphcli.step import StepSolver
from tests.validation.runner import load


def _solver():
    cfg = load("ddd", numerics__resolution=6, numerics__viscous="implicit", output__particle_frames=False)
    return StepSolver(cfg, build_setup(cfg))


def test_sampling_after_every_step_changes_nothing():
    sampled, plain = _solver(), _solver()
    for _ in range(6):
        for solver in (sampled, plain):
            solver.advance(solver.time_step())
        sampled.snapshot()
    a, b = sampled.restart_state(), plain.restart_state()
    assert a.keys() == b.keys()
    for key in a:
        assert np.array_equal(a[key], b[key]), key


def test_the_snapshot_copies_and_leaves_the_gap_window_alone():
    solver = _solver()
    solver.advance(solver.time_step())
    running = solver.contact.body_gap_min.copy()
    snap = solver.snapshot()
    assert np.array_equal(solver.contact.body_gap_min, running)
    assert np.all(snap.body_gap <= np.where(np.isfinite(running), running, np.inf))
    snap.body_fx[:] = np.nan  # a copy: the step's own forces are untouched
    assert np.all(np.isfinite(solver.rigid.body_fx))
    assert snap.pressure_iterations == solver.projection.iterations > 0
