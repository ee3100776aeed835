"""A 3-D config through ``run_simulation``: the set-up from the config (``cases.space3d.setup_from_config``), a few
steps of ``StepSolver3`` in the 2-D run loop, the run file's 3-D variables, and a continued run bitwise the run
straight through (docs/cases.md, ten Cate). The ten Cate configs' box is shrunk to 2.5 × 2.5 × 3 d at d/Δx = 4
(3,456 lattice sites), so that the file runs in seconds."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from isphcli.cases.space3d import setup_from_config
from isphcli.config.loading import config_from_mapping
from isphcli.output import checkpoint as ckpt
from isphcli.output.info import describe
from isphcli.output.runfile import read_run_file, write_run_file
from isphcli.particles import SOLID
from isphcli.simulation import describe_setup, run_simulation
from tests.isph_testing import REPO

SMALL_BOX = {"domain.width": 2.5, "domain.depth": 2.5, "domain.height": 3.0, "bodies.0.center": [1.25, 1.25, 1.8],
             "numerics.resolution": 4, "time.interval": 0.25}


def small_config(**more):
    data = yaml.safe_load((REPO / "configs" / "tencate_quick.yaml").read_text())
    return config_from_mapping(data, {**SMALL_BOX, **more}, file="tencate_quick.yaml")


def test_the_set_up_is_the_config_s_box_and_sphere():
    config = small_config()
    setup = setup_from_config(config)
    assert setup.fluid_box == pytest.approx((2.5, 2.5, 3.0)) and setup.dx == 0.25
    assert setup.ref[0] == pytest.approx([1.25, 1.25, 1.8])
    solid = setup.phase == SOLID
    assert np.sum(setup.volume[solid]) == pytest.approx(np.pi / 6.0)
    described = describe_setup(config, setup)
    assert described["dimension"] == 3 and described["particles"] == setup.n
    assert described["bodies"] == {"sphere": int(solid.sum())}


def test_a_3d_run_writes_the_3d_series(tmp_path):
    config = small_config(**{"time.end": 0.5})
    record = run_simulation(config)
    assert record.status == "completed" and record.steps >= 2
    path = write_run_file(record, config, tmp_path / "run.nc")
    with read_run_file(path) as ds:
        assert ds.attrs["dimension"] == 3 and list(ds["body"].values) == ["sphere"]
        for name in ("body_z", "body_w", "body_omega_x", "body_omega_y", "body_omega_z", "body_fz",
                     "body_torque_x", "body_torque_y", "body_torque_z", "body_bottom_gap"):
            assert ds[name].dims == ("time", "body"), name
        t, z, w = ds["time"].values, ds["body_z"].values[:, 0], ds["body_w"].values[:, 0]
        assert t.tolist() == pytest.approx([0.0, 0.25, 0.5])
        assert z[0] == 1.8 and w[0] == 0.0
        assert np.all(np.diff(z) < 0) and np.all(w[1:] < 0)  # it sinks
        assert ds["body_bottom_gap"].values[:, 0] == pytest.approx(z - 0.5)
        # the smallest wall gap over each sample's window: the top's (0.7 d at the release, nearer than the sides'
        # 0.75) at the window's first step, the sphere's place at the previous sample
        assert ds["body_wall_gap"].values[:, 0] == pytest.approx([0.7, *(2.5 - z[:-1])], abs=1e-12)
        assert not np.any(ds["body_contact_fz"].values) and not np.any(ds["contact_steps"].values)  # no model
        # the 2-D names keep their meaning: x, y and their velocities; ω and the torque about z; no single angle
        assert ds["body_omega"].values == pytest.approx(ds["body_omega_z"].values)
        assert np.all(np.isnan(ds["body_theta"].values))
        assert abs(ds["body_u"].values).max() < 1e-3 * abs(w).max()  # it falls straight down the axis
        assert ds.sizes["frame"] == 0 and "particle_x" in ds  # no frames: the 3-D case refuses them
        assert np.all(ds["pressure_iterations"].values[1:] > 0)
    text = describe(path)  # isph info
    assert "2.5 × 2.5 × 3 (3-D)" in text and "gravity (0, 0, -1)" in text and "z [L]" in text


def test_a_continued_3d_run_is_bitwise_the_run_straight_through(tmp_path):
    straight = run_simulation(small_config(**{"time.end": 0.75}))
    first = small_config(**{"time.end": 0.5})
    path = tmp_path / "run.ckpt.npz"
    record = run_simulation(first, checkpoint_path=path, final_checkpoint=True)
    assert record.status == "completed" and record.attrs["final_checkpoint_time"] == 0.5
    later = small_config(**{"time.end": 0.75})
    saved = ckpt.load_checkpoint(path)
    assert ckpt.check_continuation(saved, later, path) == ["time.end"]
    continued = run_simulation(later, resume_from=saved)
    assert continued.status == "completed" and continued.steps == straight.steps
    for name in ("time", "body_z", "body_w", "body_omega_x", "body_fz", "pressure_iterations"):
        assert np.array_equal(np.asarray(getattr(continued, name)), np.asarray(getattr(straight, name))), name
