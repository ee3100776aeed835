"""Particle fields on a grid (`isph export --grid`) and the pictures built on them (`isph render --streamlines`,
`--relative`): exact fields reproduced, a Poiseuille run against its analytic profile, bodies masked, bad
input answered with exit 2."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

from tests.isph_testing import run_isph
from isphcli.analytic import poiseuille, relative_l2
from isphcli.cases.builders import build
from isphcli.cli import app
from isphcli.config.loading import config_from_mapping
from isphcli.output import grid as grd
from isphcli.output import render as rnd

runner = CliRunner()
REPO_CONFIGS = __import__("pathlib").Path(__file__).resolve().parents[2] / "configs"


def _invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


def _channel_with_disc():
    config = config_from_mapping({"case": "sdr", "physics": {"wall_velocity_bottom": -1.0, "wall_velocity_top": 1.0},
                                  "domain": {"width": 4.0, "height": 2.0, "periodic_x": True},
                                  "bodies": [{"diameter": 0.6, "center": [2.0, 1.0]}],
                                  "numerics": {"resolution": 10}}, {}, file="test")
    return config, build(config)


def _disordered(setup, dx, seed=3):
    """The set-up's particles moved by 0.2 Δx at random (walls kept), x folded into the periodic box."""
    p = setup.particles
    rng = np.random.default_rng(seed)
    move = p.phase != rnd.WALL
    x = p.x + move * 0.2 * dx * rng.standard_normal(p.x.size)
    y = p.y + move * 0.2 * dx * rng.standard_normal(p.x.size)
    return np.mod(x, setup.box.len_x), y


def test_a_linear_field_is_reproduced_exactly_by_the_first_order_interpolation():
    """f = 0.3 + 0.8 x − 0.9 y (and a linear u(y) across the walls) on disordered particles, a disc's hole in
    them and a one-sided neighbourhood at the walls: exact at every grid point to rounding with the
    first-order correction; Shepard keeps constants exact but not the slope."""
    config, setup = _channel_with_disc()
    dx, h = config.numerics.dx, config.numerics.h
    x, y = _disordered(setup, dx)
    fluid = setup.particles.phase != rnd.WALL
    ops = rnd.particle_operators(x, y, setup.particles.phase, config, setup.box)
    grid = grd.regular_grid(config, 0.7 * dx)
    gx, gy = np.meshgrid(grid.x, grid.y)
    f = 0.3 + 0.8 * x - 0.9 * y  # x well inside the box: the fold at x = 4 lies beyond the grid points checked
    inner = (gx > 3 * h) & (gx < config.domain.width - 3 * h)
    values = (f[fluid], np.full(fluid.sum(), 2.5))
    out, used = grd.interpolate(x[fluid], y[fluid], ops.volume[fluid], values, gx, gy, setup.box, h, order=1)
    assert np.all(used == grd.FIRST_ORDER)
    exact = (0.3 + 0.8 * gx - 0.9 * gy).ravel()
    assert np.max(np.abs(out[:, 0] - exact)[inner.ravel()]) < 1e-12
    assert np.max(np.abs(out[:, 1] - 2.5)) < 1e-12
    shep, used0 = grd.interpolate(x[fluid], y[fluid], ops.volume[fluid], values, gx, gy, setup.box, h, order=0)
    assert np.all(used0 == grd.SHEPARD)
    assert np.max(np.abs(shep[:, 1] - 2.5)) < 1e-12
    # Shepard's error: the slope |∇f| = 1.2 times the offset of the weights' centroid from the point, from the
    # disorder in the bulk (measured 0.21 |∇f| Δx) and from the one-sided support at a wall (0.56 |∇f| Δx)
    error = np.abs(shep[:, 0] - exact).reshape(gx.shape)
    bulk = inner & (gy > 3 * h) & (gy < config.domain.height - 3 * h) & (np.hypot(gx - 2.0, gy - 1.0) > 0.3 + 3 * h)
    slope = np.hypot(0.8, 0.9)
    assert 0.05 * slope * dx < np.max(error[bulk]) < 0.3 * slope * dx
    assert 0.3 * slope * dx < np.max(error[inner]) < 0.7 * slope * dx


def test_linear_shear_on_a_grid_is_exact_across_the_periodic_edge():
    """u = y − 1 (periodic in x) at grid points within 3h of x = 0 and x = W, through the periodic images."""
    config, setup = _channel_with_disc()
    dx, h = config.numerics.dx, config.numerics.h
    x, y = _disordered(setup, dx, seed=5)
    fluid = setup.particles.phase != rnd.WALL
    ops = rnd.particle_operators(x, y, setup.particles.phase, config, setup.box)
    gx = np.array([0.01, 0.2, 3.8, 3.99, 4.0 + 0.2])  # the last beyond W: folded back to 0.2
    gy = np.array([0.03, 1.7, 0.4, 1.97, 1.7])
    out, used = grd.interpolate(x[fluid], y[fluid], ops.volume[fluid], (y[fluid] - 1.0,), gx, gy, setup.box, h)
    assert np.all(used == grd.FIRST_ORDER)
    assert np.max(np.abs(out[:, 0] - (gy - 1.0))) < 1e-12


@pytest.fixture(scope="module")
def poiseuille_run(tmp_path_factory):
    where = tmp_path_factory.mktemp("poiseuille_grid")
    result = run_isph("run", REPO_CONFIGS / "poiseuille.yaml", "-o", "pois.nc", "--set", "time.end=0.2",
                      "--set", "time.frame_interval=0.1", "--quiet", "--threads", "1", cwd=where)
    assert result.returncode == 0, result.stderr
    return where / "pois.nc"


def test_poiseuille_frame_on_the_grid_against_the_analytic_profile(poiseuille_run, tmp_path):
    """The start-up of plane Poiseuille flow at t = 0.2 (L/Δx = 20) exported at Δx: u within 0.3 % (relative L2)
    of the analytic profile, no worse than the particles' own 0.4 %; v ≈ 0; ω = −∂u/∂y within 4 % of its range
    (the particles' ω is one-sided at the walls)."""
    out = tmp_path / "pois_grid.nc"
    result = _invoke("export", poiseuille_run, "--grid", out, "--times", "0.2")
    assert result.exit_code == 0, result.output
    with xr.open_dataset(out) as ds:
        assert ds["u"].dims == ("time", "y", "x") and ds.sizes["time"] == 1 and ds.sizes["y"] == 20
        assert ds["u"].attrs["units"] == "U" and ds["vorticity"].attrs["units"] == "U/L"
        assert float(ds["time"][0]) == pytest.approx(0.2)
        u, v, w = (ds[k].isel(time=0).values for k in ("u", "v", "vorticity"))
        y = ds["y"].values
        assert int(ds["mask"].sum()) == 0 and np.isfinite(u).all()
    exact = np.broadcast_to(poiseuille(y, 0.2)[:, None], u.shape)
    grid_error = relative_l2(u, exact)
    view = rnd.open_run(poiseuille_run)
    try:
        frame = view.frame(len(view.frame_times) - 1)
        fluid = view.phase == rnd.FLUID
        particle_error = relative_l2(frame.u[fluid], poiseuille(frame.y[fluid], frame.time))
    finally:
        view.close()
    assert grid_error < 0.003 and grid_error < particle_error
    assert np.max(np.abs(v)) < 1e-3
    eps = 1e-6
    omega = -(poiseuille(y + eps, 0.2) - poiseuille(y - eps, 0.2)) / (2 * eps)
    interior = (y > 0.15) & (y < 0.85)
    assert np.max(np.abs(w - omega[:, None])[interior]) < 0.04 * np.ptp(omega)


def test_grid_points_inside_a_body_are_masked(tiny_run, tmp_path):
    out = tmp_path / "tiny_grid.nc"
    result = _invoke("export", tiny_run, "--grid", out, "--spacing", "0.1")
    assert result.exit_code == 0, result.output
    view = rnd.open_run(tiny_run)
    try:
        with xr.open_dataset(out) as ds:
            assert ds.sizes["time"] == len(view.frame_times) and ds.sizes["x"] == 40 and ds.sizes["y"] == 80
            gx, gy = np.meshgrid(ds["x"].values, ds["y"].values)
            for n, t in enumerate(ds["time"].values):
                (xc, yc, _), = rnd.body_state(view, float(t))
                r = np.hypot(gx - xc, gy - yc)
                mask = ds["mask"].isel(time=n).values
                assert np.array_equal(mask == grd.MASK_BODY, r < 0.5)
                for name in grd.GRID_FIELDS:
                    values = ds[name].isel(time=n).values
                    assert np.isnan(values[r < 0.5]).all() and np.isfinite(values[r >= 0.5]).all()
            assert ds.attrs["grid_spacing_x"] == pytest.approx(0.1)
    finally:
        view.close()


@pytest.mark.parametrize("args, words", [
    ([], ["--vtk", "--grid"]),
    (["--grid", "{tmp}/g.nc", "--spacing", "0"], ["--spacing", "> 0"]),
    (["--grid", "{tmp}/g.nc", "--spacing", "100"], ["--spacing", "allowed"]),
    (["--vtk", "{tmp}/v", "--spacing", "0.1"], ["--spacing", "--grid"]),
    (["--grid", "{tmp}/g.nc", "--times", "7"], ["--times", "outside"]),
    (["--grid", "{tmp}/missing/g.nc"], ["--grid", "does not exist"]),
    (["--grid", "{tmp}"], ["--grid", "directory"]),
])
def test_bad_grid_export_input_exits_2(tiny_run, tmp_path, args, words):
    result = _invoke("export", tiny_run, *[a.format(tmp=tmp_path) for a in args])
    assert result.exit_code == 2
    for word in words:
        assert word in result.output
    assert not (tmp_path / "g.nc").exists()


# ------------------------------------------------------------------------------- streamlines and --relative


@pytest.fixture(scope="module")
def shear_run(tmp_path_factory):
    """configs/sdr.yaml at D/Δx = 6 to t = 0.4: the disc held on the centreline of plane Couette flow."""
    where = tmp_path_factory.mktemp("shear_run")
    result = run_isph("run", REPO_CONFIGS / "sdr.yaml", "-o", "sdr.nc", "--set", "numerics.resolution=6",
                      "--set", "time.end=0.4", "--set", "time.frame_interval=0.2", "--quiet", "--threads", "1",
                      cwd=where)
    assert result.returncode == 0, result.stderr
    return where / "sdr.nc"


def test_relative_fields_vanish_in_the_undisturbed_flow(shear_run):
    """At t = 0 the fluid holds the linear shear u = (y − 2)/2 away from the disc: ω − ω₀ and |u − u₀| vanish there
    relative to `shear` (ω₀ = −γ̇ = −0.5) and to `initial`; at t = 0.4 the disc's disturbance shows."""
    view = rnd.open_run(shear_run)
    try:
        first, last = view.frame(0), view.frame(len(view.frame_times) - 1)
        far = (view.phase == rnd.FLUID) & (np.hypot(first.x - 4.0, first.y - 2.0) > 1.5) \
            & (first.y > 0.6) & (first.y < 3.4)
        assert far.sum() > 300
        base = rnd.undisturbed(view, "shear", first.x, first.y)
        assert np.allclose(base["vorticity"], -0.5) and np.allclose(base["u"], 0.5 * first.y - 1.0)
        for relative in ("shear", "initial"):
            w = rnd.field_values(view, first, "vorticity", relative)
            s = rnd.field_values(view, first, "speed", relative)
            assert np.max(np.abs(w[far])) < 1e-9 and np.max(s[far]) < 1e-9
        plain = rnd.field_values(view, first, "vorticity")
        assert np.allclose(plain[far], -0.5, atol=1e-9)
        near = (view.phase == rnd.FLUID) & (np.hypot(last.x - 4.0, last.y - 2.0) < 0.8)
        assert np.max(rnd.field_values(view, last, "speed", "shear")[near]) > 0.05
    finally:
        view.close()


def test_streamlines_are_drawn_relative_to_the_shear(shear_run, tmp_path):
    result = _invoke("render", shear_run, "--times", "0.4", "--relative", "shear", "--streamlines", "--out", tmp_path,
                     "--dpi", 60)
    assert result.exit_code == 0, result.output
    (png,) = tmp_path.glob("*.png")
    assert png.name == "sdr_vorticity-relative-shear_t0.400.png"
    view = rnd.open_run(shear_run)
    try:
        painter = rnd.FramePainter(view, "vorticity", (-1.0, 1.0), 60, "shear", True)
        frame = view.frame(len(view.frame_times) - 1)
        gx, gy, u, v = painter.streamline_velocity(frame)
        r = np.hypot(*np.meshgrid(gx - 4.0, gy - 2.0))
        assert np.ma.getmaskarray(u)[r < 0.45].all() and not np.ma.getmaskarray(u)[r > 0.55].any()
        # relative to the shear the flow far from the disc is nearly at rest; beside it the disc's disturbance
        speed = np.hypot(u, v)
        assert float(np.ma.max(speed[r > 2.5])) < 0.5 * float(np.ma.max(speed[(r > 0.55) & (r < 1.0)]))
        painter.draw(frame, rnd.field_values(view, frame, "vorticity", "shear"))
        assert painter.stream_artists  # the streamplot's lines and arrows
        first = list(painter.stream_artists)
        painter.draw(frame, rnd.field_values(view, frame, "vorticity", "shear"))
        assert not any(a in painter.ax.get_children() for a in first)  # redrawn, not stacked
        painter.close()
    finally:
        view.close()


@pytest.mark.parametrize("args, words", [
    (["--relative", "upstream"], ["--relative", "initial, shear, channel"]),
    (["--relative", "shear", "--field", "phase"], ["--relative", "phase", "allowed"]),
])
def test_bad_relative_exits_2(shear_run, tmp_path, args, words):
    result = _invoke("render", shear_run, "--out", tmp_path, *args)
    assert result.exit_code == 2
    for word in words:
        assert word in result.output
    assert not list(tmp_path.glob("*.png"))


def test_relative_shear_needs_sliding_walls(tiny_run, tmp_path):
    """The falling disc's box has side walls: no plane shear or channel flow, only `initial`."""
    for relative in ("shear", "channel"):
        result = _invoke("render", tiny_run, "--out", tmp_path, "--relative", relative)
        assert result.exit_code == 2 and "allowed here: initial" in result.output
    result = _invoke("render", tiny_run, "--out", tmp_path, "--relative", "initial", "--times", "0.4", "--dpi", 40)
    assert result.exit_code == 0, result.output
