"""isph report and study.nc from synthetic run files (no physics): Table-1 comparisons (a) and (b), the
convergence order, figures, and unreadable inputs named and skipped."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest
import xarray as xr

from isphcli.config.identity import run_identity
from isphcli.config.study import load_study
from isphcli.output.runfile import write_run_file
from isphcli.studies import report as rep
from isphcli.studies.assemble import assemble_study, union_times
from tests.isph_testing import REPO, run_isph, synthetic_record

RATES = {"viscosity_ratio=10": 0.30, "viscosity_ratio=100": 0.32, "scheme=WAM,viscosity_ratio=100": 0.28}


def _descent(rate: float, dt: float = 0.5, end: float = 40.0, spin: float = 0.0):
    record = synthetic_record(n_samples=0, n_frames=0)
    for t in np.arange(0.0, end + 1e-9, dt):
        record.time.append(float(t))
        record.body_x.append(np.array([4.0]))
        record.body_y.append(np.array([16.0 - rate * t]))
        record.body_u.append(np.array([0.0]))
        record.body_v.append(np.array([-rate]))
        record.body_omega.append(np.array([spin * math.sin(t)]))
        record.body_theta.append(np.array([0.0]))
        for name in ("body_fx", "body_fy"):
            getattr(record, name).append(np.array([0.0]))
        record.dt.append(0.01)
        record.pressure_iterations.append(5)
        record.pressure_residual.append(1e-7)
    record.status = "completed"
    return record


@pytest.fixture
def table1_study(tmp_path):
    study_file = tmp_path / "t1.yaml"
    study_file.write_text(f"""base: {REPO / 'configs' / 'sdd.yaml'}
vary:
  numerics.viscosity_ratio: [10, 100]
cases:
  - {{numerics.scheme: WAM, numerics.viscosity_ratio: 100}}
sample_time: 30
reference: table1
""")
    study = load_study(study_file)
    out = tmp_path / "out"
    for case in study.cases:
        d = out / "runs" / case.case_id
        d.mkdir(parents=True)
        # the WAM case sampled twice as often: study.nc aligns on the union of times
        dt = 0.25 if case.case_id.startswith("scheme=WAM") else 0.5
        write_run_file(_descent(RATES[case.case_id], dt=dt, spin=1e-3 if "WAM" in case.case_id else 0.0),
                       run_identity(case.config), d / "run.nc")
    assemble_study(out, study=study)
    return out


def test_study_file_stacks_cases_on_the_union_of_times(table1_study):
    with xr.open_dataset(table1_study / "study.nc") as ds:
        assert list(ds["case"].values) == list(RATES)
        assert list(ds["scheme"].values) == ["WHM", "WHM", "WAM"]
        assert list(ds["viscosity_ratio"].values) == [10.0, 100.0, 100.0]
        assert ds.sizes["time"] == 161 and ds.attrs["reference"] == "table1" and ds.attrs["sample_time"] == 30
        y = ds["body_y"].sel(body="disc").values
        assert np.isnan(y[0, 1]) and not np.isnan(y[2, 1])  # t = 0.25: only the WAM case has it
        assert list(ds["status"].values) == ["completed"] * 3


def test_union_of_times_merges_round_off():
    assert union_times([np.array([0.0, 0.1, 0.30000000000000004]), np.array([0.0, 0.3, 0.4])]).size == 4


def test_table1_report_csv_and_figures(table1_study, tmp_path):
    figs = tmp_path / "figs"
    result = run_isph("report", table1_study / "study.nc", "--csv", tmp_path / "t1.csv", "--plots", figs,
                      cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    rows = list(csv.DictReader((tmp_path / "t1.csv").open()))
    assert [r["case"] for r in rows] == list(RATES)
    for column in ("viscosity_ratio", "scheme", "status", "y_c", "v_c", "paper_y_c", "paper_v_c", "rel_diff_y_c",
                   "rel_diff_v_c", "t_pass", "v_c_at_pass", "rel_diff_v_c_at_pass"):
        assert column in rows[0], column
    paper = {"viscosity_ratio=10": (6.9818, -0.3578), "viscosity_ratio=100": (7.0217, -0.3565),
             "scheme=WAM,viscosity_ratio=100": (7.8529, -0.3217)}
    for r in rows:
        rate = RATES[r["case"]]
        py, pv = paper[r["case"]]
        assert float(r["y_c"]) == pytest.approx(16 - 30 * rate, rel=1e-5)
        assert float(r["paper_y_c"]) == py and float(r["paper_v_c"]) == pv
        assert float(r["rel_diff_y_c"]) == pytest.approx((16 - 30 * rate - py) / py, rel=1e-4)
        assert float(r["t_pass"]) == pytest.approx((16 - py) / rate, rel=1e-5)
        assert float(r["rel_diff_v_c_at_pass"]) == pytest.approx((-rate - pv) / abs(pv), rel=1e-4)
    names = sorted(p.name for p in figs.glob("*.png"))
    # x_c and θ do not move; ω of the WAM case does; the paths, forces and the solver's diagnostics are drawn from
    # the series there are; y_c and v_c at t = 30 against λ_μ (tests/studies/test_report_bodies.py)
    assert names == ["against_viscosity_ratio.png", "diagnostics.png", "forces.png", "omega.png", "path.png",
                     "v_c.png", "y_c.png"]
    import matplotlib.image as mpimg

    for p in figs.glob("*.png"):
        image = mpimg.imread(p)
        if p.name in ("y_c.png", "v_c.png", "omega.png"):
            assert image.shape[:2] == (600, 960), p  # 8 × 5 inches at 120 dpi
        assert image.reshape(-1, image.shape[-1]).std(axis=0).max() > 0.05, p  # not a single colour


def test_figures_plot_every_case_and_mark_the_papers_values(table1_study, tmp_path, monkeypatch):
    from matplotlib.figure import Figure

    drawn = {}
    save = Figure.savefig

    def capture(fig, fname, **kw):
        ax = fig.axes[0]
        drawn[ax.get_ylabel()] = [(line.get_label(), line.get_xdata(), line.get_ydata()) for line in ax.get_lines()]
        return save(fig, fname, **kw)

    monkeypatch.setattr(Figure, "savefig", capture)
    data = rep.read_inputs([table1_study / "study.nc"], warn=pytest.fail)
    written = rep.write_figures(data, tmp_path / "figs")
    assert [p.name for p in written] == ["y_c.png", "v_c.png", "omega.png", "path.png", "forces.png", "diagnostics.png",
                                         "against_viscosity_ratio.png"]
    y_label = "disc centre height y_c / D"
    curves = {label: (x, y) for label, x, y in drawn[y_label] if label in RATES}
    assert set(curves) == set(RATES)
    for case_id, rate in RATES.items():
        t, y = curves[case_id]
        assert np.allclose(y, 16 - rate * np.asarray(t), rtol=0, atol=1e-12)  # the case's own series
    marks = sorted(float(y[0]) for label, x, y in drawn[y_label]
                   if len(x) == 1 and float(x[0]) == 30.0)  # circles at the sample time
    assert marks == [6.9818, 7.0217, 7.8529]  # Table 1: WHM 10, WHM 100, WAM 100
    assert sum(1 for label, *_ in drawn[y_label] if label == "paper, Table 1") == 1


def test_unreadable_inputs_are_named_and_skipped(table1_study, tmp_path):
    good = table1_study / "runs" / "viscosity_ratio=10" / "run.nc"
    truncated = tmp_path / "truncated.nc"
    truncated.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    garbage = tmp_path / "garbage.nc"
    garbage.write_text("not a netcdf file\n")
    result = run_isph("report", good, truncated, garbage, "--sample-time", "30", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "truncated.nc" in result.stderr and "garbage.nc" in result.stderr
    assert "viscosity_ratio=10" in result.stdout and "Traceback" not in result.stderr
    nothing = run_isph("report", truncated, garbage, tmp_path / "absent.nc", cwd=tmp_path)
    assert nothing.returncode == 2 and "nothing to report" in nothing.stderr
    assert "absent.nc" in nothing.stderr


def test_observed_order():
    f = lambda h: 1.0 + 3.0 * h ** 2  # noqa: E731
    assert rep.observed_order([1 / 8, 1 / 16, 1 / 32], [f(1 / 8), f(1 / 16), f(1 / 32)]) == pytest.approx(2.0)
    assert rep.observed_order([0.2, 0.125, 0.1], [f(0.2), f(0.125), f(0.1)]) == pytest.approx(2.0, rel=1e-6)
    assert math.isnan(rep.observed_order([0.2, 0.1, 0.05], [1.0, 2.0, 1.5]))  # oscillating


def test_resolution_study_gets_changes_and_an_order():
    cases = []
    for n in (8, 12, 18, 27):
        h = 1.0 / n
        t = np.array([0.0, 1.0])
        y = np.array([[16.0], [10.0 + 2.0 * h]])
        v = np.array([[0.0], [-0.35 + 0.5 * h ** 2]])
        cases.append(rep.CaseData(f"resolution={n}", "-", "completed", {"numerics": {"resolution": n}}, ["disc"], t,
                                  {"body_y": y, "body_v": v}, {"numerics.resolution": n}))
    data = rep.ReportInput(cases, ["numerics.resolution"], 1.0, None)
    columns, rows = rep.build_table(data)
    assert "order_y_c" in columns and "change_v_c" in columns
    finest = rows[-1]
    assert finest["resolution"] == 27
    assert finest["order_y_c"] == pytest.approx(1.0, rel=1e-6)
    assert finest["order_v_c"] == pytest.approx(2.0, rel=1e-6)
    assert math.isnan(rows[0]["order_y_c"])
    assert rows[0]["change_y_c"] == pytest.approx(2.0 / 8 - 2.0 / 12)


def test_a_sweep_directory_is_read_from_its_run_files(table1_study, tmp_path):
    import json

    (table1_study / "study.nc").unlink()
    (table1_study / "sweep.json").write_text(json.dumps({
        "case_order": list(RATES), "sample_time": 30, "reference": "table1",
        "varied_keys": ["numerics.scheme", "numerics.viscosity_ratio"]}))
    result = run_isph("report", table1_study, "--csv", tmp_path / "d.csv", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    rows = list(csv.DictReader((tmp_path / "d.csv").open()))
    assert [r["case"] for r in rows] == list(RATES) and rows[2]["scheme"] == "WAM"
    assert float(rows[0]["paper_y_c"]) == 6.9818


def test_without_a_sample_time_each_case_is_read_at_its_last_sample():
    from isphcli.studies.report import CaseData, ReportInput, build_table

    t = np.array([0.0, 1.0, 2.0])
    series = {"body_y": np.array([[5.0], [4.0], [3.0]]), "body_v": np.array([[0.0], [-1.0], [-1.0]])}
    case = CaseData("a", "a.nc", "completed", {}, ["disc"], t, series)
    _, rows = build_table(ReportInput([case], [], None, None))
    assert rows[0]["sample_time"] == 2.0 and rows[0]["y_c"] == 3.0 and rows[0]["v_c"] == -1.0


def test_a_disc_settling_in_creeping_flow_is_compared_with_the_stokes_speed_of_its_box():
    from isphcli.config.loading import load_case
    from isphcli.creeping_flow import confined_translation_drag
    from isphcli.studies.report import CaseData, ReportInput, build_table

    config = load_case(REPO / "configs" / "sdd_creeping.yaml").model_dump(mode="json")
    # (λ_ρ − 1) g A Re / λ: the weight of the disc over the box's drag per unit speed and viscosity
    stokes = 0.25 * math.pi / 4.0 * 0.1 / confined_translation_drag(1.0 / 8.0, box_half_length=2.0)
    assert stokes == pytest.approx(0.0018598, rel=1e-4)
    t = np.linspace(0.0, 6.0, 61)
    t[-1] -= 1e-12  # a run's last sample time carries the round-off of its steps
    v = -1.02 * stokes * (1.0 - np.exp(-4.0 * t))
    case = CaseData("c", "c.nc", "completed", config, ["disc"], t, {"body_v": v[:, None]})
    _, (row,) = build_table(ReportInput([case], [], 6.0, "creeping_settling"))
    assert row["stokes_speed"] == pytest.approx(stokes, rel=1e-12)
    assert row["stokes_difference"] == pytest.approx(0.02, abs=1e-9)
    assert abs(row["speed_change_last_1"]) < 1e-8 and row["particle_reynolds"] == pytest.approx(1.02 * stokes * 0.1)
    off_centre = {**config, "bodies": [{**config["bodies"][0], "center": [4.0, 12.0]}]}
    _, (row,) = build_table(ReportInput([CaseData("o", "o.nc", "completed", off_centre, ["disc"], t,
                                                  {"body_v": v[:, None]})], [], 6.0, "creeping_settling"))
    assert math.isnan(row["stokes_speed"]) and math.isnan(row["stokes_difference"])


def test_the_creeping_settling_figure_plots_each_form_s_error_against_the_spacing(tmp_path):
    from isphcli.config.loading import load_case
    from isphcli.studies.report import CaseData, ReportInput, write_figures

    t = np.linspace(0.0, 6.0, 61)
    cases = []
    for form in ("stress", "laplacian"):
        for resolution in (10, 14):
            config = load_case(REPO / "configs" / "sdd_creeping.yaml", {"numerics.viscous_form": form,
                                                                         "numerics.resolution": resolution})
            v = -0.00186 * (1.0 + 0.3 / resolution) * np.ones_like(t)
            cases.append(CaseData(f"{form}{resolution}", "r.nc", "completed", config.model_dump(mode="json"),
                                  ["disc"], t, {"body_v": v[:, None]}))
    paths = write_figures(ReportInput(cases, [], 6.0, "creeping_settling"), tmp_path)
    assert tmp_path / "settling_error.png" in paths


def test_shear_cases_columns_from_the_channel_and_the_body(tmp_path):
    from isphcli.studies.report import CaseData, ReportInput, build_table, write_figures

    t = np.linspace(0.0, 40.0, 401)
    config = {"domain": {"height": 4.0}, "physics": {"wall_velocity_bottom": -1.0, "wall_velocity_top": 1.0,
                                                      "reynolds": 10.0}, "bodies": [{"diameter": 1.0}]}
    omega = -0.23 * (1.0 - np.exp(-t))
    y = 2.0 - 1.0 * np.exp(-t / 10.0)
    series = {"body_omega": omega[:, None], "body_y": y[:, None], "body_u": (-1.0 + 0.5 * y)[:, None]}
    case = CaseData("c", "c.nc", "completed", config, ["disc"], t, series)
    _, (row,) = build_table(ReportInput([case], [], None, "sdr"))
    assert row["particle_reynolds"] == pytest.approx(5.0) and row["confinement"] == 0.25
    assert row["omega_over_shear"] == pytest.approx(-0.46, rel=1e-6) and row["steady"]
    # the creeping-flow rate of a single cylinder at D/W = 0.25 (benchmarks/creeping_flow_table.py)
    assert row["stokes_confined"] == pytest.approx(-0.48207921, rel=1e-7)
    assert row["stokes_confined_difference"] == pytest.approx((0.46 - 0.48207921) / 0.48207921, rel=1e-6)
    periodic = {**config, "domain": {"height": 4.0, "width": 8.0, "periodic_x": True}}
    _, (row_p,) = build_table(ReportInput([CaseData("p", "p.nc", "completed", periodic, ["disc"], t, series)], [],
                                          None, "sdr"))
    # a row of discs 2 W apart turns a little faster than one alone
    assert -row_p["stokes_confined"] - 0.48207921 == pytest.approx(3e-4 * 0.482, rel=0.2)
    _, (row,) = build_table(ReportInput([case], [], None, "sdm"))
    # |y − 2| < 0.02 W = 0.08 from t = 10 ln(12.5) = 25.3 on; W/ΔU = 2 time units
    assert row["t_centreline_w"] == pytest.approx(25.3 / 2.0, abs=0.1)
    assert row["slip_velocity"] == pytest.approx(0.0, abs=1e-12) and row["reynolds_w"] == pytest.approx(80.0)
    paths = write_figures(ReportInput([case], [], None, "sdr"), tmp_path)
    assert (tmp_path / "omega_over_shear.png") in paths
    # the series figures of the recorded quantities only: this case has no body_v, so no empty v_c figure
    assert (tmp_path / "y_c.png") in paths and not (tmp_path / "v_c.png").exists()


def test_sed_columns_orientation_drift_and_terminal_speed(tmp_path):
    from isphcli.studies.report import CaseData, ReportInput, build_table, write_figures

    # released at 45°, turning clockwise past broadside to −10° and back to −2°; drifting out to x = 2.3 at
    # t = 50 and back; falling at 0.13 after a transient
    t = np.linspace(0.0, 100.0, 1001)
    theta = np.radians(np.interp(t, [0, 20, 30, 100], [0.0, -55.0, -47.0, -47.0]))
    x = 2.0 + 0.3 * np.sin(np.pi * t / 100.0)
    v = -0.13 * (1.0 - np.exp(-t / 5.0))
    y = 24.0 + np.concatenate(([0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))))
    config = {"bodies": [{"diameter": 1.0, "angle": 45.0, "shape": "ellipse", "aspect_ratio": 2.0}]}
    series = {"body_x": x[:, None], "body_y": y[:, None], "body_v": v[:, None], "body_theta": theta[:, None]}
    case = CaseData("e", "e.nc", "completed", config, ["ellipse"], t, series)
    _, (row,) = build_table(ReportInput([case], [], None, "sed"))
    assert row["angle_deg"] == pytest.approx(-2.0) and row["angle_from_broadside_deg"] == pytest.approx(2.0)
    assert row["angle_overshoot_deg"] == pytest.approx(10.0)
    assert row["max_drift_over_a"] == pytest.approx(0.3) and row["y_at_max_drift_over_a"] == pytest.approx(y[500])
    assert row["terminal_speed"] == pytest.approx(0.13, rel=1e-6) and row["terminal_speed_change"] == pytest.approx(1.0)
    paths = write_figures(ReportInput([case], [], None, "sed"), tmp_path)
    assert {p.name for p in paths} >= {"sed_path.png", "sed_angle.png", "sed_speed.png"}


def test_sed_columns_against_xia_et_al():
    from isphcli.studies.comparisons.sed import reference_units
    from isphcli.studies.published import XIA2009_SED, XIA2009_SED_EVENTS
    from isphcli.studies.report import CaseData, ReportInput, build_table

    # a descent that follows the digitised path and angle exactly but 0.1 A further right, at 2 % above the
    # published terminal speed
    velocity_cm_s, _ = reference_units()
    path, angle = np.array(XIA2009_SED["path"]), np.array(XIA2009_SED["angle"])
    speed = 1.02 * XIA2009_SED_EVENTS["terminal_speed_cm_s"] / velocity_cm_s
    y = np.linspace(23.9, 0.6, 2331)
    t = (23.9 - y) / speed
    v = np.full_like(t, -speed)
    x = np.interp(y, path[:, 0], path[:, 1]) + 0.1
    rows = []
    for release in (45.0, 5.0):
        theta = np.radians(np.interp(y, angle[:, 0], angle[:, 1]) - release)
        config = {"bodies": [{"diameter": 1.0, "angle": release, "shape": "ellipse", "aspect_ratio": 2.0}]}
        series = {"body_x": x[:, None], "body_y": y[:, None], "body_v": v[:, None], "body_theta": theta[:, None]}
        rows.append(build_table(ReportInput([CaseData("e", "e.nc", "completed", config, ["ellipse"], t, series)],
                                            [], None, "sed"))[1][0])
    at45, at5 = rows
    assert at45["terminal_speed_difference"] == pytest.approx(0.02, abs=1e-12)
    assert at45["terminal_speed_cm_s"] == pytest.approx(1.02 * 1.2952)
    assert at45["path_max_deviation_over_a"] == pytest.approx(0.1, abs=1e-3)
    assert abs(at45["angle_max_deviation_deg"]) < 0.05
    assert at45["ref_max_drift_over_a"] == 0.516 and at45["ref_angle_overshoot_deg"] == 17.22
    # the curves are of the 45° release: another release keeps the terminal speed comparison only
    assert at5["terminal_speed_difference"] == pytest.approx(0.02, abs=1e-12)
    assert np.isnan(at5["path_max_deviation_over_a"]) and np.isnan(at5["angle_max_deviation_deg"])
    # a bounce at the bottom ends the compared descent; it does not void the comparison
    yb = np.concatenate((y, [0.65, 0.7]))
    tb, vb = np.concatenate((t, t[-1] + [1.0, 2.0])), np.concatenate((v, [0.05, 0.05]))
    xb, thb = np.concatenate((x, [x[-1]] * 2)), np.radians(np.interp(yb, angle[:, 0], angle[:, 1]) - 45.0)
    config = {"bodies": [{"diameter": 1.0, "angle": 45.0, "shape": "ellipse", "aspect_ratio": 2.0}]}
    series = {"body_x": xb[:, None], "body_y": yb[:, None], "body_v": vb[:, None], "body_theta": thb[:, None]}
    bounced = build_table(ReportInput([CaseData("e", "e.nc", "completed", config, ["ellipse"], tb, series)],
                                      [], None, "sed"))[1][0]
    assert bounced["path_max_deviation_over_a"] == pytest.approx(0.1, abs=1e-3)


def test_an_angle_from_broadside_is_taken_mod_180():
    from isphcli.studies.comparisons.sed import from_broadside_deg

    assert [from_broadside_deg(a) for a in (0.0, 45.0, 90.0, 170.0, -170.0, 365.0, -95.0)] == \
        pytest.approx([0.0, 45.0, 90.0, 10.0, 10.0, 5.0, 85.0])


def test_terminal_table_wraps_columns_instead_of_dropping_them():
    columns = ["case", "body", "status"] + [f"quantity_{k}" for k in range(14)]
    rows = [{"case": f"c{i}", "body": "disc", "status": "completed",
             **{f"quantity_{k}": 1000.0 * k + i for k in range(14)}} for i in range(3)]
    text = rep.text_table(columns, rows, width=80)
    assert all(len(line) <= 80 for line in text.splitlines())
    for c in columns:
        assert c in text  # every column is shown, the last one too
    assert text.count("case  body") >= 2  # each block repeats the case and body columns
    assert "13002" in text
