"""Run files streamed to disk (isphcli/output/stream.py): the same file as the in-memory path, memory bounded,
a kill -9 leaves a readable partial file that a resume completes bitwise, sweeps keep what a failed case had."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tracemalloc

import numba
import numpy as np
import pytest
import yaml

from tests.isph_testing import HANG_GUARD_S, REPO, SMALL_CASE, run_isph, synthetic_record
from isphcli.config.models import CaseConfig
from isphcli.output import checkpoint as ckpt
from isphcli.output.runfile import read_run_file, write_run_file
from isphcli.output.series import PARTICLE_FIELDS
from isphcli.output.stream import PARTIAL, RunFileStream, _readable, part_path_for

from isphcli.simulation import run_simulation

# attributes that time the run: they differ between any two runs
TIMINGS = ("created", "wall_time_s", "compile_time_s", "particle_steps_per_s")


def _config(**time_overrides) -> CaseConfig:
    """SMALL_CASE (about 2700 particles), 60 steps (t = 0.02) with a sample every 0.001 and a frame every 0.002
    (every six steps or so)."""
    raw = yaml.safe_load(SMALL_CASE)
    raw["time"].update({"interval": 0.001, "frame_interval": 0.002, "max_steps": 60, **time_overrides})
    return CaseConfig.model_validate(raw)


def _streamed(config, path, **kw):
    stream = RunFileStream(path, config)
    record = run_simulation(config, sink=stream, **kw)
    return record, stream.finish(record)


def assert_same_run_file(a_path, b_path, *, ignore=()):
    """The two run files hold the same variables (dims, type, attributes, values bitwise) and attributes."""
    with read_run_file(a_path) as a, read_run_file(b_path) as b:
        assert set(a.variables) == set(b.variables)
        assert set(a.coords) == set(b.coords)
        assert dict(a.sizes) == dict(b.sizes)
        for name in a.variables:
            x, y = a[name], b[name]
            assert x.dims == y.dims and x.dtype == y.dtype, name
            assert str(x.attrs) == str(y.attrs), name
            if x.dtype.kind == "f":
                assert np.array_equal(x.values, y.values, equal_nan=True), name
            else:
                assert np.array_equal(x.values, y.values), name
        skip = set(TIMINGS) | set(ignore)
        keys = {k for k in a.attrs if not k.startswith("phase_time_s_")} - skip
        assert keys == {k for k in b.attrs if not k.startswith("phase_time_s_")} - skip
        for key in keys:
            assert str(a.attrs[key]) == str(b.attrs[key]), key


@pytest.mark.parametrize("frames, compression", [(True, True), (False, True), (True, False)])
def test_a_record_through_the_stream_gives_the_file_write_run_file_gives(tmp_path, frames, compression):
    raw = yaml.safe_load(SMALL_CASE)
    raw["output"] = {"particle_frames": frames, "compression": compression}
    config = CaseConfig.model_validate(raw)
    write_run_file(synthetic_record(n_frames=3), config, tmp_path / "memory.nc")
    RunFileStream(tmp_path / "stream.nc", config).finish(synthetic_record(n_frames=3))
    assert_same_run_file(tmp_path / "memory.nc", tmp_path / "stream.nc")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["memory.nc", "stream.nc"]  # no partial file left


def test_a_streamed_run_gives_the_file_of_the_in_memory_path_and_keeps_no_frames(tmp_path):
    config = _config()
    kept = run_simulation(config)
    write_run_file(kept, config, tmp_path / "memory.nc")
    record, path = _streamed(config, tmp_path / "stream.nc")
    assert record.status == "completed" and len(record.frame_time) == len(kept.frame_time) >= 10
    for name in ("particle_x", "particle_y", "particle_u", "particle_v", "particle_p"):
        assert getattr(record, name) == []  # the frames went to disk, not into the record
    assert record.frames_streamed == len(record.frame_time)
    assert_same_run_file(tmp_path / "memory.nc", path)
    with read_run_file(path) as ds:
        assert ds.attrs["status"] == "completed"
        assert ds.encoding["unlimited_dims"] == {"time", "frame"}
    assert not part_path_for(path).exists()


def _peak_bytes(run) -> int:
    """The peak of the memory numpy and Python allocate while ``run()`` runs (tracemalloc traces both)."""
    tracemalloc.start()
    try:
        run()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_memory_does_not_grow_with_the_frames(tmp_path):
    peaks = {}
    for steps in (10, 40):
        config = _config(frame_interval=1e-4, max_steps=steps)  # a frame at every step
        peaks["kept", steps] = _peak_bytes(lambda: run_simulation(config))
        peaks["streamed", steps] = _peak_bytes(lambda: _streamed(config, tmp_path / f"run{steps}.nc"))
        frame_bytes = 5 * 8 * run_simulation(_config(max_steps=1)).particles
    # 30 more frames: all of them in memory when kept, none when streamed
    assert peaks["kept", 40] - peaks["kept", 10] > 25 * frame_bytes, (peaks, frame_bytes)
    assert peaks["streamed", 40] - peaks["streamed", 10] < 3 * frame_bytes, (peaks, frame_bytes)


def test_the_writer_keeps_no_frames_either(tmp_path):
    # tracemalloc does not see the HDF5 library's memory: its chunk cache (64 MB per variable by default) kept
    # every frame written until the particle fields were defined without one. A cache smaller than one frame's
    # chunk holds no frame at all; the resume reads its source file the same way.
    caches = []

    class Watched(RunFileStream):
        def frame(self, record, *fields):
            super().frame(record, *fields)
            caches.append({name: self._file.nc[name].get_var_chunk_cache()[0] for name in PARTICLE_FIELDS})

    config = _config(frame_interval=1e-4, max_steps=10)
    stream = Watched(tmp_path / "run.nc", config)
    record = run_simulation(config, sink=stream)
    path = stream.finish(record)
    frame_bytes = 8 * record.particles  # one chunk: one frame of one field
    assert len(caches) == 11
    assert all(size < frame_bytes for cache in caches for size in cache.values()), caches[0]
    source = _readable(path)
    try:
        assert all(source[name].get_var_chunk_cache()[0] < frame_bytes for name in PARTICLE_FIELDS)
    finally:
        source.close()


def _stopped_streamed_run(config, target, checkpoint, after_steps):
    """A streamed run to ``target`` asked to stop once ``after_steps`` steps are done (it checkpoints then)."""
    seen = [0]
    stream = RunFileStream(target, config)
    record = run_simulation(config, sink=stream, checkpoint_path=checkpoint, progress_interval_s=0.0,
                            progress=lambda info: seen.__setitem__(0, info.step),
                            should_stop=lambda: seen[0] >= after_steps)
    stream.finish(record)
    return record


def test_a_stopped_streamed_run_resumes_to_the_same_file_bitwise(tmp_path):
    config = _config()
    _, whole = _streamed(config, tmp_path / "whole.nc")
    target = tmp_path / "run.nc"
    checkpoint = ckpt.checkpoint_path_for(target)
    first = _stopped_streamed_run(config, target, checkpoint, after_steps=30)
    assert first.status == "interrupted"
    with read_run_file(target) as ds:
        assert ds.attrs["status"] == "interrupted"
    state = ckpt.load_checkpoint(checkpoint)
    assert state.record.particle_x == [] and state.record.frames_streamed >= 4  # counted, not held

    with pytest.raises(ValueError, match="streamed"):  # the in-memory sink cannot supply those frames
        run_simulation(config, resume_from=checkpoint)
    stream = RunFileStream(target, config)
    stream.check_resume(state)
    resumed = run_simulation(config, sink=stream, resume_from=state)
    stream.finish(resumed)
    assert resumed.status == "completed" and resumed.attrs["restarts"] == 1
    assert_same_run_file(whole, target, ignore=("restarts",))

    target.unlink()  # the frames the checkpoint counts are gone: the resume is refused up front
    with pytest.raises(ckpt.CheckpointError, match="start the run afresh"):
        RunFileStream(target, config).check_resume(state)


def test_isph_run_resume_completes_a_stopped_streamed_run_or_refuses_without_its_frames(tmp_path):
    from typer.testing import CliRunner

    from isphcli.cli import app

    config = _config()
    _, whole = _streamed(config, tmp_path / "whole.nc")
    target = tmp_path / "run.nc"
    checkpoint = ckpt.checkpoint_path_for(target)
    _stopped_streamed_run(config, target, checkpoint, after_steps=25)
    moved = tmp_path / "moved.nc"
    target.rename(moved)  # neither run.nc nor run.nc.part holds the frames the checkpoint counts
    refused = CliRunner().invoke(app, ["run", "--resume", str(checkpoint), "--quiet"])
    assert refused.exit_code == 2 and "start the run afresh" in refused.output, refused.output
    moved.rename(target)
    done = CliRunner().invoke(app, ["run", "--resume", str(checkpoint), "--quiet", "--no-final-checkpoint"])
    assert done.exit_code == 0, done.output
    assert_same_run_file(whole, target, ignore=("restarts",))
    assert not checkpoint.exists() and not part_path_for(target).exists()


# A run that kills itself with SIGKILL right after its Kth frame reached the disk, with a checkpoint after
# every step: the checkpoint left counts fewer frames than the partial file holds.
KILLED_RUN = """
import os, signal, sys
import numba, yaml
from isphcli.config.models import CaseConfig
from isphcli.output.stream import RunFileStream
from isphcli.simulation import run_simulation

numba.set_num_threads(int(sys.argv[2]))
config = CaseConfig.model_validate(yaml.safe_load(open(sys.argv[1] + ".yaml")))


class Killed(RunFileStream):
    def frame(self, record, *fields):
        super().frame(record, *fields)
        if len(record.frame_time) == int(sys.argv[3]):
            os.kill(os.getpid(), signal.SIGKILL)


run_simulation(config, sink=Killed(sys.argv[1] + ".nc", config), checkpoint_path=sys.argv[1] + ".ckpt.npz",
               checkpoint_every_s=0.0)
"""


def test_a_run_killed_mid_run_leaves_a_readable_partial_file_that_the_resume_completes(tmp_path):
    config = _config()
    _, whole = _streamed(config, tmp_path / "whole.nc")
    (tmp_path / "run.yaml").write_text(yaml.safe_dump(config.model_dump(mode="json")))
    env = dict(os.environ, PYTHONPATH=str(REPO))
    killed = subprocess.run([sys.executable, "-c", KILLED_RUN, str(tmp_path / "run"), str(numba.get_num_threads()),
                             "6"], env=env, capture_output=True, text=True, timeout=HANG_GUARD_S)
    assert killed.returncode == -signal.SIGKILL, killed.stderr
    target, part = tmp_path / "run.nc", tmp_path / "run.nc.part"
    assert not target.exists() and part.exists()
    with read_run_file(part) as ds, read_run_file(whole) as full:
        assert ds.attrs["status"] == PARTIAL
        assert ds.sizes["frame"] == 6
        np.testing.assert_array_equal(ds["frame_time"].values, full["frame_time"].values[:6])
        np.testing.assert_array_equal(ds["particle_u"].values, full["particle_u"].values[:6])
        n = ds.sizes["time"]
        assert n >= 10 and ds.attrs["steps"] > 0
        np.testing.assert_array_equal(ds["body_y"].values, full["body_y"].values[:n])

    state = ckpt.load_checkpoint(tmp_path / "run.ckpt.npz")
    assert state.record.frames_streamed == 5  # the sixth frame came after the last checkpoint: dropped
    stream = RunFileStream(target, config)
    resumed = run_simulation(config, sink=stream, resume_from=state)
    stream.finish(resumed)
    assert_same_run_file(whole, target, ignore=("restarts",))
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith("run.nc")) == ["run.nc"]
    assert not list(tmp_path.glob("*.tmp"))


@pytest.mark.slow  # killed at an arbitrary point, possibly inside an HDF5 write, which HDF5 does not make
# crash-safe: one partial file of about 430 such kills would not open (docs/outputs.md). The kill at a known
# point between frames is in the default suite (test_a_run_killed_mid_run_...).
def test_isph_run_killed_from_outside_leaves_a_partial_run_file(tmp_path):
    (tmp_path / "case.yaml").write_text(SMALL_CASE)
    args = ["run", "case.yaml", "-o", "run.nc", "--threads", "1", "--set", "time.frame_interval=0.002",
            "--set", "time.interval=0.002", "--set", "time.end=5"]  # not --quiet: progress lines
    env = dict(os.environ, PYTHONPATH=str(REPO))
    proc = subprocess.Popen([sys.executable, "-m", "isphcli.cli", *args], cwd=tmp_path, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    part = tmp_path / "run.nc.part"
    try:
        # its first progress line (5 % of t_end, some 125 frames in): killed then, at whatever point the run has
        # reached, with 95 % of the run still to go
        for line in proc.stderr:
            if " %  t = " in line:
                break
        else:
            raise AssertionError("the run ended without a progress line")
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        proc.stderr.close()
    assert not (tmp_path / "run.nc").exists()
    with read_run_file(part) as ds:
        assert ds.attrs["status"] == PARTIAL
        frames = ds.sizes["frame"]
        assert frames >= 3
        times = ds["frame_time"].values
        assert np.all(np.isfinite(times)) and np.all(np.diff(times) > 0)
        assert np.all(np.isfinite(ds["particle_x"].values))
    info = run_isph("info", part, cwd=tmp_path)  # the other readers open it too
    assert info.returncode == 0, info.stderr


def test_a_sweep_case_writes_its_run_file_whole_and_a_failing_one_keeps_its_frames(tmp_path, monkeypatch):
    from isphcli import simulation
    from isphcli.config.identity import resolved_yaml
    from isphcli.studies.sweep import RUN_FILE, run_case

    config = _config()
    good = tmp_path / "good"
    good.mkdir()
    summary = run_case(good, resolved_yaml(config), checkpoint_every_s=None)
    assert summary["status"] == "completed"
    assert sorted(p.name for p in good.iterdir()) == [RUN_FILE]
    with read_run_file(good / RUN_FILE) as ds:
        assert ds.sizes["frame"] >= 10

    real = simulation.run_simulation

    def failing_after_three_frames(config, **kw):
        sink = kw["sink"]
        frame = sink.frame

        def frame_then_fail(record, *fields):
            frame(record, *fields)
            if len(record.frame_time) == 3:
                raise RuntimeError("a bug in the case")

        sink.frame = frame_then_fail
        return real(config, **kw)

    monkeypatch.setattr(simulation, "run_simulation", failing_after_three_frames)
    bad = tmp_path / "bad"
    bad.mkdir()
    summary = run_case(bad, resolved_yaml(config), checkpoint_every_s=None)
    assert summary["status"].startswith("failed: error: RuntimeError: a bug in the case")
    assert sorted(p.name for p in bad.iterdir()) == [RUN_FILE]
    with read_run_file(bad / RUN_FILE) as ds:
        assert ds.attrs["status"].startswith("failed: error: RuntimeError")
        assert ds.sizes["frame"] == 3 and ds.sizes["time"] >= 5  # what it had



def test_a_run_file_that_cannot_be_finished_is_rescued_with_its_frames(tmp_path, monkeypatch):
    config = _config(max_steps=20)
    (tmp_path / "out").mkdir()
    stream = RunFileStream(tmp_path / "out" / "run.nc", config)
    record = run_simulation(config, sink=stream)
    real_replace = os.replace

    def no_rename(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", no_rename)
    with pytest.raises(OSError, match="No space left"):
        stream.finish(record)
    monkeypatch.setattr(os, "replace", real_replace)
    rescued = stream.rescue(record, tmp_path / "rescued.nc")
    with read_run_file(rescued) as ds:
        assert ds.attrs["status"] == "completed"
        assert ds.sizes["frame"] == len(record.frame_time) >= 4 and ds.sizes["time"] == len(record.time)
        assert np.all(np.isfinite(ds["particle_p"].values))
