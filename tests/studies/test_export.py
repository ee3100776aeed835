"""isph export: every particle frame as a .vtu with velocity, pressure, phase and body, and a .pvd index."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from isphcli.config.loading import load_case
from isphcli.output.runfile import write_run_file
from tests.isph_testing import run_isph, synthetic_record


def test_export_writes_vtu_frames_and_a_pvd(case_file, tmp_path):
    import meshio

    config = load_case(case_file())
    record = synthetic_record(n_frames=3)
    write_run_file(record, config, tmp_path / "run.nc")
    result = run_isph("export", tmp_path / "run.nc", "--vtk", tmp_path / "vtk", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    frames = sorted((tmp_path / "vtk").glob("*.vtu"))
    assert len(frames) == 3
    mesh = meshio.read(frames[1])
    assert mesh.points.shape == (50, 3)
    assert np.allclose(mesh.points[:, 0], record.particle_x[1]) and np.allclose(mesh.points[:, 1], record.particle_y[1])
    assert np.allclose(mesh.point_data["velocity"][:, 0], record.particle_u[1])
    assert np.allclose(mesh.point_data["pressure"], record.particle_p[1])
    assert list(mesh.point_data["phase"][:10]) == [1] * 10 and mesh.point_data["body"][-1] == -1
    pvd = ET.parse(next((tmp_path / "vtk").glob("*.pvd")))
    sets = pvd.getroot().findall("./Collection/DataSet")
    assert [float(d.get("timestep")) for d in sets] == [0.0, 0.2, 0.4]
    assert [d.get("file") for d in sets] == [f.name for f in frames]


def test_export_without_frames_is_bad_input(case_file, tmp_path):
    config = load_case(case_file())
    write_run_file(synthetic_record(n_frames=0), config, tmp_path / "run.nc")
    result = run_isph("export", tmp_path / "run.nc", "--vtk", tmp_path / "vtk", cwd=tmp_path)
    assert result.returncode == 2 and "no particle frames" in result.stderr
    missing = run_isph("export", tmp_path / "nope.nc", "--vtk", tmp_path / "vtk", cwd=tmp_path)
    assert missing.returncode == 2 and "nope.nc" in missing.stderr
