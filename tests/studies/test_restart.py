"""Checkpoint and restart: N steps equal N/2 steps, a checkpoint, a restart and N/2 more, bitwise."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from isphcli.config.models import BodyMass
from isphcli.output import checkpoint as ckpt
from isphcli.simulation import run_simulation
from tests.validation.runner import load

ROOT = Path(__file__).resolve().parents[2]

SERIES = ("time", "body_x", "body_y", "body_u", "body_v", "body_omega", "body_theta", "body_contact_fx",
          "body_contact_fy", "body_gap", "body_wall_gap", "contact_steps", "dt", "pressure_iterations",
          "pressure_residual", "viscous_iterations", "kinetic_energy", "max_divergence", "mean_divergence",
          "frame_time", "particle_x",
          "particle_y", "particle_u", "particle_v", "particle_p")


def _config():
    return load("sdd", numerics__resolution=8, numerics__viscous="implicit", time__end=0.4, time__interval=0.05,
                output__particle_frames=True, time__frame_interval=0.2)


def _touching_discs():
    # two discs 0.2 D apart, inside the repulsion's range (1.5 Δx = 0.25) and the lubrication cut-off (0.3), with
    # the explicit predictor: the contact state and the time-step limits of Eq. (18) must survive the restart
    return load("ddd", numerics__resolution=6, numerics__viscous="explicit", time__end=0.3, time__interval=0.05,
                output__particle_frames=True, time__frame_interval=0.15, bodies__0__center=[5.0, 6.2],
                bodies__1__center=[5.0, 5.0], contact__model="lubrication", contact__particle_stiffness=0.1,
                contact__lubrication_cutoff=0.3)


def _shear_incremental():
    # the incremental projection keeps pⁿ and pⁿ⁻¹ from step to step: both must survive the restart
    return load("sdr", numerics__resolution=8, numerics__viscous="implicit", time__end=0.4, time__interval=0.05,
                output__particle_frames=True, time__frame_interval=0.2, numerics__pressure_projection="incremental")


def _frequent_rebuilds():
    # a pressure hierarchy rebuilt after one excess iteration, in a shear flow whose pressure iterations grow and
    # fall from step to step: rebuilds before and after the checkpoint, the rule's counters (the fewest
    # iterations, the excess) carried across it
    return load("sdr", numerics__resolution=8, numerics__viscous="implicit", time__end=0.4, time__interval=0.05,
                output__particle_frames=True, time__frame_interval=0.2, numerics__pressure_projection="incremental",
                numerics__pressure_rebuild_excess=1)


def _shear_filtered():
    # the filtered carried pressure is made afresh from pⁿ in each step: nothing of it is restart state
    return load("sdr", numerics__resolution=8, numerics__viscous="implicit", time__end=0.4, time__interval=0.05,
                output__particle_frames=True, time__frame_interval=0.2, numerics__pressure_projection="incremental",
                numerics__carried_pressure="filtered")


@pytest.mark.parametrize("make", [_config, _touching_discs, _shear_incremental, _frequent_rebuilds, _shear_filtered],
                         ids=["sdd_implicit", "ddd_explicit_contact", "sdr_incremental", "sdd_frequent_rebuilds",
                              "sdr_filtered"])
def test_restart_is_bitwise_equal_to_an_uninterrupted_run(tmp_path, make):
    cfg = make()
    full = run_simulation(cfg)
    assert full.status == "completed"
    n = full.steps
    seen = [0]
    path = tmp_path / "half.ckpt.npz"
    first = run_simulation(cfg, checkpoint_path=path, progress=lambda info: seen.__setitem__(0, info.step),
                           progress_interval_s=0.0, should_stop=lambda: seen[0] >= n // 2)
    assert first.status == "interrupted" and first.steps == n // 2 and path.exists()
    setups_at_checkpoint = ckpt.load_checkpoint(path).solver_state["pressure"][0]["setups"]
    resumed = run_simulation(cfg, resume_from=path)
    if cfg.contact.model.value != "none":
        assert full.contact_steps[-1] == full.steps  # the contact force acted in every step
    assert resumed.status == "completed" and resumed.steps == n
    assert resumed.attrs["restarts"] == 1
    if make is _frequent_rebuilds:
        assert 1 < setups_at_checkpoint < resumed.attrs["pressure_preconditioner_setups"]
    for name in SERIES:
        a, b = np.asarray(getattr(full, name)), np.asarray(getattr(resumed, name))
        assert a.shape == b.shape and np.array_equal(a, b, equal_nan=True), name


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


def _as_written_before(text: str, key: str) -> str:
    """The resolved config text of a version that did not have ``numerics.<key>`` yet."""
    import yaml

    data = yaml.safe_load(text)
    del data["numerics"][key]
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True)


def test_checkpoint_of_an_earlier_version_without_a_new_key_is_resumed(tmp_path):
    import hashlib

    cfg = _config()
    old_text = _as_written_before(ckpt.resolved_text(cfg), "body_mass")
    state = ckpt.Checkpoint(config_yaml=old_text, config_hash=hashlib.sha256(old_text.encode()).hexdigest(),
                            loop=None, record=None, arrays={}, solver_state={}, scalars={})
    ckpt.check_matches(state, cfg, tmp_path / "old.ckpt.npz")  # the new key at its default: the same run
    geometric = cfg.model_copy(update={"numerics": cfg.numerics.model_copy(update={"body_mass": BodyMass.geometric})})
    with pytest.raises(ckpt.CheckpointError, match="another config"):
        ckpt.check_matches(state, geometric, tmp_path / "old.ckpt.npz")
    removed = old_text.replace("numerics:\n", "numerics:\n  a_key_this_version_does_not_know: 1\n", 1)
    state.config_yaml, state.config_hash = removed, "0" * 64
    with pytest.raises(ckpt.CheckpointError, match="another config"):
        ckpt.check_matches(state, cfg, tmp_path / "old.ckpt.npz")


def test_sweep_skips_a_complete_run_of_an_earlier_version_without_a_new_key(tmp_path):
    from isphcli.config.study import load_study
    from isphcli.output.runfile import write_run_file
    from isphcli.studies.sweep import RUN_FILE, plan

    study_file = tmp_path / "s.yaml"
    study_file.write_text(
        "base: " + str(ROOT / "configs" / "sdd.yaml") + "\nname: s\nset:\n  numerics.resolution: 8\n"
        "  time.end: 0.1\n  output.particle_frames: false\nvary:\n  numerics.viscosity_ratio: [1, 3]\n")
    study = load_study(study_file)
    out = tmp_path / "out"
    first = plan(study, out)
    for case in first:
        record = run_simulation(case.config.model_copy(update={"time": case.config.time.model_copy(
            update={"max_steps": 1, "end": 0.1})}))
        record.status = "completed"
        case.directory.mkdir(parents=True)
        write_run_file(record, case.config, case.directory / RUN_FILE)
    # make the second case's file look like one written before numerics.body_mass existed
    import hashlib

    import netCDF4

    path = first[1].directory / RUN_FILE
    with netCDF4.Dataset(path, "a") as nc:
        old_text = _as_written_before(nc.getncattr("config"), "body_mass")
        nc.setncattr("config", old_text)
        nc.setncattr("config_hash", hashlib.sha256(old_text.encode()).hexdigest())
    assert [c.action for c in plan(study, out)] == ["skip", "skip"]
    changed = load_study(study_file, overrides={"numerics.body_mass": "geometric"})
    assert [c.action for c in plan(changed, out)] == ["rerun", "rerun"]


def _saved_checkpoint(tmp_path):
    from isphcli.cases.builders import build
    from isphcli.step import StepSolver

    cfg = _config()
    record = run_simulation(cfg.model_copy(update={"time": cfg.time.model_copy(update={"max_steps": 2})}))
    solver = StepSolver(cfg, build(cfg))
    path = tmp_path / "c.ckpt.npz"
    ckpt.save_checkpoint(solver, 0.0, 0, record, path, config_yaml=ckpt.resolved_text(cfg),
                         config_hash=ckpt.state_hash(cfg))
    return path


class _Payload:
    """Would run code when unpickled."""

    def __reduce__(self):
        return (Path.touch, (Path("/tmp/isph-checkpoint-payload-ran"),))


@pytest.mark.parametrize("kind", ["object", "format1"])
def test_a_checkpoint_holding_a_pickle_is_refused_with_exit_2(tmp_path, kind):
    from tests.isph_testing import run_isph

    path = _saved_checkpoint(tmp_path)
    with np.load(path, allow_pickle=False) as npz:
        arrays = {k: npz[k] for k in npz.files}
    with np.load(path) as npz:
        assert all(npz[k].dtype.kind in "biuf" for k in npz.files)  # what isph writes holds no object
    import pickle

    if kind == "object":
        arrays["solver.extra"] = np.array([_Payload()], dtype=object)
    else:
        arrays["__solvers__"] = np.frombuffer(pickle.dumps(_Payload()), dtype=np.uint8)
    crafted = tmp_path / "crafted.ckpt.npz"
    with open(crafted, "wb") as f:
        np.savez(f, **arrays)
    marker = Path("/tmp/isph-checkpoint-payload-ran")
    marker.unlink(missing_ok=True)
    result = run_isph("run", "--resume", crafted, "--quiet", cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    assert "crafted.ckpt.npz" in result.stderr and ("pickle" in result.stderr)
    assert "Traceback" not in result.stderr
    assert not marker.exists()
