"""Open cases: ``case`` is an optional free label that selects nothing; the initial flow is ``initial_flow.kind``
(docs/own_case.md). And the run's mean |∇·u| over the fluid particles beside the max (docs/render.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

from isphcli.cases.builders import build, initial_fluid_velocity
from isphcli.cli import app
from isphcli.config.identity import read_resolved, resolved_yaml, state_hash
from isphcli.config.loading import load_case
from isphcli.config.models import CaseConfig, InitialFlowKind
from tests.isph_testing import SMALL_CASE, run_isph

NO_CASE = SMALL_CASE.replace("case: sdd\n", "")
SHEAR = {"physics": {"wall_velocity_bottom": -1.0, "wall_velocity_top": 1.0}, "domain": {"width": 2.0, "height": 1.0,
         "periodic_x": True}, "numerics": {"resolution": 8}}


def _config(**top) -> CaseConfig:
    return CaseConfig.model_validate({**SHEAR, **top})


def _velocity(config: CaseConfig):
    x, y = np.array([0.1, 0.3, 0.7]), np.array([0.2, 0.5, 0.9])
    return initial_fluid_velocity(config, x, y), (x, y)


def test_a_config_without_case_runs_a_few_steps_and_records_the_mean_divergence(tmp_path):
    assert "case:" not in NO_CASE
    (tmp_path / "mine.yaml").write_text(NO_CASE)
    result = run_isph("run", "mine.yaml", "--quiet", "--threads", "1", "--set", "time.max_steps=3",
                      "--set", "time.interval=0.002", "--no-final-checkpoint", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stderr.startswith("isph run: mine.yaml: "), result.stderr  # no label: none shown
    assert "mean over the fluid particles" in result.stderr, result.stderr
    with xr.open_dataset(tmp_path / "mine.nc") as ds:
        assert ds.attrs["status"] == "completed" and ds.attrs["steps"] == 3
        assert ds.attrs["case"] == ""
        peak, mean = ds["max_divergence"].values, ds["mean_divergence"].values
        assert ds["mean_divergence"].attrs["units"] == "U/L"
    assert peak.shape == mean.shape and peak.size >= 2
    assert np.all(mean <= peak)
    assert np.all(mean[1:] > 0) and np.all(mean[1:] < peak[1:])  # after the start at rest: below the largest
    info = CliRunner().invoke(app, ["info", str(tmp_path / "mine.nc")])
    assert info.exit_code == 0, info.output
    assert info.output.splitlines()[0] == f"{tmp_path / 'mine.nc'}: small test case"


def test_the_step_gives_the_mean_and_the_max_of_one_divergence_pass():
    from isphcli.particles import FLUID
    from isphcli.step import StepSolver
    from tests.validation.runner import load

    cfg = load("sdd", numerics__resolution=8, output__particle_frames=False)
    solver = StepSolver(cfg, build(cfg))
    solver.advance(solver.time_step())
    peak, mean = solver.divergence_max_mean()
    fluid = np.abs(solver.projection.div[solver.particles.phase == FLUID])
    assert peak == float(fluid.max()) == solver.divergence_max_mean()[0]
    assert mean == float(fluid.mean()) and 0 < mean < peak


def test_a_free_label_is_accepted_and_shown(tmp_path, case_file, fake_solver, monkeypatch):
    text = SMALL_CASE.replace("case: sdd", "case: my disc in a box")
    result = run_isph("validate", case_file(text), cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "ok: " in result.stderr and ": case my disc in a box, 1 body" in result.stderr
    assert "case: my disc in a box\n" in result.stdout
    assert load_case(case_file(text)).label == "my disc in a box — small test case"
    assert load_case(case_file(NO_CASE)).label == "small test case"
    monkeypatch.chdir(tmp_path)
    fake_solver()
    run = CliRunner().invoke(app, ["run", str(case_file(text)), "--quiet"])
    assert run.exit_code == 0, run.output
    assert "isph run: my disc in a box from " in run.output
    with xr.open_dataset(tmp_path / "case.nc") as ds:
        assert ds.attrs["case"] == "my disc in a box"
    info = CliRunner().invoke(app, ["info", str(tmp_path / "case.nc")])
    assert info.output.splitlines()[0].endswith(": my disc in a box — small test case"), info.output


def test_the_benchmark_names_select_no_initial_flow():
    """The default is rest whatever the label; before, sdr and sdm started sheared and taylor_green swirling."""
    for label in (None, "sdr", "sdm", "taylor_green", "a shear flow"):
        config = _config(**({"case": label} if label else {}))
        assert config.initial_flow.kind is InitialFlowKind.rest
        (u, v), _ = _velocity(config)
        assert not u.any() and not v.any()


def test_the_initial_flow_follows_its_key_whatever_the_label():
    for label in ("sdd", "my label"):
        (u, v), (x, y) = _velocity(_config(case=label, initial_flow={"kind": "linear_shear"}))
        assert np.array_equal(u, -1.0 + 2.0 * y) and not v.any()
        (u, v), (x, y) = _velocity(_config(case=label, initial_flow={"kind": "taylor_green"}))
        kx, ky = 2 * math.pi / 2.0, 2 * math.pi / 1.0
        assert np.allclose(u, -np.cos(kx * x) * np.sin(ky * y), rtol=0, atol=1e-15)
        assert np.allclose(v, np.sin(kx * x) * np.cos(ky * y), rtol=0, atol=1e-15)


@pytest.mark.parametrize("name,own", [("sdr", "linear_shear"), ("sdm", "linear_shear"),
                                      ("taylor_green", "taylor_green"), ("sdd", "rest"), ("couette", "rest")])
def test_kind_case_is_the_named_benchmark_s_own_flow_stated_in_the_resolved_config(name, own):
    """Configs and run files of earlier versions say ``initial_flow.kind: case`` (then the default); they read as
    the benchmark's flow by name and compute, and hash, as the config that names it."""
    old = _config(case=name, initial_flow={"kind": "case"})
    new = _config(case=name, initial_flow={"kind": own})
    assert old.initial_flow.kind.value == own and f"  kind: {own}\n" in resolved_yaml(old)
    assert state_hash(old) == state_hash(new)
    stored = resolved_yaml(new).replace(f"  kind: {own}\n", "  kind: case\n")
    assert "kind: case" in stored and state_hash(read_resolved(stored)) == state_hash(new)
    (u0, v0), _ = _velocity(old)
    (u1, v1), _ = _velocity(new)
    assert np.array_equal(u0, u1) and np.array_equal(v0, v1)


@pytest.mark.parametrize("label,got", [(None, "no case is given"), ("ellipse_shear", "case is 'ellipse_shear'")])
def test_kind_case_without_a_benchmark_name_exits_2_naming_the_keys_and_the_allowed_values(tmp_path, label, got):
    text = (NO_CASE if label is None else SMALL_CASE.replace("case: sdd", f"case: {label}")) \
        + "initial_flow:\n  kind: case\n"
    (tmp_path / "case.yaml").write_text(text)
    result = CliRunner().invoke(app, ["validate", str(tmp_path / "case.yaml")])
    assert result.exit_code == 2, result.output
    line = text.splitlines().index("  kind: case") + 1
    assert f"case.yaml:{line}: initial_flow.kind: 'case' (the benchmark's own initial flow) needs `case`" \
        in result.output, result.output
    assert got in result.output
    assert "allowed values: rest, uniform, linear_shear, channel_steady, rigid_rotation, taylor_green" in result.output


def test_a_label_that_is_not_text_exits_2_naming_the_key(tmp_path):
    (tmp_path / "case.yaml").write_text(SMALL_CASE.replace("case: sdd", "case: [sdd]"))
    result = CliRunner().invoke(app, ["validate", str(tmp_path / "case.yaml")])
    assert result.exit_code == 2
    assert "case.yaml:1: case:" in result.output, result.output
