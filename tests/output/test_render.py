"""`isph render`: the pictures show what they should (the body where it is, vorticity of the right sign on
either side of a falling disc), the vorticity operator, the animation, and bad input answered with exit 2."""

from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

from tests.isph_testing import SMALL_CASE, synthetic_record
from isphcli.cli import app
from isphcli.config.loading import config_from_mapping
from isphcli.output import render as rnd
from isphcli.output.runfile import write_run_file

import yaml

runner = CliRunner()


def _invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


def _rgb(path, row, col):
    with Image.open(path) as image:
        return np.asarray(image.convert("RGB"), dtype=float)[row, col] / 255.0


def _value_through_colormap(painter, rgb) -> float:
    """The field value whose colour is nearest to ``rgb`` in the painter's colour map."""
    levels = np.linspace(0.0, 1.0, 1001)
    colours = painter.cmap(levels)[:, :3]
    k = int(np.argmin(np.sum((colours - rgb) ** 2, axis=1)))
    return float(painter.norm.inverse(levels[k]))


def _last_frame_and_disc(path):
    view = rnd.open_run(path)
    frame = view.frame(len(view.frame_times) - 1)
    (xc, yc, theta), = rnd.body_state(view, frame.time)
    return view, frame, xc, yc


# ------------------------------------------------------------------------------------- the operator


def test_vorticity_of_a_rigid_rotation_is_twice_its_rate():
    """The corrected gradient (Eq. 13) is exact for a linear field: u = (−Ω y, Ω x) has ω = 2Ω."""
    from isphcli.cases.builders import build

    config = config_from_mapping({"case": "hydrostatic", "domain": {"width": 2.0, "height": 2.0},
                                  "numerics": {"resolution": 10}}, {}, file="test")
    setup = build(config)
    p = setup.particles
    omega = 0.7
    u, v = -omega * (p.y - 1.0), omega * (p.x - 1.0)
    w = rnd.vorticity(p.x, p.y, u, v, p.phase, config, setup.box)
    assert np.allclose(w, 2 * omega, rtol=0, atol=1e-9)


def test_vorticity_of_the_taylor_green_vortex_across_periodic_edges():
    """u = (−cos kx sin ky, sin kx cos ky) in the periodic unit square: ω = 2k cos kx cos ky, k = 2π,
    the neighbours of edge particles found through the periodic images."""
    from isphcli.cases.builders import build

    config = config_from_mapping({"case": "taylor_green", "initial_flow": {"kind": "taylor_green"},
                                  "physics": {"reynolds": 100.0},
                                  "domain": {"width": 1.0, "height": 1.0, "periodic_x": True, "periodic_y": True},
                                  "numerics": {"resolution": 40}}, {}, file="test")
    setup = build(config)
    p = setup.particles
    w = rnd.vorticity(p.x, p.y, p.u, p.v, p.phase, config, setup.box)
    k = 2 * math.pi
    exact = 2 * k * np.cos(k * p.x) * np.cos(k * p.y)
    error = np.abs(w - exact)
    assert np.max(error) < 0.02 * 2 * k  # the kernel's smoothing error at k h = 2π/40
    edge = (p.x < 0.1) | (p.x > 0.9) | (p.y < 0.1) | (p.y > 0.9)
    assert edge.sum() > 400 and np.max(error[edge]) <= 1.001 * np.max(error[~edge])  # no worse at the edges


def test_vorticity_either_side_of_a_falling_disc(tiny_run):
    """u ≈ (0, v(x)) beside a disc falling in −y, v most negative at the disc: ω = ∂v/∂x < 0 to its left
    (smaller x), > 0 to its right, equal and opposite by the mirror symmetry of the set-up."""
    view, frame, xc, yc = _last_frame_and_disc(tiny_run)
    try:
        assert view.body_y[-1, 0] < view.body_y[0, 0] and frame.v[view.phase == 1].mean() < 0  # it falls
        w = rnd.field_values(view, frame, "vorticity")
        fluid = view.phase == 0
        band = fluid & (np.abs(frame.y - yc) < 0.25)
        left = band & (frame.x < xc - 0.55) & (frame.x > xc - 1.2)
        right = band & (frame.x > xc + 0.55) & (frame.x < xc + 1.2)
        assert left.sum() >= 10 and right.sum() >= 10
        assert np.all(w[left] < 0) and np.all(w[right] > 0)
        assert w[left].mean() == pytest.approx(-w[right].mean(), rel=1e-3)
    finally:
        view.close()


# ------------------------------------------------------------------------------------- the pictures


def test_phase_picture_shows_the_body_where_it_is(tiny_run, tmp_path):
    result = _invoke("render", tiny_run, "--field", "phase", "--times", "0.4", "--out", tmp_path, "--dpi", 100)
    assert result.exit_code == 0, result.output
    (png,) = tmp_path.glob("*.png")
    assert png.name == "tiny_phase_t0.400.png"
    view, frame, xc, yc = _last_frame_and_disc(tiny_run)
    try:
        painter = rnd.FramePainter(view, "phase", (-0.5, 2.5), 100)
        with Image.open(png) as image:
            assert image.size == (round(painter.layout.fig_w * 100), round(painter.layout.fig_h * 100))
        fluid_rgb, solid_rgb, wall_rgb = (np.array(painter.cmap(k)[:3]) for k in range(3))
        inside = _rgb(png, *painter.pixel(xc, yc - 0.25))  # half the radius below the centre (its '+' is at it)
        fluid = _rgb(png, *painter.pixel(0.5, 1.0))  # far from the disc
        wall = _rgb(png, *painter.pixel(-0.2, 4.0))  # in the left wall layers
        painter.close()
    finally:
        view.close()
    assert np.allclose(inside, solid_rgb, atol=2 / 255)
    assert np.allclose(fluid, fluid_rgb, atol=2 / 255)
    assert np.allclose(wall, np.array(rnd.WALL_RGBA[:3]), atol=2 / 255) or np.allclose(wall, wall_rgb, atol=2 / 255)
    assert not np.allclose(inside, fluid, atol=0.1)


def test_vorticity_picture_has_the_right_sign_either_side(tiny_run, tmp_path):
    result = _invoke("render", tiny_run, "--times", "0.4", "--out", tmp_path, "--dpi", 100)
    assert result.exit_code == 0, result.output
    (png,) = tmp_path.glob("*vorticity*.png")
    view, frame, xc, yc = _last_frame_and_disc(tiny_run)
    try:
        w = rnd.field_values(view, frame, "vorticity")
        limits = rnd.colour_limits("vorticity", [w], view.phase)
        painter = rnd.FramePainter(view, "vorticity", limits, 100)
        values = {side: _value_through_colormap(painter, _rgb(png, *painter.pixel(xc + side * 0.65, yc)))
                  for side in (-1, 1)}
        painter.close()
    finally:
        view.close()
    assert values[-1] < -0.1 * limits[1] and values[1] > 0.1 * limits[1], (values, limits)


def test_default_frames_and_animation(tiny_run, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = _invoke("render", tiny_run, "--field", "speed")
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in (tmp_path / "tiny_speed").glob("*.png")) == [
        "tiny_speed_t0.000.png", "tiny_speed_t0.200.png", "tiny_speed_t0.400.png"]
    # --animate alone writes only the animation, of every frame
    result = _invoke("render", tiny_run, "--animate", tmp_path / "fall.gif", "--dpi", 60)
    assert result.exit_code == 0, result.output
    with Image.open(tmp_path / "fall.gif") as gif:
        assert gif.n_frames == 3
    assert not (tmp_path / "tiny_vorticity").exists()
    assert not list(tmp_path.glob(".fall.gif*"))  # no temporary left behind


def test_mp4_without_ffmpeg_is_bad_input(tiny_run, tmp_path, monkeypatch):
    from matplotlib import animation

    monkeypatch.setattr(animation.writers, "is_available", lambda name: False)
    result = _invoke("render", tiny_run, "--animate", tmp_path / "fall.mp4")
    assert result.exit_code == 2
    assert "ffmpeg" in result.output and "fall.mp4" in result.output and ".gif" in result.output
    assert not (tmp_path / "fall.mp4").exists()


def test_choose_frames():
    times = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0])
    path = rnd.Path("run.nc")
    assert rnd.choose_frames(times, None, path) == [0, 2, 5, 8, 10]
    assert rnd.choose_frames(times[:3], None, path) == [0, 1, 2]
    assert rnd.choose_frames(times, [2.4, 2.6, 2.2], path) == [2, 3]
    assert rnd.choose_frames(times, "all", path) == list(range(11))
    with pytest.raises(rnd.RenderError, match="outside"):
        rnd.choose_frames(times, [10.5], path)


# -------------------------------------------------------------------------------------- bad input


@pytest.fixture
def frameless_run(tmp_path):
    config = config_from_mapping(yaml.safe_load(SMALL_CASE), {"output.particle_frames": False}, file="case.yaml")
    return write_run_file(synthetic_record(n_frames=0), config, tmp_path / "frameless.nc")


BAD = [
    ("unknown-field", ["--field", "vorticty"], ["tiny.nc", "'vorticty' is not a field",
                                                "allowed values: vorticity, speed, pressure"]),
    ("time-after-run", ["--times", "0.2,3"], ["tiny.nc", "t = 3 is outside", "t = 0 to 0.4"]),
    ("time-before-run", ["--times", "-1"], ["tiny.nc", "outside"]),
    ("time-not-a-number", ["--times", "two"], ["tiny.nc", "'two' is not a number"]),
    ("animation-type", ["--animate", "{dir}/x.avi"], ["tiny.nc", "x.avi", "allowed: .gif", ".mp4"]),
    ("animation-dir-missing", ["--animate", "/nonexistent_dir/x.gif"], ["does not exist"]),
    ("out-is-a-file", ["--out", "{dir}/file.txt"], ["file.txt", "is a file"]),
    ("bad-range", ["--range", "1"], ["--range", "LO,HI"]),
    ("inverted-range", ["--range", "1,0"], ["--range", "LO must be below HI"]),
    ("dpi", ["--dpi", "1"], ["--dpi", "allowed: 20 to 1200"]),
]


@pytest.mark.parametrize("args,expected", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_input_exits_2(tiny_run, tmp_path, args, expected):
    (tmp_path / "file.txt").write_text("x")
    args = [a.replace("{dir}", str(tmp_path)) for a in args]
    result = _invoke("render", tiny_run, *args)
    assert result.exit_code == 2, result.output
    for text in expected:
        assert text in result.output
    assert "Traceback" not in result.output
    assert not list(tmp_path.glob("*.png"))


def test_bad_files_exit_2(tmp_path, frameless_run):
    (tmp_path / "junk.nc").write_text("not netcdf")
    for path, expected in ((tmp_path / "missing.nc", "no such file"), (tmp_path / "junk.nc", "not a readable"),
                           (frameless_run, "no particle frames"), (tmp_path, "is a directory")):
        result = _invoke("render", path, "--out", tmp_path / "out")
        assert result.exit_code == 2, result.output
        assert str(path) in result.output and expected in result.output
        assert "Traceback" not in result.output
    assert not (tmp_path / "out").exists()


def test_a_run_without_bodies_or_walls(tmp_path):
    """The periodic Taylor-Green vortex: no bodies, no walls; pictures and info still work."""
    from tests.isph_testing import run_isph

    (tmp_path / "tg.yaml").write_text(yaml.safe_dump({
        "case": "taylor_green", "initial_flow": {"kind": "taylor_green"}, "physics": {"reynolds": 100.0},
        "domain": {"width": 1.0, "height": 1.0, "periodic_x": True, "periodic_y": True},
        "numerics": {"resolution": 16}, "time": {"end": 0.05, "interval": 0.01, "frame_interval": 0.05}}))
    result = run_isph("run", "tg.yaml", "--quiet", "--threads", "1", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    result = _invoke("render", tmp_path / "tg.nc", "--out", tmp_path / "pictures", "--animate", tmp_path / "tg.gif",
                     "--dpi", 50)
    assert result.exit_code == 0, result.output
    assert len(list((tmp_path / "pictures").glob("tg_vorticity_t*.png"))) == 2
    result = _invoke("info", tmp_path / "tg.nc")
    assert result.exit_code == 0 and "0 bodies" in result.output and "L/Δx = 16" in result.output, result.output
