"""Checkpoint and restart: N steps equal N/2 steps, a checkpoint, a restart and N/2 more, bitwise."""

from __future__ import annotations

import numpy as np
import pytest

from isphcli.output import checkpoint as ckpt
from isphcli.simulation import run_simulation
from tests.validation.runner import load

SERIES = ("time", "body_x", "body_y", "body_u", "body_v", "body_omega", "body_theta", "dt", "pressure_iterations",
          "pressure_residual", "viscous_iterations", "kinetic_energy", "max_divergence", "frame_time", "particle_x",
          "particle_y", "particle_u", "particle_v", "particle_p")


def _config():
    return load("sdd", numerics__resolution=8, numerics__viscous="implicit", time__end=0.4, time__interval=0.05,
                output__particle_frames=True, time__frame_interval=0.2)


def test_restart_is_bitwise_equal_to_an_uninterrupted_run(tmp_path):
    cfg = _config()
    full = run_simulation(cfg)
    assert full.status == "completed"
    n = full.steps
    seen = [0]
    path = tmp_path / "half.ckpt.npz"
    first = run_simulation(cfg, checkpoint_path=path, progress=lambda info: seen.__setitem__(0, info.step),
                           progress_interval_s=0.0, should_stop=lambda: seen[0] >= n // 2)
    assert first.status == "interrupted" and first.steps == n // 2 and path.exists()
    resumed = run_simulation(cfg, resume_from=path)
    assert resumed.status == "completed" and resumed.steps == n
    assert resumed.attrs["restarts"] == 1
    for name in SERIES:
        a, b = np.asarray(getattr(full, name)), np.asarray(getattr(resumed, name))
        assert a.shape == b.shape and np.array_equal(a, b), name


def test_checkpoint_of_another_config_or_a_damaged_file_is_refused(tmp_path):
    cfg = _config()
    path = tmp_path / "c.ckpt.npz"
    record = run_simulation(cfg.model_copy(update={"time": cfg.time.model_copy(update={"max_steps": 1})}))
    from isphcli.cases.builders import build
    from isphcli.step import StepSolver

    solver = StepSolver(cfg, build(cfg))
    ckpt.save_checkpoint(solver, 0.0, 0, record, path, config_yaml=ckpt.resolved_text(cfg),
                         config_hash=ckpt.state_hash(cfg))
    state = ckpt.load_checkpoint(path)
    assert len(state.record.time) == len(record.time) and state.loop.next_sample == pytest.approx(0.05)
    other = cfg.model_copy(update={"numerics": cfg.numerics.model_copy(update={"viscosity_ratio": 3.0})})
    with pytest.raises(ckpt.CheckpointError, match="another config"):
        ckpt.check_matches(state, other, path)
    moved = cfg.model_copy(update={"output": cfg.output.model_copy(update={"path": "elsewhere.nc"})})
    ckpt.check_matches(state, moved, path)  # where the run file goes does not matter
    damaged = tmp_path / "damaged.ckpt.npz"
    damaged.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    with pytest.raises(ckpt.CheckpointError, match="damaged.ckpt.npz"):
        ckpt.load_checkpoint(damaged)
    assert ckpt.checkpoint_path_for(tmp_path / "run.nc") == tmp_path / "run.ckpt.npz"
    assert ckpt.run_path_for(tmp_path / "run.ckpt.npz") == tmp_path / "run.nc"
