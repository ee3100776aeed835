"""isph sweep: local processes and a Dask cluster give the same run files; failures are recorded and do
not stop the others; a sweep killed mid-run resumes without recomputing finished cases; a stopped sweep
resumes its interrupted case from the checkpoint."""

from __future__ import annotations

import json
import signal

import numpy as np
import pytest

from isphcli.studies.sweep import LOCAL_FREE_PORT, _local_client
from tests.isph_testing import run_isph
from tests.studies.helpers import body_series, kill_group, start_isph, wait_for, write_study

FAILING = {"numerics.viscosity_ratio": 30, "numerics.pressure_max_iterations": 1}


def test_local_processes_and_dask_cluster_give_identical_run_files(tmp_path):
    from distributed import LocalCluster

    study = write_study(tmp_path, cases=[FAILING])
    local = run_isph("sweep", study, "-o", tmp_path / "local", "--jobs", "2", "--quiet", cwd=tmp_path, timeout=300)
    with LocalCluster(processes=True, n_workers=2, threads_per_worker=1, dashboard_address=LOCAL_FREE_PORT) as cluster:
        remote = run_isph("sweep", study, "-o", tmp_path / "dask", "--scheduler", cluster.scheduler_address,
                          "--quiet", cwd=tmp_path, timeout=300)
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
    proc = start_isph("sweep", study, "-o", out, "--jobs", "1", cwd=tmp_path)
    try:
        wait_for(lambda: any(out.glob("runs/*/run.nc")), 240, "a first run file")
    finally:
        kill_group(proc)  # SIGKILL to the sweep and its worker processes
        proc.wait(30)
    finished = {p.parent.name: p.stat().st_mtime_ns for p in out.glob("runs/*/run.nc")}
    assert 1 <= len(finished) < 3
    rerun = run_isph("sweep", study, "-o", out, "--jobs", "1", "--quiet", cwd=tmp_path, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    runs = sorted(p.parent.name for p in out.glob("runs/*/run.nc"))
    assert runs == ["viscosity_ratio=10", "viscosity_ratio=100", "viscosity_ratio=30"]
    for cid, mtime in finished.items():  # not recomputed
        assert (out / "runs" / cid / "run.nc").stat().st_mtime_ns == mtime
    summary = json.loads((out / "sweep.json").read_text())
    assert {cid for cid, c in summary["cases"].items() if c["action"] == "skip"} == set(finished)
    assert all(c["status"] == "completed" for c in summary["cases"].values())
    assert not list(out.rglob("*.tmp")) and not list(out.rglob("*.ckpt.npz"))
    import xarray as xr

    with xr.open_dataset(out / "study.nc") as ds:
        assert sorted(str(c) for c in ds["case"].values) == runs
        assert list(ds["status"].values) == ["completed"] * 3


def test_stopped_sweep_keeps_a_checkpoint_and_resumes_from_it(tmp_path):
    # t = 12 is some 10 s of stepping on one core: the case is still running well after its first checkpoint
    # (at t = 4 it could end, on a quiet machine, before the stop request reached it)
    end = 12.0
    study = write_study(tmp_path, vary={"numerics.viscosity_ratio": [100]}, set_={"time.end": end})
    out = tmp_path / "out"
    # a checkpoint every 3 s: the first one says the case is past set-up and compilation, and stepping
    proc = start_isph("sweep", study, "-o", out, "--jobs", "1", "--checkpoint-every", "0.05", cwd=tmp_path)
    checkpoint = out / "runs" / "viscosity_ratio=100" / "run.ckpt.npz"
    try:
        wait_for(checkpoint.exists, 300, "the case to be stepping")
        kill_group(proc, signal.SIGINT)  # Ctrl-C on a terminal reaches the whole group
        _, err = proc.communicate(timeout=120)
    finally:
        kill_group(proc)
    assert proc.returncode == 1, err
    case = out / "runs" / "viscosity_ratio=100"
    assert body_series(case / "run.nc")["status"] == "interrupted"
    assert (case / "run.ckpt.npz").exists()
    rerun = run_isph("sweep", study, "-o", out, "--jobs", "1", "--quiet", cwd=tmp_path, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    assert "resumed from step" in rerun.stderr
    done = body_series(case / "run.nc")
    assert done["status"] == "completed" and abs(done["time"][-1] - end) < 1e-9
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
                      cwd=tmp_path, timeout=300)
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
            assert client.submit(lambda: 1 + 1).result(timeout=60) == 2
            assert cluster.scheduler.http_server.address == "127.0.0.1"
        finally:
            client.close()
            cluster.close()
    finally:
        held.close()
