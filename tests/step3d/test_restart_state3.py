"""The 3-D step's stages declare their restart state as the 2-D ones do (tests/output/test_restart_state.py): every
array a stage holds is STATE, SETUP or work; the set-up arrays are rebuilt identically; and a fresh solver given
the restart state (``output.checkpoint.restore_solver``, the 2-D restart's own) continues bitwise. The 3-D step
runs the 2-D step's stages under the same names, in the same order."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from isphcli.output import checkpoint as ckpt
from isphcli.simulation import build_setup
from isphcli.step import StepSolver
from isphcli.step.space3d import StepSolver3
from tests.validation.runner import load

from .helpers import sphere_solver
from .test_near_contact3 import dropped_sphere

# overwritten in every step (or time-step choice) before they are read, by stage
WORK_ARRAYS = {
    "roles": set(),
    "fields": {"psi", "chat", "vol", "a_tr", "a_inv", "singular", "gx_eff", "gy_eff", "gz_eff", "mat_data"},
    "positions": {"xs", "ys", "zs", "shift_x", "shift_y", "shift_z", "ref_star", "q_star"},
    "viscous": {"us", "vs", "ws", "visc_x", "visc_y", "visc_z", "rhs_u", "rhs_v", "rhs_w", "band_omega"},
    "projection": {"div", "rhs", "gpx", "gpy", "gpz", "psi_star", "rho_star", "kappa"},
    "rigid": {"body_force", "body_torque", "new_velocity", "new_omega", "omega_mean"},
    "contact": {"wall_gaps", "end_wall_gaps", "contact_force"},
}


def _solver():
    return sphere_solver(4, 2.5, density_ratio=2.0, reynolds=10.0)


def test_every_stage_array_is_state_set_up_or_work():
    solver = _solver()
    assert StepSolver3.STAGES == StepSolver.STAGES and set(WORK_ARRAYS) == set(StepSolver3.STAGES)
    for name in StepSolver3.STAGES:
        stage = getattr(solver, name)
        arrays = {k for k, v in vars(stage).items() if isinstance(v, np.ndarray)}
        state, setup, work = set(stage.STATE), set(stage.SETUP), WORK_ARRAYS[name]
        assert not (state & setup) and not (state & work) and not (setup & work), name
        unclassified = arrays - state - setup - work
        assert not unclassified, f"classify these arrays of the {name} stage in its STATE or SETUP: {unclassified}"
        assert not (state | setup) - arrays, name


def test_set_up_arrays_are_rebuilt_identically():
    a, b = _solver(), _solver()
    for name, stage in a.stage_arrays("SETUP").items():
        assert np.array_equal(getattr(stage, name), getattr(b.stage_arrays("SETUP")[name], name)), name


@pytest.mark.parametrize("make, steps", [(_solver, 4), (dropped_sphere, 10)], ids=["free", "landing"])
def test_a_restored_solver_continues_bitwise(make, steps):
    """``steps`` steps, the restart state and the linear solvers' state copied into a fresh solver, then three
    more steps of each: every array of the restart state is bitwise equal. 'landing': a sphere near the bottom
    with lubrication, wall repulsion and the no-overlap constraint, restarted as the contact acts."""
    run = make()
    for _ in range(steps):
        run.advance(run.time_step())
    stored = SimpleNamespace(
        arrays={k: np.array(v) for k, v in run.restart_state().items()},
        scalars={"solver": run.statistics(), "nl": {"builds": run.nl.builds}},
        solver_state={name: s.checkpoint_state() for name, s in run.linear_solvers().items()},
        loop=SimpleNamespace(timer_totals={}))
    restored = make()
    ckpt.restore_solver(restored, stored)
    for _ in range(3):
        for solver in (run, restored):
            solver.advance(solver.time_step())
    a, b = run.restart_state(), restored.restart_state()
    assert a.keys() == b.keys()
    for key in a:
        assert np.array_equal(a[key], b[key]), key
    assert np.any(run.bodies.velocity != 0.0)
    if make is dropped_sphere:
        assert 0 < stored.arrays["solver.contact_steps"][0] < run.contact.contact_steps[0]


def test_the_3d_step_runs_the_2d_steps_phases_in_the_same_order():
    """The phases each step times (``PhaseTimer``, in the order first started) are the 2-D step's."""
    config = load("ddd", numerics__resolution=6, numerics__viscous="implicit", output__particle_frames=False)
    plane = StepSolver(config, build_setup(config))
    plane.advance(plane.time_step())
    space = _solver()
    space.advance(space.time_step())
    assert list(space.timer.totals) == list(plane.timer.totals)
