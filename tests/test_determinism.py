"""Two runs of the same config with the same thread count give bitwise identical results."""

import numpy as np

from isphcli.simulation import run_simulation
from tests.validation.runner import load


def test_identical_runs_are_bitwise_identical():
    cfg = load("sdd", numerics__resolution=8, numerics__viscous="implicit", time__end=0.6, time__interval=0.2,
               output__particle_frames=True, time__frame_interval=0.6)
    a = run_simulation(cfg)
    b = run_simulation(cfg)
    for name in ("body_x", "body_y", "body_u", "body_v", "body_omega", "particle_x", "particle_p"):
        assert np.array_equal(np.asarray(getattr(a, name)), np.asarray(getattr(b, name))), name


def test_threading_layer_and_thread_count_do_not_change_the_result(tmp_path, monkeypatch):
    """The same run with numba's work-queue layer on one thread and its OpenMP layer (the default) on two
    threads, each in a fresh interpreter: every run-file variable bitwise equal."""
    import xarray as xr

    from tests.isph_testing import SMALL_CASE, run_isph

    (tmp_path / "case.yaml").write_text(SMALL_CASE.replace("end: 0.5", "end: 0.3"))
    monkeypatch.setenv("NUMBA_NUM_THREADS", "2")
    files = {}
    for layer, threads in (("workqueue", 1), ("omp", 2)):
        monkeypatch.setenv("NUMBA_THREADING_LAYER", layer)
        out = tmp_path / f"{layer}.nc"
        done = run_isph("run", "case.yaml", "-o", out, "--threads", threads, "-q", cwd=tmp_path)
        assert done.returncode == 0, done.stderr
        files[layer] = xr.load_dataset(out)
    a, b = files["workqueue"], files["omp"]
    assert (a.attrs["threading_layer"], a.attrs["threads"]) == ("workqueue", 1)
    assert (b.attrs["threading_layer"], b.attrs["threads"]) == ("omp", 2)
    assert a.attrs["steps"] == b.attrs["steps"] > 0
    for name in a.data_vars:
        assert np.array_equal(a[name].values, b[name].values, equal_nan=a[name].dtype.kind == "f"), name
