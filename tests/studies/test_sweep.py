"""isph sweep: local processes and a Dask cluster give the same run files; failures are recorded and do
not stop the others; a sweep killed mid-run resumes without recomputing finished cases; a stopped sweep
resumes its interrupted case from the checkpoint."""

from __future__ import annotations

import json
import signal

import numpy as np
import yaml

from isphcli.studies.sweep import LOCAL_FREE_PORT, TEST_SIGNAL_ENV, _local_client
from tests.isph_testing import HANG_GUARD_S, run_isph
from tests.studies.helpers import body_series, kill_group, start_isph, write_study

FAILING = {"numerics.viscosity_ratio": 30, "numerics.pressure_max_iterations": 1}


def test_local_processes_and_dask_cluster_give_identical_run_files(tmp_path):
    from distributed import LocalCluster

    study = write_study(tmp_path, cases=[FAILING])
    local = run_isph("sweep", study, "-o", tmp_path / "local", "--jobs", "2", "--quiet", cwd=tmp_path)
    with LocalCluster(processes=True, n_workers=2, threads_per_worker=1, dashboard_address=LOCAL_FREE_PORT) as cluster:
        remote = run_isph("sweep", study, "-o", tmp_path / "dask", "--scheduler", cluster.scheduler_address,
                          "--quiet", cwd=tmp_path)
    for result in (local, remote):
        assert result.returncode == 1, result.stderr  # the failing case makes the sweep fail ...
        assert "Traceback" not in result.stderr
    ids = ["viscosity_ratio=10", "viscosity_ratio=100"]
    for cid in ids:  # ... and does not stop the others
        a = body_series(tmp_path / "local" / "runs" / cid / "run.nc")
        b = body_series(tmp_path / "dask" / "runs" / cid / "run.nc")
        assert a["status"] == b["status"] == "completed"
        assert a["config"] == b["config"]
        for name in ("time", "body_x", "body_y", "body_u", "body_v", "body_omega", "body_theta"):
            assert np.array_equal(a[name], b[name]), (cid, name)
    for where in ("local", "dask"):
        summary = json.loads((tmp_path / where / "sweep.json").read_text())
        failed = summary["cases"]["viscosity_ratio=30,pressure_max_iterations=1"]
        assert failed["status"].startswith("failed") and "did not converge" in failed["reason"]
        run = body_series(tmp_path / where / "runs" / "viscosity_ratio=30,pressure_max_iterations=1" / "run.nc")
        assert run["status"].startswith("failed")
        assert (tmp_path / where / "study.nc").exists()
        config = body_series(tmp_path / where / "runs" / ids[0] / "run.nc")["config"]
        assert (tmp_path / where / "runs" / ids[0] / "config.yaml").read_text() == config


def test_killed_sweep_resumes_without_recomputing_finished_cases(tmp_path):
    study = write_study(tmp_path, vary={"numerics.viscosity_ratio": [10, 30, 100]})
    out = tmp_path / "out"
    # one worker runs the cases in order; the second kills the sweep and its workers (kill -9 of the group)
    # at its third step: the first case is done, the second mid-run, the third not started
    proc = start_isph("sweep", study, "-o", out, "--jobs", "1", cwd=tmp_path,
                      env={TEST_SIGNAL_ENV: "viscosity_ratio=30:3:KILL"})
    try:
        _, err = proc.communicate(timeout=HANG_GUARD_S)
    finally:
        kill_group(proc)
    assert proc.returncode == -signal.SIGKILL, err
    finished = {p.parent.name: p.stat().st_mtime_ns for p in out.glob("runs/*/run.nc")}
    assert set(finished) == {"viscosity_ratio=10"}
    assert (out / "runs" / "viscosity_ratio=30" / "run.nc.part").exists()
    rerun = run_isph("sweep", study, "-o", out, "--jobs", "1", "--quiet", cwd=tmp_path)
    assert rerun.returncode == 0, rerun.stderr
    runs = sorted(p.parent.name for p in out.glob("runs/*/run.nc"))
    assert runs == ["viscosity_ratio=10", "viscosity_ratio=100", "viscosity_ratio=30"]
    for cid, mtime in finished.items():  # not recomputed
        assert (out / "runs" / cid / "run.nc").stat().st_mtime_ns == mtime
    summary = json.loads((out / "sweep.json").read_text())
    assert {cid for cid, c in summary["cases"].items() if c["action"] == "skip"} == set(finished)
    assert all(c["status"] == "completed" for c in summary["cases"].values())
    assert not list(out.rglob("*.tmp")) and not list(out.rglob("*.ckpt.npz")) and not list(out.rglob("*.part"))
    import xarray as xr

    with xr.open_dataset(out / "study.nc") as ds:
        assert sorted(str(c) for c in ds["case"].values) == runs
        assert list(ds["status"].values) == ["completed"] * 3


def test_stopped_sweep_keeps_a_checkpoint_and_resumes_from_it(tmp_path):
    study = write_study(tmp_path, vary={"numerics.viscosity_ratio": [100]})
    out = tmp_path / "out"
    # the case sends Ctrl-C to the group at its third step and waits for the stop to reach it
    proc = start_isph("sweep", study, "-o", out, "--jobs", "1", cwd=tmp_path,
                      env={TEST_SIGNAL_ENV: "viscosity_ratio=100:3:INT"})
    try:
        _, err = proc.communicate(timeout=HANG_GUARD_S)
    finally:
        kill_group(proc)
    assert proc.returncode == 1, err
    case = out / "runs" / "viscosity_ratio=100"
    stopped = body_series(case / "run.nc")
    assert stopped["status"] == "interrupted"
    assert (case / "run.ckpt.npz").exists()
    rerun = run_isph("sweep", study, "-o", out, "--jobs", "1", "--quiet", cwd=tmp_path)
    assert rerun.returncode == 0, rerun.stderr
    assert "resumed from step 3" in rerun.stderr
    done = body_series(case / "run.nc")
    end = yaml.safe_load(done["config"])["time"]["end"]
    assert done["status"] == "completed" and abs(done["time"][-1] - end) < 1e-9
    # the samples up to the checkpoint, as the stopped run wrote them (its last one, at the stop, may be off
    # the sampling grid, and the resumed run does not repeat it)
    n = int(np.isin(stopped["time"], done["time"]).sum())
    assert n >= len(stopped["time"]) - 1 and n >= 2
    for name in ("time", "body_x", "body_y", "body_u", "body_v", "body_omega"):
        assert np.array_equal(done[name][:n], stopped[name][:n]), name
    assert not (case / "run.ckpt.npz").exists()


def test_bad_study_input_exits_2(tmp_path):
    study = write_study(tmp_path)
    bad = run_isph("sweep", study, "--set", "numerics.scheme=XYZ", cwd=tmp_path)
    assert bad.returncode == 2 and "allowed values: WHM, WAM" in bad.stderr
    missing = run_isph("sweep", tmp_path / "nope.yaml", cwd=tmp_path)
    assert missing.returncode == 2 and "nope.yaml" in missing.stderr
    addr = run_isph("sweep", study, "--scheduler", "localhost", cwd=tmp_path)
    assert addr.returncode == 2 and "tcp://" in addr.stderr


def test_threads_per_case_is_the_users_choice(tmp_path):
    study = write_study(tmp_path, vary={"numerics.viscosity_ratio": [10]})
    result = run_isph("sweep", study, "-o", tmp_path / "out", "--jobs", "1", "--threads", "1", "--quiet",
                      cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    summary = json.loads((tmp_path / "out" / "sweep.json").read_text())
    assert [case["threads"] for case in summary["cases"].values()] == [1]


def test_a_sweep_s_local_cluster_starts_quietly_beside_another_on_the_default_port():
    import socket
    import warnings

    held = socket.socket()
    try:
        held.bind(("127.0.0.1", 8787))
        held.listen()
    except OSError:
        pass  # the port is already taken by something else: the situation the test is about
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # distributed warns "Port 8787 is already in use" when it moves
            client, cluster = _local_client(1)
        try:
            assert client.submit(lambda: 1 + 1).result(timeout=HANG_GUARD_S) == 2
            assert cluster.scheduler.http_server.address == "127.0.0.1"
        finally:
            client.close()
            cluster.close()
    finally:
        held.close()
