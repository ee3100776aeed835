"""The report of a sampled study: Sobol' indices of the Ishigami function through the report's code path
(a table of results), regression coefficients of a linear model, failed cases, grid × sample groups, and a
tiny sampled sweep run end to end."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
import yaml

from isphcli.config.models import Sample
from isphcli.config.sampling import design_points, sample_label
from isphcli.studies import uq
from tests.isph_testing import REPO, run_isph

PI = math.pi


def _rows(sample: Sample, f, extra=None) -> list[dict]:
    """The report's table for a model f of the sampled values: one row per design point."""
    return [{"case": sample_label(i, sample.runs), **(extra or {}), "body": "disc", **point, "y_c": f(**point)}
            for i, point in enumerate(design_points(sample))]


def _by_parameter(index: list[dict]) -> dict:
    return {r["parameter"]: r for r in index}


def ishigami(x1, x2, x3, a=7.0, b=0.1):
    return math.sin(x1) + a * math.sin(x2) ** 2 + b * x3 ** 4 * math.sin(x1)


def ishigami_indices(a=7.0, b=0.1):
    v1 = 0.5 * (1 + b * PI ** 4 / 5) ** 2
    v2 = a ** 2 / 8
    v13 = 8 * b ** 2 * PI ** 8 / 225
    v = v1 + v2 + v13
    return {"x1": (v1 / v, (v1 + v13) / v), "x2": (v2 / v, v2 / v), "x3": (0.0, v13 / v)}


def _sample(method, samples, parameters, seed=1):
    return Sample.model_validate({"method": method, "samples": samples, "seed": seed, "quantities": ["y_c"],
                                  "parameters": parameters})


def test_sobol_indices_of_the_ishigami_function_match_the_known_values():
    sample = _sample("saltelli", 1024, {f"x{i}": {"low": -PI, "high": PI} for i in (1, 2, 3)})
    stat_columns, stats, index_columns, index = uq.tables(_rows(sample, ishigami), sample, ["x1", "x2", "x3"])
    assert stats[0]["runs"] == stats[0]["planned"] == 1024 * 5
    # mean a/2 and variance of the function
    assert stats[0]["mean"] == pytest.approx(3.5, abs=0.05)
    found = _by_parameter(index)
    assert set(found) == {"x1", "x2", "x3"} and {"S1", "S1_conf", "ST", "ST_conf"} <= set(index_columns)
    for name, (s1, st) in ishigami_indices().items():
        r = found[name]
        assert r["blocks"] == 1024
        assert abs(r["S1"] - s1) <= r["S1_conf"], (name, r)
        assert abs(r["ST"] - st) <= r["ST_conf"], (name, r)
        assert r["S1_conf"] < 0.1 and r["ST_conf"] < 0.1


def test_standardized_regression_of_a_linear_model_on_a_latin_hypercube():
    sample = _sample("lhs", 64, {"a": {"low": 0, "high": 1},
                                 "b": {"distribution": "loguniform", "low": 1, "high": 100}})
    _, _, index_columns, index = uq.tables(_rows(sample, lambda a, b: 3 * a - math.log(b) / math.log(100)),
                                           sample, ["a", "b"])
    assert "S1" not in index_columns  # indices need the Saltelli design
    found = _by_parameter(index)
    # a log-uniform key enters by its log, so that the model is linear in both: SRC = ±c_j σ_j / σ_y
    assert found["a"]["SRC"] == pytest.approx(3 / math.sqrt(10), abs=0.02)
    assert found["b"]["SRC"] == pytest.approx(-1 / math.sqrt(10), abs=0.02)
    assert found["a"]["R2"] == pytest.approx(1.0)
    assert "Sobol' indices need `method: saltelli`" in uq.design_note(sample)


def test_a_failed_case_leaves_out_its_saltelli_block():
    sample = _sample("saltelli", 64, {f"x{i}": {"low": -PI, "high": PI} for i in (1, 2, 3)})
    rows = _rows(sample, ishigami)
    rows[7]["y_c"] = math.nan  # block 1 (rows 5 to 9)
    del rows[12]  # block 2: a case with no run file
    _, stats, _, index = uq.tables(rows, sample, ["x1", "x2", "x3"])
    assert stats[0]["runs"] == 64 * 5 - 2 and stats[0]["planned"] == 320
    assert {r["blocks"] for r in index} == {62}
    assert all(math.isfinite(r["S1"]) and math.isfinite(r["ST"]) for r in index)


def test_a_grid_times_sample_study_has_a_group_per_grid_point():
    sample = _sample("sobol", 16, {"x": {"low": 0, "high": 1}})
    rows = (_rows(sample, lambda x: x, {"scheme": "WHM"})
            + [dict(r, case="scheme=WAM," + r["case"]) for r in _rows(sample, lambda x: 2 * x + 1, {"scheme": "WAM"})])
    stat_columns, stats, _, index = uq.tables(rows, sample, ["numerics.scheme", "x"])
    assert stat_columns[:2] == ["scheme", "body"]
    assert [s["scheme"] for s in stats] == ["WHM", "WAM"]
    assert stats[1]["mean"] == pytest.approx(2 * stats[0]["mean"] + 1)
    assert [r["SRC"] for r in index] == pytest.approx([1.0, 1.0])


def test_a_tiny_sampled_sweep_runs_end_to_end_and_the_report_writes_the_uq_tables_and_figures(tmp_path):
    doc = {
        "base": str(REPO / "configs" / "sdd_quick.yaml"), "name": "tiny_uq",
        "set": {"time.end": 0.2, "output.particle_frames": False},
        "sample": {"method": "saltelli", "samples": 2, "seed": 4, "parameters": {
            "numerics.shifting": {"low": 0.02, "high": 0.08},
            "numerics.viscosity_ratio": {"distribution": "loguniform", "low": 30, "high": 1000}}},
        "sample_time": 0.2,
    }
    study = tmp_path / "tiny_uq.yaml"
    study.write_text(yaml.safe_dump(doc, sort_keys=False))
    out = tmp_path / "out"
    result = run_isph("sweep", study, "-o", out, "--jobs", "1", "--threads", "1", "--quiet", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    ids = [f"sample={i:03d}" for i in range(8)]
    assert sorted(p.parent.name for p in out.glob("runs/*/run.nc")) == ids
    assert json.loads((out / "sweep.json").read_text())["sample"]["method"] == "saltelli"
    import xarray as xr

    with xr.open_dataset(out / "study.nc") as ds:
        shifting = np.asarray(ds["shifting"].values)
        assert json.loads(ds.attrs["sample"])["samples"] == 2
        assert ds["viscosity_ratio"].attrs["config_key"] == "numerics.viscosity_ratio"
    for i, cid in enumerate(ids):  # the sampled values are in each case's resolved config
        config = yaml.safe_load((out / "runs" / cid / "config.yaml").read_text())
        assert config["numerics"]["shifting"] == shifting[i]

    report = run_isph("report", out, "--csv", tmp_path / "uq.csv", "--plots", tmp_path / "plots", cwd=tmp_path)
    assert report.returncode == 0, report.stderr
    assert "Saltelli design, N = 2, k = 2: 8 runs" in report.stdout
    with open(tmp_path / "uq.csv") as fh:
        table = list(csv.DictReader(fh))
    assert [r["sample"] for r in table] == [str(i) for i in range(8)]
    assert [float(r["shifting"]) for r in table] == pytest.approx(shifting.tolist(), rel=1e-5)
    with open(tmp_path / "uq_uq.csv") as fh:
        stats = list(csv.DictReader(fh))
    assert [s["quantity"] for s in stats] == ["y_c", "v_c"] and all(s["runs"] == "8" for s in stats)
    values = [float(r["v_c"]) for r in table]
    assert float(stats[1]["mean"]) == pytest.approx(np.mean(values), rel=1e-5)
    assert float(stats[1]["std"]) == pytest.approx(np.std(values, ddof=1), rel=1e-2)  # the CSV keeps 6 digits
    assert float(stats[1]["min"]) == pytest.approx(min(values), rel=1e-5)
    with open(tmp_path / "uq_sensitivity.csv") as fh:
        index = list(csv.DictReader(fh))
    assert [(r["quantity"], r["parameter"]) for r in index] == [
        (q, p) for q in ("y_c", "v_c") for p in ("shifting", "viscosity_ratio")]
    assert all(r["S1"] and r["ST"] and r["blocks"] == "2" for r in index)
    for name in ("uq_scatter.png", "uq_sensitivity.png"):
        assert (tmp_path / "plots" / name).stat().st_size > 10_000
    # the study file alone gives the same statistics
    again = run_isph("report", out / "study.nc", "--csv", tmp_path / "again.csv", cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert (tmp_path / "again_uq.csv").read_text() == (tmp_path / "uq_uq.csv").read_text()
