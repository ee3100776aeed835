"""The run file: the layout of docs/outputs.md ("Run file"), empty records, atomic writing, and reading bad files."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
import yaml

from tests.isph_testing import synthetic_record
from isphcli import __version__
from isphcli.config.identity import config_hash, resolved_yaml
from isphcli.config.loading import load_case
from isphcli.config.models import CaseConfig
from isphcli.output.runfile import RunFileError, read_run_file, write_run_file

# docs/outputs.md, "Run file": written out here, not taken from the writer, so the test checks the writer.
CONTRACT_VARIABLES = {
    "time": ("time",),
    "body": ("body",),
    "body_x": ("time", "body"),
    "body_y": ("time", "body"),
    "body_u": ("time", "body"),
    "body_v": ("time", "body"),
    "body_omega": ("time", "body"),
    "body_theta": ("time", "body"),
    "dt": ("time",),
    "pressure_iterations": ("time",),
    "pressure_residual": ("time",),
    "frame_time": ("frame",),
    "particle_x": ("frame", "particle"),
    "particle_y": ("frame", "particle"),
    "particle_u": ("frame", "particle"),
    "particle_v": ("frame", "particle"),
    "particle_p": ("frame", "particle"),
    "particle_phase": ("particle",),
    "particle_body": ("particle",),
}
CONTRACT_ATTRIBUTES = ["case", "config", "isph_version", "created", "status", "steps", "wall_time_s", "particles",
                       "reynolds", "density_ratio", "viscosity_ratio"]


@pytest.fixture
def config(case_file) -> CaseConfig:
    return load_case(case_file())


def test_layout_matches_the_contract(tmp_path, config):
    record = synthetic_record(n_samples=5, n_frames=2, n_particles=50)
    path = write_run_file(record, config, tmp_path / "run.nc")
    with xr.open_dataset(path) as ds:
        for name, dims in CONTRACT_VARIABLES.items():
            assert name in ds.variables, name
            assert ds[name].dims == dims, name
        for name in CONTRACT_ATTRIBUTES:
            assert name in ds.attrs, name
        assert dict(ds.sizes) == {"time": 5, "body": 1, "frame": 2, "particle": 50}
        assert list(ds["body"].values) == ["disc"]
        np.testing.assert_array_equal(ds["body_y"].values[:, 0], [0, 1, 2, 3, 4])
        np.testing.assert_array_equal(ds["particle_x"].values[1], record.particle_x[1])
        np.testing.assert_array_equal(ds["particle_phase"].values, record.particle_phase)
        np.testing.assert_array_equal(ds["particle_body"].values, record.particle_body)
        assert ds["pressure_iterations"].dtype.kind == "i"
        assert ds.attrs["case"] == "sdd"
        assert ds.attrs["status"] == "completed"
        assert ds.attrs["steps"] == 50
        assert ds.attrs["particles"] == 50
        assert ds.attrs["isph_version"] == __version__
        assert ds.attrs["viscosity_ratio"] == 100 and ds.attrs["reynolds"] == 39.15
        assert ds.attrs["compile_time_s"] == 0.5
        assert ds.attrs["phase_time_s_pressure"] == 0.8
        assert ds.attrs["solver_neighbour_rebuilds"] == 3
        # The config attribute is the resolved config: it rebuilds the same case, and the hash says so.
        assert ds.attrs["config"] == resolved_yaml(config)
        assert CaseConfig.model_validate(yaml.safe_load(ds.attrs["config"])) == config
        assert ds.attrs["config_hash"] == config_hash(config)
        # The extras the record carries.
        for name in ("body_fx", "body_fy"):
            assert ds[name].dims == ("time", "body")
        for name in ("viscous_iterations", "kinetic_energy", "max_divergence"):
            assert ds[name].dims == ("time",)


def test_zero_samples_and_zero_frames_give_a_valid_file(tmp_path, config):
    record = synthetic_record(n_samples=0, n_frames=0, n_particles=20, status="failed: unstable at step 0")
    path = write_run_file(record, config, tmp_path / "empty.nc")
    with read_run_file(path) as ds:
        assert ds.sizes["time"] == 0 and ds.sizes["frame"] == 0 and ds.sizes["particle"] == 20
        assert ds["body_x"].shape == (0, 1)
        assert ds.attrs["status"] == "failed: unstable at step 0"


def test_several_bodies_and_no_compression(tmp_path, config):
    record = synthetic_record(n_samples=3, n_frames=1, bodies=("disc1", "disc2"))
    path = write_run_file(record, config.model_copy(update={"output": config.output.model_copy(
        update={"compression": False})}), tmp_path / "two.nc")
    with read_run_file(path) as ds:
        assert list(ds["body"].values) == ["disc1", "disc2"]
        assert ds["body_x"].shape == (3, 2)


def test_particle_frames_off_writes_zero_frames(tmp_path, case_file):
    config = load_case(case_file(), {"output.particle_frames": False})
    path = write_run_file(synthetic_record(n_frames=3), config, tmp_path / "noframes.nc")
    with read_run_file(path) as ds:
        assert ds.sizes["frame"] == 0
        assert ds["particle_x"].dims == ("frame", "particle")


def test_a_sample_cut_short_keeps_the_complete_samples(tmp_path, config):
    record = synthetic_record(n_samples=4)
    record.time.append(0.4)  # the run stopped between appending the time and the rest of the sample
    with read_run_file(write_run_file(record, config, tmp_path / "cut.nc")) as ds:
        assert ds.sizes["time"] == 4


def test_a_failure_while_writing_leaves_no_file_under_the_final_name(tmp_path, config, monkeypatch):
    target = tmp_path / "run.nc"
    target.write_bytes(b"the earlier run file")

    def write_half_then_fail(self, path, *args, **kwargs):
        with open(path, "wb") as f:
            f.write(b"\x89HDF\r\n half a file")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", write_half_then_fail)
    with pytest.raises(OSError, match="No space left"):
        write_run_file(synthetic_record(), config, target)
    assert target.read_bytes() == b"the earlier run file"  # untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.yaml", "run.nc"]  # and no temporary left behind

    new = tmp_path / "new.nc"
    with pytest.raises(OSError):
        write_run_file(synthetic_record(), config, new)
    assert not new.exists()


def test_written_file_has_ordinary_permissions(tmp_path, config):
    path = write_run_file(synthetic_record(), config, tmp_path / "perm.nc")
    assert path.stat().st_mode & 0o044  # readable by others, not mkstemp's 0600


def test_read_run_file_names_the_file_when_it_is_not_a_run_file(tmp_path, config):
    good = write_run_file(synthetic_record(), config, tmp_path / "good.nc")
    truncated = tmp_path / "truncated.nc"
    truncated.write_bytes(good.read_bytes()[:2000])
    text = tmp_path / "notes.nc"
    text.write_text("hello")
    other = tmp_path / "other.nc"
    xr.Dataset({"a": ("x", [1.0, 2.0])}).to_netcdf(other)

    for path, why in [(truncated, "corrupt or truncated"), (text, "corrupt or truncated"),
                      (other, "not an isph run file"), (tmp_path / "missing.nc", "no such file"),
                      (tmp_path, "is a directory")]:
        with pytest.raises(RunFileError) as info:
            read_run_file(path)
        assert str(path) in str(info.value) and why in str(info.value)


def test_the_series_table_and_the_record_name_the_same_series():
    import dataclasses

    from isphcli.output.series import PARTICLE_FIELDS, PARTICLE_FIELDS_3D, SERIES

    from isphcli.record import RunRecord

    lists = {f.name for f in dataclasses.fields(RunRecord) if f.default_factory is list}
    assert lists == {"time", "frame_time", *SERIES, *PARTICLE_FIELDS, *PARTICLE_FIELDS_3D}
    assert RunRecord([], np.zeros(0), np.zeros(0)).frame_fields == tuple(PARTICLE_FIELDS)
    assert RunRecord([], np.zeros(0), np.zeros(0), attrs={"dimension": 3}).frame_fields == tuple(PARTICLE_FIELDS_3D)
