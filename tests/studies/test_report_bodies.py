"""isph report for any body and any quantity: θ and ω columns, the columns a body's motion allows, observed orders
of a named quantity, path figures inside the walls, and each quantity at the sample time against each varied
parameter with the paper's Table 1 beside it. Synthetic cases and run files (no physics)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from isphcli.output.runfile import write_run_file
from isphcli.studies import report as rep
from isphcli.studies.report import CaseData, ReportInput, build_table, write_figures
from tests.isph_testing import run_isph, synthetic_record

T = np.linspace(0.0, 2.0, 21)


def _config(motion="free", resolution=8, width=4.0, height=8.0, periodic_x=False, **numerics):
    return {"domain": {"width": width, "height": height, "periodic_x": periodic_x, "periodic_y": False},
            "numerics": {"resolution": resolution, **numerics},
            "bodies": [{"name": "disc", "diameter": 1.0, "aspect_ratio": 1.0, "angle": 0.0, "motion": motion}]}


def _series(h=0.0, x0=2.0, y0=6.0):
    """A body moving down and turning; the error of every quantity is h (first order in h)."""
    return {"body_x": np.full((T.size, 1), x0), "body_y": (y0 - 0.5 * T + h)[:, None],
            "body_u": np.zeros((T.size, 1)), "body_v": np.full((T.size, 1), -0.5 + h),
            "body_omega": np.full((T.size, 1), 0.2 + h), "body_theta": (0.2 * T + h * T)[:, None],
            "body_fx": np.full((T.size, 1), 0.1), "body_fy": np.full((T.size, 1), -0.3 + h),
            "body_torque": np.full((T.size, 1), 0.01), "kinetic_energy": 0.1 + h + 0 * T}


def _case(case_id, motion="free", h=0.0, **config):
    return CaseData(case_id, f"{case_id}.nc", "completed", _config(motion, **config), ["disc"], T, _series(h),
                    {k: v for k, v in (("numerics.resolution", config.get("resolution")),) if v is not None})


def test_the_columns_are_those_the_bodys_motion_allows():
    free, turning, held = _case("free"), _case("turning", "rotating"), _case("held", "fixed")
    columns, rows = build_table(ReportInput([free, turning, held], [], 2.0, None))
    assert {"theta", "omega", "motion", "f_x", "f_y", "torque"} <= set(columns)
    by_case = {r["case"]: r for r in rows}
    assert by_case["free"]["theta"] == pytest.approx(0.4) and by_case["free"]["y_c"] == pytest.approx(5.0)
    assert by_case["turning"]["y_c"] is None and by_case["turning"]["v_c"] is None  # its centre is held
    assert by_case["turning"]["omega"] == pytest.approx(0.2) and by_case["turning"]["f_y"] == pytest.approx(-0.3)
    assert all(by_case["held"][c] is None for c in ("x_c", "y_c", "u_c", "v_c", "omega", "theta"))
    assert by_case["held"]["torque"] == pytest.approx(0.01)
    text = rep.table_csv(columns, rows).splitlines()
    assert text[0].split(",")[text[0].split(",").index("y_c")] == "y_c"
    held_cells = dict(zip(text[0].split(","), text[3].split(",")))
    assert held_cells["y_c"] == "" and held_cells["torque"] == "0.01"
    # only rotating bodies: no translation column at all, and no motion column when every body is free
    columns, _ = build_table(ReportInput([turning], [], 2.0, None))
    assert not {"x_c", "y_c", "u_c", "v_c"} & set(columns) and {"omega", "theta"} <= set(columns)
    columns, _ = build_table(ReportInput([free], [], 2.0, None))
    assert "motion" not in columns and "f_x" not in columns


def test_resolution_study_orders_of_a_named_quantity_and_of_a_rotating_bodys_rotation():
    levels = (8, 16, 32)
    turning = [_case(f"r{n}", "rotating", h=1.0 / n, resolution=n) for n in levels]
    _, rows = build_table(ReportInput(turning, ["numerics.resolution"], 2.0, None))
    finest = rows[-1]
    assert finest["order_omega"] == pytest.approx(1.0) and finest["order_theta"] == pytest.approx(1.0)
    assert "order_y_c" not in finest and rows[0]["change_omega"] == pytest.approx(1 / 8 - 1 / 16)
    free = [_case(f"f{n}", h=1.0 / n, resolution=n) for n in levels]
    data = ReportInput(free, ["numerics.resolution"], 2.0, None, quantities=rep.quantity_columns(["body_omega",
                                                                                                  "kinetic_energy"]))
    columns, rows = build_table(data)
    assert rows[-1]["order_omega"] == pytest.approx(1.0) and rows[-1]["order_kinetic_energy"] == pytest.approx(1.0)
    assert "order_y_c" not in columns  # the named quantities replace the default y_c and v_c
    assert rows[-1]["kinetic_energy"] == pytest.approx(0.1 + 1 / 32)
    assert rep.quantity_columns(["ω", "theta", "body_theta", "fy"]) == ["omega", "theta", "f_y"]
    with pytest.raises(rep.ReportError, match="'omeg' is not a quantity.*allowed: x_c, y_c"):
        rep.quantity_columns(["omeg"])


def test_quantity_on_the_command_line_and_its_errors(tmp_path):
    import yaml

    from isphcli.config.models import CaseConfig
    from tests.isph_testing import SMALL_CASE

    record = synthetic_record(n_samples=5)
    write_run_file(record, CaseConfig.model_validate(yaml.safe_load(SMALL_CASE)), tmp_path / "a.nc")
    ok = run_isph("report", tmp_path / "a.nc", "--quantity", "theta", "--quantity", "kinetic_energy", cwd=tmp_path)
    assert ok.returncode == 0, ok.stderr
    assert "kinetic_energy" in ok.stdout and "theta" in ok.stdout
    bad = run_isph("report", tmp_path / "a.nc", "--quantity", "spin", cwd=tmp_path)
    assert bad.returncode == 2 and "--quantity: 'spin'" in bad.stderr and "omega, theta" in bad.stderr
    absent = run_isph("report", tmp_path / "a.nc", "--quantity", "body_gap", cwd=tmp_path)
    assert absent.returncode == 2 and "no input records body_gap" in absent.stderr and "a.nc" in absent.stderr


def _capture(monkeypatch):
    from matplotlib.figure import Figure

    drawn = {}
    save = Figure.savefig

    def capture(fig, fname, **kw):
        drawn[getattr(fname, "name", None) or len(drawn)] = fig
        drawn.setdefault("_order", []).append(fig)
        return save(fig, fname, **kw)

    monkeypatch.setattr(Figure, "savefig", capture)
    return drawn


def test_path_figure_draws_the_walls_at_equal_scale_and_leaves_held_bodies_out(tmp_path, monkeypatch):
    drawn = _capture(monkeypatch)
    free = _case("free")
    free.series["body_y"] = (12.0 - 5.0 * T)[:, None]  # stays inside the 4 × 16 box
    free.config["domain"]["height"] = 16.0
    paths = write_figures(ReportInput([free, _case("turning", "rotating")], [], None, None), tmp_path)
    assert tmp_path / "path.png" in paths
    fig = next(f for f in drawn["_order"] if f.axes[0].get_title().startswith("body paths"))
    ax = fig.axes[0]
    assert ax.get_aspect() == 1.0
    walls = [line for line in ax.get_lines() if line.get_color() == "0.25"]
    assert len(walls) == 4  # x = 0, 4 and y = 0, 16
    lo, hi = ax.get_ylim()
    assert lo == pytest.approx(-0.32) and hi == pytest.approx(16.32)  # the walls, 2 % beyond: not stretched
    labels = [line.get_label() for line in ax.get_lines()]
    assert "turning" not in labels and any(label.startswith("free") for label in labels)
    assert len(ax.patches) == 1  # the free disc's outline at its last sample
    # a body that only rotates: no path (it would be one dot), no y_c figure (a flat line), its θ and ω drawn
    only = write_figures(ReportInput([_case("turning", "rotating")], [], None, None), tmp_path / "rot")
    assert {p.name for p in only} >= {"omega.png", "theta.png"}
    assert not {"path.png", "y_c.png", "v_c.png"} & {p.name for p in only}
    # periodic along x: no side walls
    drawn["_order"].clear()
    write_figures(ReportInput([_case("p", periodic_x=True)], [], None, None), tmp_path / "p")
    fig = next(f for f in drawn["_order"] if f.axes[0].get_title().startswith("body paths"))
    assert len([line for line in fig.axes[0].get_lines() if line.get_color() == "0.25"]) == 2


def test_table1_quantities_against_the_viscosity_ratio_beside_the_paper(tmp_path, monkeypatch):
    drawn = _capture(monkeypatch)
    cases = []
    for scheme, ratios in (("WHM", (1, 10, 100, 1000)), ("WAM", (10, 100))):
        for lam in ratios:
            c = _case(f"{scheme}{lam}", scheme=scheme, viscosity_ratio=lam)
            c.series["body_y"] = (7.0 + 0.01 * math.log10(lam) + 0.0 * T)[:, None]
            c.params = {"numerics.viscosity_ratio": lam, "numerics.scheme": scheme}
            cases.append(c)
    data = ReportInput(cases, ["numerics.viscosity_ratio", "numerics.scheme"], 1.0, "table1")
    paths = write_figures(data, tmp_path)
    assert tmp_path / "against_viscosity_ratio.png" in paths and not (tmp_path / "against_scheme.png").exists()
    fig = next(f for f in drawn["_order"] if "against viscosity_ratio" in f.axes[0].get_title())
    y_ax, v_ax = fig.axes
    assert y_ax.get_xscale() == "log" and "y_c" in y_ax.get_ylabel() and "v_c" in v_ax.get_ylabel()
    lines = {line.get_label(): line for line in y_ax.get_lines()}
    whm, wam = lines["scheme = WHM"], lines["scheme = WAM"]
    assert list(whm.get_xdata()) == [1, 10, 100, 1000] and list(wam.get_xdata()) == [10, 100]
    assert whm.get_ydata()[2] == pytest.approx(7.02)
    paper = [line for line in y_ax.get_lines() if line.get_marker() == "s"]
    values = sorted(float(v) for line in paper for v in line.get_ydata() if np.isfinite(v))
    assert values == [6.6035, 6.9818, 7.0217, 7.0262, 7.8529]  # WHM 1, 10, 100, 1000 and WAM 100; WAM 10 has none
    v_paper = sorted(float(v) for line in v_ax.get_lines() if line.get_marker() == "s" for v in line.get_ydata()
                     if np.isfinite(v))
    assert v_paper == sorted([-0.3703, -0.3578, -0.3565, -0.3562, -0.3217])
