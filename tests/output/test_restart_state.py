"""The explicit restart state of the step (each stage's ``STATE``, ``StepSolver.restart_state``): every array a
stage holds is classified, and the checkpoint writes exactly the restart state (bitwise sufficiency is shown
by tests/studies/test_restart.py)."""

from __future__ import annotations

import numpy as np

from isphcli.output import checkpoint as ckpt
from isphcli.simulation import build_setup, run_simulation
from isphcli.step import StepSolver
from tests.validation.runner import load

# overwritten in every step (or time-step choice, or sample) before they are read, by stage
WORK_ARRAYS = {
    "roles": set(),
    "fields": {"psi", "chat", "vol", "a_tr", "a_inv", "singular", "gx_eff", "gy_eff", "mat_data"},
    "positions": {"xs", "ys", "shift_x", "shift_y"},
    "viscous": {"us", "vs", "visc_x", "visc_y", "rhs_u", "rhs_v", "band_omega"},
    "projection": {"div", "rhs", "gpx", "gpy", "psi_star", "rho_star", "kappa", "div_rhs", "p_increment",
                   "u_given_back", "v_given_back", "p_carried"},
    "rigid": {"body_fx", "body_fy", "body_torque", "new_u", "new_v", "new_omega"},
    "contact": {"pair_gaps", "pair_geom", "wall_gaps", "wall_geom", "body_phi", "contact_fx", "contact_fy",
                "contact_torque", "end_pair_gaps", "end_pair_geom", "end_wall_gaps", "end_wall_geom"},
}


def _solver():
    cfg = load("ddd", numerics__resolution=6, numerics__viscous="implicit", output__particle_frames=False)
    return StepSolver(cfg, build_setup(cfg))


def test_every_stage_array_is_state_set_up_or_work():
    solver = _solver()
    assert set(WORK_ARRAYS) == set(StepSolver.STAGES)
    for name in StepSolver.STAGES:
        stage = getattr(solver, name)
        arrays = {k for k, v in vars(stage).items() if isinstance(v, np.ndarray)}
        state, setup, work = set(stage.STATE), set(stage.SETUP), WORK_ARRAYS[name]
        assert not (state & setup) and not (state & work) and not (setup & work), name
        unclassified = arrays - state - setup - work
        assert not unclassified, f"classify these arrays of the {name} stage in its STATE or SETUP: {unclassified}"
        assert not (state | setup) - arrays, name  # no stale names


def test_set_up_arrays_are_rebuilt_identically_from_the_config():
    a, b = _solver(), _solver()
    for name, stage in a.stage_arrays("SETUP").items():
        assert np.array_equal(getattr(stage, name), getattr(b.stage_arrays("SETUP")[name], name)), name


def test_the_checkpoint_holds_the_restart_state_and_nothing_else_of_the_solver(tmp_path):
    cfg = load("ddd", numerics__resolution=6, numerics__viscous="implicit", output__particle_frames=False,
               time__end=3.0, time__interval=0.25, contact__model="lubrication", contact__particle_stiffness=0.1)
    path = tmp_path / "run.ckpt.npz"
    seen = [0]
    record = run_simulation(cfg, checkpoint_path=path, progress=lambda info: seen.__setitem__(0, info.step),
                            progress_interval_s=0.0, should_stop=lambda: seen[0] >= 2)
    assert record.status == "interrupted"
    stored = {k for k in ckpt.load_checkpoint(path).arrays}
    solver = _solver()
    assert stored == set(solver.restart_state())
