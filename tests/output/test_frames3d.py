"""A 3-D run's particle frames: the run file's x, y, z, u, v, w and pressure (the 2-D names kept, z and w added;
a 2-D file unchanged), a continued run's frames bitwise the run straight through, ``isph export --vtk`` read back,
and ``isph render`` of the mid-plane slice (docs/outputs.md, docs/render.md). The run is the ten Cate config in a
box shrunk to 2.5 × 2.5 × 3 d at d/Δx = 4 (4,609 particles, walls included), to t = 0.75 in a few steps."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest
import yaml
from PIL import Image
from typer.testing import CliRunner

from isphcli.cases.space3d import setup_from_config
from isphcli.cli import app
from isphcli.config.loading import config_from_mapping
from isphcli.output import render as rnd
from isphcli.output.runfile import read_run_file, write_run_file
from isphcli.output.series import PARTICLE_FIELDS, PARTICLE_FIELDS_3D
from isphcli.particles import FLUID, SOLID
from isphcli.simulation import run_simulation
from tests.isph_testing import REPO, synthetic_record
from tests.output.test_stream import assert_same_run_file

SMALL_BOX = {"domain.width": 2.5, "domain.depth": 2.5, "domain.height": 3.0, "bodies.0.center": [1.25, 1.25, 1.8],
             "numerics.resolution": 4, "time.interval": 0.25, "time.frame_interval": 0.25,
             "output.particle_frames": True}
END = 0.75
runner = CliRunner()


def _invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


def _config(**more):
    data = yaml.safe_load((REPO / "configs" / "tencate_quick.yaml").read_text())
    return config_from_mapping(data, {**SMALL_BOX, **more}, file="tencate_quick.yaml")


def _case_file(where):
    data = yaml.safe_load((REPO / "configs" / "tencate_quick.yaml").read_text())
    for key, value in SMALL_BOX.items():
        section, name = key.split(".", 1)
        if section == "bodies":
            data["bodies"][0]["center"] = value
        else:
            data[section][name] = value
    path = where / "small3d.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.fixture(scope="module")
def run3d(tmp_path_factory):
    """The small 3-D case run by ``isph run`` to t = 0.75, frames at t = 0, 0.25, 0.5, 0.75."""
    where = tmp_path_factory.mktemp("run3d")
    path = where / "straight.nc"
    result = _invoke("run", _case_file(where), "-o", path, "--set", f"time.end={END}", "--threads", "1", "--quiet")
    assert result.exit_code == 0, result.output
    return path


# ------------------------------------------------------------------------------------- the run file


def test_a_3d_run_file_holds_x_y_z_u_v_w_and_p_per_frame(run3d):
    config = _config()
    setup = setup_from_config(config)
    with read_run_file(run3d) as ds:
        assert ds.attrs["dimension"] == 3 and ds.sizes["particle"] == setup.n == 4609
        assert ds["frame_time"].values.tolist() == pytest.approx([0.0, 0.25, 0.5, 0.75])
        for name, (units, _) in PARTICLE_FIELDS_3D.items():
            assert ds[name].dims == ("frame", "particle") and ds[name].attrs["units"] == units, name
        # the first frame is the set-up at rest, bitwise
        for name, values in (("particle_x", setup.x), ("particle_y", setup.y), ("particle_z", setup.z)):
            assert np.array_equal(ds[name].values[0], values), name
        for name in ("particle_u", "particle_v", "particle_w"):
            assert not np.any(ds[name].values[0]), name
        assert np.array_equal(ds["particle_phase"].values, setup.phase)
        # the sphere's particles in the last frame move as the rigid body of the series at that time:
        # u_i = U + Ω × (r_i − X), to round-off (the step's rigid projection sets them so)
        solid = ds["particle_phase"].values == SOLID
        r = np.stack([ds[f"particle_{a}"].values[-1][solid] for a in "xyz"], axis=1)
        u = np.stack([ds[f"particle_{a}"].values[-1][solid] for a in "uvw"], axis=1)
        ref = np.array([ds[f"body_{a}"].values[-1, 0] for a in "xyz"])
        velocity = np.array([ds[f"body_{a}"].values[-1, 0] for a in "uvw"])
        omega = np.array([ds[f"body_omega_{a}"].values[-1, 0] for a in "xyz"])
        assert ds["time"].values[-1] == ds["frame_time"].values[-1]
        assert np.max(np.abs(u - (velocity + np.cross(omega, r - ref)))) < 1e-12
        assert velocity[2] < 0 and np.all(r[:, 2] < setup.z[setup.phase == SOLID])  # it sinks


def test_the_frames_kept_in_memory_give_the_streamed_file(run3d, tmp_path):
    """``run_simulation`` with its default sink (the record's lists, z and w among them) and ``write_run_file``
    give the file ``isph run`` streamed, bitwise."""
    config = _config(**{"time.end": END})
    record = run_simulation(config)
    assert len(record.particle_z) == len(record.particle_w) == len(record.particle_x) == 4
    kept = write_run_file(record, config, tmp_path / "kept.nc")
    assert_same_run_file(run3d, kept, ignore=("final_checkpoint_time",))  # isph run keeps a final checkpoint


def test_a_2d_run_file_has_the_2d_frame_variables_only(tmp_path):
    path = write_run_file(synthetic_record(), config_from_mapping(
        yaml.safe_load((REPO / "configs" / "sdd_quick.yaml").read_text()), {}, file="sdd_quick.yaml"),
        tmp_path / "run.nc")
    with read_run_file(path) as ds:
        assert {v for v in ds.variables if v.startswith("particle_")} == {*PARTICLE_FIELDS, "particle_phase",
                                                                           "particle_body"}


def test_a_continued_3d_run_with_frames_is_bitwise_the_run_straight_through(run3d, tmp_path):
    run = tmp_path / "run.nc"
    first = _invoke("run", _case_file(tmp_path), "-o", run, "--set", "time.end=0.5", "--threads", "1", "--quiet")
    assert first.exit_code == 0, first.output
    with read_run_file(run) as ds:
        assert ds.sizes["frame"] == 3
    done = _invoke("run", "--continue", run, "--set", f"time.end={END}", "--threads", "1", "--quiet")
    assert done.exit_code == 0, done.output
    assert_same_run_file(run3d, run, ignore=("restarts",))


# ------------------------------------------------------------------------------------- VTK


def test_vtk_export_of_a_3d_run_reads_back(run3d, tmp_path):
    import meshio

    result = _invoke("export", run3d, "--vtk", tmp_path)
    assert result.exit_code == 0, result.output
    collection = ET.parse(tmp_path / "straight.pvd").getroot()
    entries = collection.findall("./Collection/DataSet")
    with read_run_file(run3d) as ds:
        assert [float(e.get("timestep")) for e in entries] == pytest.approx(ds["frame_time"].values.tolist())
        for k, entry in enumerate(entries):
            mesh = meshio.read(tmp_path / entry.get("file"))
            one = {name: ds[name].values[k] for name in PARTICLE_FIELDS_3D}
            assert mesh.points.shape == (4609, 3) and len(mesh.cells[0].data) == 4609
            assert np.array_equal(mesh.points, np.column_stack([one["particle_x"], one["particle_y"],
                                                                one["particle_z"]]))
            assert np.array_equal(mesh.point_data["velocity"], np.column_stack([one["particle_u"], one["particle_v"],
                                                                                one["particle_w"]]))
            assert np.array_equal(mesh.point_data["pressure"], one["particle_p"])
            assert np.array_equal(mesh.point_data["phase"], ds["particle_phase"].values)
            assert np.array_equal(mesh.point_data["body"], ds["particle_body"].values)
        assert np.any(mesh.point_data["velocity"][:, 2] != 0.0)  # the last frame moves, along z too


# ------------------------------------------------------------------------------------- the slice


def _last(run3d):
    view = rnd.open_run(run3d)
    return view, view.frame(len(view.frame_times) - 1)


def test_the_slice_is_the_plane_through_the_sphere_s_centre(run3d):
    view, frame = _last(run3d)
    try:
        dx = view.setup.dx
        assert frame.plane_y == view.body_y[-1, 0]  # the last sample is at the frame's time
        assert np.array_equal(frame.drawn, np.flatnonzero(np.abs(frame.y - frame.plane_y) <= dx))
        assert np.any(view.phase[frame.drawn] == SOLID) and np.any(view.phase[frame.drawn] == FLUID)
    finally:
        view.close()


def test_plane_vorticity_of_a_rigid_rotation_is_twice_its_rate(run3d):
    """The 3-D corrected gradient (Eq. 13) is exact for a linear field: the rotation counter-clockwise in the
    x-z picture, u = −Ω (z − z_c), w = Ω (x − x_c), has ω_⊥ = ∂w/∂x − ∂u/∂z = 2Ω at every slice particle."""
    view, frame = _last(run3d)
    try:
        omega, xc, zc = 0.7, 1.25, 1.5
        frame.u, frame.v, frame.w = -omega * (frame.z - zc), np.zeros_like(frame.x), omega * (frame.x - xc)
        values = rnd.field_values(view, frame, "vorticity")
        assert values.shape == frame.drawn.shape
        assert np.allclose(values, 2 * omega, rtol=0, atol=1e-12)  # round-off: 2e-15 measured
    finally:
        view.close()


def test_vorticity_either_side_of_the_falling_sphere(run3d):
    """Fluid falls with the sphere beside it and rises farther out: ω_⊥ = ∂w/∂x − ∂u/∂z < 0 to its left and
    > 0 to its right at the centre's height, equal and opposite by the set-up's mirror symmetry in x."""
    view, frame = _last(run3d)
    try:
        values = rnd.field_values(view, frame, "vorticity")
        x, z, phase = frame.x[frame.drawn], frame.z[frame.drawn], view.phase[frame.drawn]
        xc, zc = view.body_x[-1, 0], view.body_z[-1, 0]
        band = (phase == FLUID) & (np.abs(z - zc) < 0.3)
        left, right = band & (x < xc - 0.55) & (x > xc - 1.0), band & (x > xc + 0.55) & (x < xc + 1.0)
        assert left.sum() >= 4 and right.sum() >= 4
        assert np.all(values[left] < 0) and np.all(values[right] > 0)
        # measured 0.57 % apart: the sphere's fill is not exactly mirror symmetric (its centre drifts 6e-6 in x)
        assert values[left].mean() == pytest.approx(-values[right].mean(), rel=0.01)
    finally:
        view.close()


def _rgb(path, row, col):
    with Image.open(path) as image:
        return np.asarray(image.convert("RGB"), dtype=float)[row, col] / 255.0


def test_the_phase_picture_shows_the_sphere_where_it_is(run3d, tmp_path):
    result = _invoke("render", run3d, "--field", "phase", "--times", END, "--out", tmp_path, "--dpi", 100)
    assert result.exit_code == 0, result.output
    (png,) = tmp_path.glob("*.png")
    view, frame = _last(run3d)
    try:
        painter = rnd.FramePainter(view, "phase", (-0.5, 2.5), 100)
        xc, zc = view.body_x[-1, 0], view.body_z[-1, 0]
        assert zc < 1.8  # it has fallen
        inside, fluid, wall = (_rgb(png, *painter.pixel(*p)) for p in ((xc, zc - 0.25), (0.3, 0.5), (1.25, -0.3)))
        fluid_rgb, solid_rgb = (np.array(painter.cmap(k)[:3]) for k in (0, 1))
        painter.close()
    finally:
        view.close()
    assert np.allclose(inside, solid_rgb, atol=2 / 255)
    assert np.allclose(fluid, fluid_rgb, atol=2 / 255)
    assert np.allclose(wall, np.array(rnd.WALL_RGBA[:3]), atol=2 / 255)


def test_a_speed_pixel_is_its_nearest_particle_s_speed(run3d, tmp_path):
    """A pixel of the slice takes the speed √(u² + v² + w²) of the particle nearest to it in 3-D (found here by
    brute force), to the colour map's resolution (a thousandth of the range, and the 8-bit colour)."""
    result = _invoke("render", run3d, "--field", "speed", "--times", END, "--out", tmp_path, "--dpi", 100)
    assert result.exit_code == 0, result.output
    (png,) = tmp_path.glob("*.png")
    view, frame = _last(run3d)
    try:
        speed = np.sqrt(frame.u ** 2 + frame.v ** 2 + frame.w ** 2)
        limits = rnd.colour_limits("speed", [rnd.field_values(view, frame, "speed")], view.phase[frame.drawn])
        painter = rnd.FramePainter(view, "speed", limits, 100)
        levels = np.linspace(0.0, 1.0, 1001)
        colours = painter.cmap(levels)[:, :3]
        for x, z in ((0.8, 2.4), (1.9, 1.3), (1.25, 0.7)):
            row, col = painter.pixel(x, z)
            rgb = _rgb(png, row, col)
            shown = float(painter.norm.inverse(levels[int(np.argmin(np.sum((colours - rgb) ** 2, axis=1)))]))
            # the pixel centre in data coordinates, and its nearest particle in 3-D
            px, pz = painter.ax.transData.inverted().transform((col + 0.5, painter.fig.bbox.height - row - 0.5))
            nearest = int(np.argmin((frame.x - px) ** 2 + (frame.y - frame.plane_y) ** 2 + (frame.z - pz) ** 2))
            assert view.phase[nearest] == FLUID
            assert shown == pytest.approx(speed[nearest], abs=0.01 * limits[1])
        painter.close()
    finally:
        view.close()


@pytest.mark.parametrize("args, named", [
    (["render", "--relative", "initial"], "--relative initial"),
    (["render", "--streamlines"], "--streamlines"),
    (["export", "--grid", "{tmp}/grid.nc"], "--grid"),
])
def test_the_2d_only_options_are_refused_for_a_3d_run(run3d, tmp_path, args, named):
    command, *options = args
    options = [o.replace("{tmp}", str(tmp_path)) for o in options]
    extra = ["--out", tmp_path] if command == "render" else []
    result = _invoke(command, run3d, *options, *extra)
    assert result.exit_code == 2, result.output
    assert named in result.output and "allowed for a 3-D run" in result.output, result.output
