"""`isph info RUN.nc`: what the run was, how it ended, the final state, in one screen; bad files exit 2."""

from __future__ import annotations

import xarray as xr
from typer.testing import CliRunner

from isphcli import __version__
from isphcli.cli import app

runner = CliRunner()


def test_info_of_a_real_run(tiny_run):
    result = runner.invoke(app, ["info", str(tiny_run)])
    assert result.exit_code == 0, result.output
    text = result.output
    lines = text.strip().splitlines()
    assert len(lines) <= 24 and max(len(line) for line in lines) <= 120  # one screen
    with xr.open_dataset(tiny_run) as ds:
        phase = ds["particle_phase"].values
        counts = [int((phase == k).sum()) for k in range(3)]
        steps = int(ds.attrs["steps"])
        y_final = float(ds["body_y"].values[-1, 0])
        v_final = float(ds["body_v"].values[-1, 0])
    for expected in (str(tiny_run), "sdd", "small test case", f"{sum(counts):,}", f"{counts[0]:,} fluid",
                     f"{counts[1]:,} solid", f"{counts[2]:,} wall", "D/Δx = 8", "WHM", "λ_μ = 100", "Re = 39.15",
                     "viscous implicit", "end 0.4", "completed at t = 0.4", f"after {steps} steps",
                     f"isph {__version__}", "3 particle frames", "bodies at t = 0.4"):
        assert expected in text, expected
    body = next(line for line in lines if line.strip().startswith("disc"))
    assert f"{y_final:.5g}" in body and f"{v_final:.5g}" in body
    header = lines[lines.index(body) - 1]
    for column in ("x [L]", "y [L]", "u [U]", "v [U]", "ω [U/L]", "θ [rad]"):
        assert column in header


def test_info_of_bad_files_exits_2(tmp_path):
    (tmp_path / "junk.nc").write_text("not netcdf")
    for path, expected in ((tmp_path / "missing.nc", "no such file"), (tmp_path / "junk.nc", "not a readable")):
        result = runner.invoke(app, ["info", str(path)])
        assert result.exit_code == 2
        assert str(path) in result.output and expected in result.output
        assert "Traceback" not in result.output


def test_info_names_the_reference_length_of_the_bodies(tmp_path):
    from isphcli.config.loading import load_case
    from isphcli.output.runfile import write_run_file
    from tests.isph_testing import SMALL_CASE, synthetic_record

    ellipse = SMALL_CASE.replace("    diameter: 1\n", "    diameter: 1\n    shape: ellipse\n    aspect_ratio: 2\n")
    mixed = SMALL_CASE.replace("    center: [2, 6]\n", "    center: [2, 6]\n  - name: e\n    shape: ellipse\n"
                               "    aspect_ratio: 2\n    center: [2, 3]\n")
    for text, bodies, label in ((SMALL_CASE, ("disc",), "D/Δx = 8"), (ellipse, ("disc",), "A/Δx = 8"),
                                (mixed, ("disc", "e"), "L/Δx = 8")):
        (tmp_path / "case.yaml").write_text(text)
        path = write_run_file(synthetic_record(bodies=bodies), load_case(tmp_path / "case.yaml"), tmp_path / "r.nc")
        result = runner.invoke(app, ["info", str(path)])
        assert result.exit_code == 0, result.output
        domain = next(line for line in result.output.splitlines() if line.strip().startswith("domain"))
        assert label in domain, domain


def test_info_reports_the_divergence_against_the_flow_s_rate_and_warns_above_the_threshold(tmp_path):
    from isphcli.config.loading import load_case
    from isphcli.output.summary import DIVERGENCE_WARNING
    from isphcli.output.runfile import write_run_file
    from tests.isph_testing import SMALL_CASE, synthetic_record

    assert DIVERGENCE_WARNING == 0.05  # the value docs/render.md states
    shear = SMALL_CASE.replace("  gravity: [0, -1]\n", "  gravity: [0, 0]\n  wall_velocity_bottom: -1\n"
                               "  wall_velocity_top: 1\n")  # γ̇ = 2/8
    (tmp_path / "shear.yaml").write_text(shear)
    (tmp_path / "still.yaml").write_text(SMALL_CASE)
    loud = synthetic_record()
    loud.max_divergence = [0.5, 0.1, 0.05, 0.08, 0.02]  # the first, the initial field, is left out
    loud.mean_divergence = [0.3, 0.02, 0.01, 0.01, 0.0]  # the particles' mean at each sample
    quiet = synthetic_record()
    quiet.max_divergence = [0.5, 0.01, 0.005, 0.0125, 0.0]
    earlier = synthetic_record()  # a run file written before mean_divergence was recorded
    earlier.max_divergence = list(loud.max_divergence)
    earlier.mean_divergence = []
    lines = {}
    for name, record, config in (("loud", loud, "shear.yaml"), ("quiet", quiet, "shear.yaml"),
                                 ("still", synthetic_record(), "still.yaml"), ("earlier", earlier, "shear.yaml")):
        path = write_run_file(record, load_case(tmp_path / config), tmp_path / f"{name}.nc")
        result = runner.invoke(app, ["info", str(path)])
        assert result.exit_code == 0, result.output
        lines[name] = next(line for line in result.output.splitlines() if line.strip().startswith("∇·u"))
    assert ("max |∇·u| 0.1 = 40 % of γ̇ = 0.25, mean over the fluid particles 0.01 = 4 %; WARNING: above 5 %"
            in lines["loud"])
    assert ("max |∇·u| 0.1 = 40 % of γ̇ = 0.25, mean of the samples' max (no mean_divergence recorded) 0.0625 = 25 %"
            in lines["earlier"])
    assert "0.0125 = 5 % of γ̇ = 0.25" in lines["quiet"] and "WARNING" not in lines["quiet"]
    assert "1e-06 = 0.0001 % of U/L = 1" in lines["still"] and "WARNING" not in lines["still"]
