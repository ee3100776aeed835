"""A write that fails while a run goes (an I/O error, a full disk) ends cleanly: exit 1 without a traceback, a
message naming the file and the cause, what was kept and how to continue; the same for one case of a sweep,
which records it and goes on with the others (docs/outputs.md, "Nothing lost")."""

from __future__ import annotations

import errno
import json
from pathlib import Path

import yaml
from typer.testing import CliRunner

from isphcli.cli import app
from isphcli.output import checkpoint as ckpt
from isphcli.output import stream as stream_module
from isphcli.output.runfile import read_run_file
from isphcli.output.stream import PARTIAL, part_path_for
from isphcli.studies.sweep import LOCAL_FREE_PORT, sweep
from tests.output.test_stream import _config, _streamed, assert_same_run_file
from tests.studies.helpers import write_study

RunFile = stream_module._RunFile


def _fail_writes(monkeypatch, directory: Path, *, from_frame: int, code: int, once: bool):
    """Writes of run files and checkpoints in ``directory`` raise ``OSError(code)`` from the ``from_frame``-th
    frame on (``once``: that frame's write only, as an I/O error that goes away; else every write after it,
    as a full disk). Returns the list of the failures raised."""
    failures, frames = [], [0]
    message = {errno.ENOSPC: "No space left on device", errno.EIO: "Input/output error"}[code]

    def failing() -> bool:
        return frames[0] >= from_frame and (not once or not failures)

    def fail(what):
        failures.append(what)
        raise OSError(code, message)

    def in_dir(path) -> bool:
        return Path(path).resolve().parent == directory.resolve()

    real_add_frame = RunFile.add_frame

    def add_frame(self, t, fields):
        if in_dir(self.path):
            frames[0] += 1
            if failing():
                fail("frame")
        return real_add_frame(self, t, fields)

    monkeypatch.setattr(RunFile, "add_frame", add_frame)
    if once:
        return failures
    for name in ("add_samples", "sync", "set_attributes"):
        real = getattr(RunFile, name)

        def guarded(self, *a, _real=real, _name=name, **kw):
            if in_dir(self.path) and failing():
                fail(_name)
            return _real(self, *a, **kw)

        monkeypatch.setattr(RunFile, name, guarded)
    real_init, real_save = RunFile.__init__, ckpt.save_checkpoint

    def init(self, path, *a, **kw):
        if in_dir(path) and failing():
            fail("create")
        real_init(self, path, *a, **kw)

    def save_checkpoint(solver, t, step, record, path, **kw):
        if in_dir(path) and failing():
            fail("checkpoint")
        return real_save(solver, t, step, record, path, **kw)

    monkeypatch.setattr(RunFile, "__init__", init)
    monkeypatch.setattr(ckpt, "save_checkpoint", save_checkpoint)
    return failures


def _case_file(tmp_path, config) -> Path:
    path = tmp_path / "case.yaml"
    path.write_text(yaml.safe_dump(config.model_dump(mode="json")))
    return path


def test_an_io_error_mid_run_ends_cleanly_and_the_kept_checkpoint_continues_the_run(tmp_path, monkeypatch):
    config = _config()  # 60 steps, a frame every six or so
    _, whole = _streamed(config, tmp_path / "whole.nc")
    out = tmp_path / "out"
    out.mkdir()
    case = _case_file(tmp_path, config)
    failures = _fail_writes(monkeypatch, out, from_frame=4, code=errno.EIO, once=True)
    result = CliRunner().invoke(app, ["run", str(case), "-o", str(out / "run.nc"), "--quiet"])
    text = result.output
    assert result.exit_code == 1, text
    assert failures == ["frame"] and "Traceback" not in text and result.exception.__class__ is SystemExit
    assert f"{out / 'run.nc.part'}: Input/output error" in text  # the file and the cause
    checkpoint = ckpt.checkpoint_path_for(out / "run.nc")
    assert f"kept: the run file {out / 'run.nc'}" in text and f"the checkpoint {checkpoint}" in text, text
    assert f"continue with: isph run --resume {checkpoint}" in text
    with read_run_file(out / "run.nc") as ds:
        assert ds.attrs["status"].startswith("failed: could not write the run file")
        assert ds.sizes["frame"] == 4  # the frame whose write failed is in it, from memory
    state = ckpt.load_checkpoint(checkpoint)
    assert state.record.frames_streamed == 3 and len(state.record.particle_x) == 1

    monkeypatch.undo()  # the device works again
    done = CliRunner().invoke(app, ["run", "--resume", str(checkpoint), "--quiet", "--no-final-checkpoint"])
    assert done.exit_code == 0, done.output
    assert_same_run_file(whole, out / "run.nc", ignore=("restarts",))
    assert not checkpoint.exists() and not part_path_for(out / "run.nc").exists()


def test_a_full_disk_mid_run_ends_cleanly_naming_what_was_kept(tmp_path, monkeypatch):
    config = _config()
    out, here = tmp_path / "out", tmp_path / "here"
    out.mkdir()
    here.mkdir()
    monkeypatch.chdir(here)  # the rescue goes to the working directory
    failures = _fail_writes(monkeypatch, out, from_frame=4, code=errno.ENOSPC, once=False)
    result = CliRunner().invoke(app, ["run", str(_case_file(tmp_path, config)), "-o", str(out / "run.nc"),
                                      "--checkpoint-every", "0", "--quiet"])
    text = result.output
    assert result.exit_code == 1, text
    assert "Traceback" not in text and result.exception.__class__ is SystemExit
    assert failures[:2] == ["frame", "checkpoint"], failures
    part = out / "run.nc.part"
    assert f"{part}: No space left on device" in text
    assert f"no checkpoint written: {ckpt.checkpoint_path_for(out / 'run.nc')}: No space left on device" in text
    rescued = list(here.glob("run.rescued-*.nc"))
    assert len(rescued) == 1
    assert f"kept: the run file {rescued[0]} (everything the run had); the partial run file {part}" in text, text
    assert "no checkpoint could be written" in text and "then run it again" in text
    assert not (out / "run.nc").exists() and not ckpt.checkpoint_path_for(out / "run.nc").exists()
    with read_run_file(part) as ds:  # what reached the disk before it filled
        assert ds.attrs["status"] == PARTIAL and ds.sizes["frame"] == 3
    with read_run_file(rescued[0]) as ds:
        assert ds.attrs["status"].startswith("failed: could not write the run file")
        # up to the step of the fourth frame (t = 0.006): a sample every 0.001, frames every 0.002
        assert ds.sizes["frame"] == 4 and ds.sizes["time"] == 7
        assert ds["time"].values[-1] == ds["frame_time"].values[-1]


def test_a_run_file_that_cannot_be_created_ends_cleanly(tmp_path, monkeypatch):
    out = tmp_path / "out"
    out.mkdir()
    _fail_writes(monkeypatch, out, from_frame=0, code=errno.ENOSPC, once=False)  # full before the first write
    result = CliRunner().invoke(app, ["run", str(_case_file(tmp_path, _config())), "-o", str(out / "run.nc"),
                                      "--quiet"])
    assert result.exit_code == 1 and result.exception.__class__ is SystemExit, result.output
    assert "Traceback" not in result.output
    assert (f"could not start the run file {out / 'run.nc.part'}: No space left on device; nothing was computed"
            in result.output), result.output
    assert list(out.iterdir()) == []


def test_a_sweep_case_whose_disk_fills_is_recorded_and_the_others_go_on(tmp_path, monkeypatch):
    from distributed import LocalCluster

    from isphcli.config.study import load_study

    study = load_study(write_study(tmp_path, vary={"numerics.viscosity_ratio": [10, 100]},
                                   set_={"output.particle_frames": True, "time.frame_interval": 0.1}))
    out = tmp_path / "out"
    full = out / "runs" / "viscosity_ratio=10"
    full.mkdir(parents=True)
    failures = _fail_writes(monkeypatch, full, from_frame=2, code=errno.ENOSPC, once=False)
    # worker threads in this process, so that the failing writer is the one the case uses
    with LocalCluster(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=LOCAL_FREE_PORT) as cluster:
        result = sweep(study, out, scheduler=cluster.scheduler_address, quiet=True, threads=1)
        assert failures, "the writer never failed"
        assert result.failed == ["viscosity_ratio=10"]
        summary = json.loads((out / "sweep.json").read_text())["cases"]
        failed = summary["viscosity_ratio=10"]
        assert failed["status"].startswith("failed: could not write the run file")
        assert f"{full / 'run.nc.part'}: No space left on device" in failed["reason"]
        assert failed["kept"] == [str(full / "run.nc.part")]
        assert "run file not finished" in failed["note"] and "continues from the start" in failed["note"]
        assert summary["viscosity_ratio=100"]["status"] == "completed"
        with read_run_file(full / "run.nc.part") as ds:
            assert ds.attrs["status"] == PARTIAL and ds.sizes["frame"] == 1

        monkeypatch.undo()  # space freed: the rerun completes the case and leaves the other alone
        again = sweep(study, out, scheduler=cluster.scheduler_address, quiet=True, threads=1)
    assert again.failed == []
    cases = json.loads((out / "sweep.json").read_text())["cases"]
    assert cases["viscosity_ratio=100"]["action"] == "skip"
    assert cases["viscosity_ratio=10"]["status"] == "completed"
    assert not list(full.glob("*.part")) and not list(full.glob("*.ckpt.npz"))
