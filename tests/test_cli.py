"""The ``isph`` command: bad input answered with exit code 2 and a clear message, runs and their exit codes."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
import xarray as xr
from typer.testing import CliRunner

from tests.isph_testing import HANG_GUARD_S, REPO, SMALL_CASE, run_isph, synthetic_record
from isphcli.cli import app
from isphcli.config.identity import resolved_yaml
from isphcli.config.loading import load_case
from isphcli.output.runfile import write_run_file

# ------------------------------------------------------------------------------ the bad-input corpus

TWO_DISCS = SMALL_CASE.replace(
    "  - name: disc\n    diameter: 1\n    center: [2, 6]\n",
    "  - name: disc1\n    diameter: 1\n    center: [2, 6]\n  - name: disc2\n    diameter: 1\n    center: [2.6, 6]\n",
)


def _edit(old: str, new: str) -> str:
    assert old in SMALL_CASE
    return SMALL_CASE.replace(old, new)


# (id, config text or None for "no file", extra arguments, what the message must contain)
# "{dir}" in an argument is the test's directory; the config is always case.yaml there.
BAD_INPUT = [
    ("yaml-syntax", _edit("  scheme: WHM\n", "  scheme: WHM\n   cfl: 0.1\n"), [],
     ["case.yaml:16", "YAML syntax error", "column"]),
    ("unknown-key", _edit("  scheme: WHM\n", "  schem: WHM\n"), [],
     ["case.yaml:15", "numerics.schem", "unknown key", "did you mean 'numerics.scheme'"]),
    ("unknown-section", SMALL_CASE.replace("numerics:", "numerix:"), [],
     ["case.yaml", "numerix", "did you mean 'numerics'"]),
    ("wrong-type", _edit("  viscosity_ratio: 100\n", "  viscosity_ratio: lots\n"), [],
     ["case.yaml:16", "numerics.viscosity_ratio", "'lots' is not a number"]),
    ("negative-viscosity-ratio", _edit("  viscosity_ratio: 100\n", "  viscosity_ratio: -3\n"), [],
     ["case.yaml:16", "numerics.viscosity_ratio", "out of range", "must be > 0"]),
    ("zero-resolution", _edit("  resolution: 8\n", "  resolution: 0\n"), [],
     ["case.yaml:17", "numerics.resolution", "must be ≥ 4"]),
    ("end-time-zero", _edit("  end: 0.5\n", "  end: 0\n"), [],
     ["case.yaml:19", "time.end", "must be > 0"]),
    ("unknown-enum", _edit("  scheme: WHM\n", "  scheme: XYZ\n"), [],
     ["case.yaml:15", "numerics.scheme", "'XYZ' is not an allowed value", "allowed values: WHM, WAM"]),
    ("benchmark-flow-of-a-free-label", SMALL_CASE.replace("case: sdd", "case: sdx") + "initial_flow:\n  kind: case\n",
     [], ["case.yaml:22", "initial_flow.kind", "needs `case` to name a benchmark", "case is 'sdx'",
          "allowed values: rest, uniform, linear_shear, channel_steady, rigid_rotation, taylor_green"]),
    ("empty-case-label", SMALL_CASE.replace("case: sdd", "case: ''"), [],
     ["case.yaml:1", "case", "at least 1 character"]),
    ("body-outside-domain", _edit("center: [2, 6]", "center: [9, 6]"), [],
     ["case.yaml:11", "bodies.0", "must lie inside the domain [0, 4] × [0, 8]"]),
    ("body-touching-wall", _edit("center: [2, 6]", "center: [0.5, 6]"), [],
     ["case.yaml:11", "bodies.0", "0 from the left wall (x = 0)", "clear of the walls", "Δx = 0.125",
      "centre x from 0.625 to 3.375"]),
    ("overlapping-bodies", TWO_DISCS, [],
     ["case.yaml:11", "bodies.0", "bodies.1", "overlap", "cross by 0.4",
      "smallest allowed distance between their outlines is one particle spacing, Δx = 0.125"]),
    ("ellipse-too-thin", _edit("    diameter: 1\n", "    diameter: 1\n    shape: ellipse\n    aspect_ratio: 3\n"), [],
     ["case.yaml:11", "bodies.0", "2.67 particles across its minor axis", "at least 4 particles",
      "numerics.resolution ≥ 12"]),
    ("missing-config", None, [], ["case.yaml", "no such file"]),
    ("empty-config", "", [], ["case.yaml", "empty"]),
    ("study-given-to-run", "base: other.yaml\nvary: {numerics.scheme: [WHM]}\n", [],
     ["case.yaml", "study file"]),
    ("output-dir-missing", SMALL_CASE, ["-o", "/nonexistent_dir/x.nc"],
     ["/nonexistent_dir/x.nc", "does not exist"]),
    ("output-dir-read-only", SMALL_CASE, ["-o", "{readonly}/x.nc"], ["x.nc", "cannot write"]),
    ("output-is-directory", SMALL_CASE, ["-o", "{dir}"], ["is a directory"]),
    ("set-without-equals", SMALL_CASE, ["--set", "numerics.viscosity_ratio"],
     ["--set", "numerics.viscosity_ratio", "expected KEY=VALUE"]),
    ("set-unknown-key", SMALL_CASE, ["--set", "numerics.viscosity_ratoi=10"],
     ["case.yaml", "numerics.viscosity_ratoi", "from --set", "did you mean 'numerics.viscosity_ratio'"]),
    ("set-key-in-wrong-section", SMALL_CASE, ["--set", "viscosity_ratio=10"],
     ["viscosity_ratio", "did you mean 'numerics.viscosity_ratio'"]),
    ("set-bad-value", SMALL_CASE, ["--set", "numerics.viscosity_ratio=-1"],
     ["case.yaml", "numerics.viscosity_ratio", "from --set", "must be > 0"]),
    ("set-bad-enum", SMALL_CASE, ["--set", "numerics.scheme=XYZ"],
     ["numerics.scheme", "from --set", "allowed values: WHM, WAM"]),
    ("set-bad-yaml", SMALL_CASE, ["--set", "physics.gravity=[0, -1"], ["--set", "physics.gravity", "not valid YAML"]),
    ("set-missing-body", SMALL_CASE, ["--set", "bodies.3.center=[1, 1]"], ["bodies.3", "indices 0 to 0"]),
    ("threads-too-many", SMALL_CASE, ["--threads", "100000"], ["--threads", "allowed: 1 to"]),
    # Values the models accept but that cannot run (each ended in a traceback; isphcli/config/runnable.py)
    ("infinite-resolution", _edit("  resolution: 8\n", "  resolution: .inf\n"), [],
     ["case.yaml:17", "numerics.resolution", "inf is not a finite number", "expected a finite number"]),
    ("infinite-width-from-set", SMALL_CASE, ["--set", "domain.width=.inf"],
     ["case.yaml", "domain.width", "not a finite number (from --set)"]),
    ("nan-gravity", SMALL_CASE.replace("gravity: [0, -1]", "gravity: [.nan, -1]"), [],
     ["case.yaml:6", "physics.gravity", "not a finite number"]),
    ("sample-interval-too-short", SMALL_CASE, ["--set", "time.interval=1e-12"],
     ["time.interval", "1e-12 is too short for the time loop (from --set)", "must be ≥ 1e-06"]),
    ("frame-interval-too-short", SMALL_CASE, ["--set", "time.frame_interval=1e-300"],
     ["time.frame_interval", "too short for the time loop", "must be ≥ 1e-06"]),
    ("dt-max-too-short", SMALL_CASE, ["--set", "numerics.dt_max=5e-324"],
     ["numerics.dt_max", "too short for the time loop"]),
    ("viscosity-ratio-beyond-double", _edit("  viscosity_ratio: 100\n", "  viscosity_ratio: 1e300\n"), [],
     ["case.yaml:16", "numerics.viscosity_ratio", "out of the range the solver can hold", "≤ 1e+12"]),
    ("density-ratio-beyond-double", SMALL_CASE, ["--set", "physics.density_ratio=1e-300"],
     ["physics.density_ratio", "(from --set)", "must be ≥ 1e-12 and ≤ 1e+12"]),
    ("tolerance-below-round-off", SMALL_CASE, ["--set", "numerics.pressure_tolerance=1e-300"],
     ["numerics.pressure_tolerance", "cannot be reached in double precision", "must be ≥ 2.3e-16"]),
    ("completed-run-in-the-way", SMALL_CASE, ["-o", "{completed}"],
     ["done.nc", "holds a completed run", "--overwrite"]),
    ("foreign-file-in-the-way", SMALL_CASE, ["-o", "{dir}/case.nc"],
     ["case.nc", "is not an isph run file", "--overwrite"]),
]


def _read_only_dir(tmp_path: Path) -> Path:
    """A directory this process cannot create files in (root ignores permission bits: use /sys then)."""
    d = tmp_path / "readonly"
    d.mkdir()
    d.chmod(0o555)
    try:
        (d / "probe").touch()
    except OSError:
        return d
    (d / "probe").unlink()
    if Path("/sys").is_dir() and not os.access("/sys", os.W_OK):
        return Path("/sys")
    try:
        (Path("/sys") / "isph-probe.nc").touch()
    except OSError:
        return Path("/sys")
    pytest.skip("no directory this user cannot write in")


def _snapshot(directory: Path) -> dict:
    return {p: (p.stat().st_mtime_ns, p.read_bytes()) for p in directory.rglob("*") if p.is_file()}


@pytest.mark.parametrize("text, extra, expected", [c[1:] for c in BAD_INPUT], ids=[c[0] for c in BAD_INPUT])
def test_bad_input_exits_2_with_a_clear_message_and_writes_nothing(tmp_path, text, extra, expected):
    if text is not None:
        (tmp_path / "case.yaml").write_text(text)
    # A run file from an earlier run sits at the default output path: it must survive.
    (tmp_path / "case.nc").write_bytes(b"earlier run file")
    args = [a.replace("{dir}", str(tmp_path)) for a in extra]
    if any("{completed}" in a for a in args):
        write_run_file(synthetic_record(), load_case(tmp_path / "case.yaml"), tmp_path / "done.nc")
        args = [a.replace("{completed}", str(tmp_path / "done.nc")) for a in args]
    if any("{readonly}" in a for a in args):
        readonly = _read_only_dir(tmp_path)
        args = [a.replace("{readonly}", str(readonly)) for a in args]
    before = _snapshot(tmp_path)

    result = run_isph("run", "case.yaml", *args, cwd=tmp_path)

    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr + result.stdout
    for fragment in expected:
        assert fragment in result.stderr, f"{fragment!r} missing from:\n{result.stderr}"
    assert len(result.stderr.strip().splitlines()) <= 3, result.stderr
    assert _snapshot(tmp_path) == before, "a failed start must not create or change any file"
    assert not any(p.name.endswith(".tmp") for p in tmp_path.rglob("*"))


def test_validate_bad_file_exits_2(tmp_path):
    (tmp_path / "case.yaml").write_text(SMALL_CASE.replace("scheme: WHM", "scheme: XYZ"))
    result = run_isph("validate", "case.yaml", cwd=tmp_path)
    assert result.returncode == 2
    assert "numerics.scheme" in result.stderr and "WHM, WAM" in result.stderr
    assert "Traceback" not in result.stderr
    assert result.stdout == ""


def test_usage_errors_exit_2(tmp_path):
    assert run_isph("run", cwd=tmp_path).returncode == 2  # missing CONFIG
    assert run_isph("run", "case.yaml", "--threads", "0", cwd=tmp_path).returncode == 2
    assert run_isph("frobnicate", cwd=tmp_path).returncode == 2


def test_validate_prints_the_resolved_config(tmp_path, case_file):
    path = case_file()
    result = run_isph("validate", path, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout == resolved_yaml(load_case(path))
    assert "ok:" in result.stderr


def test_validate_takes_the_same_set_overrides_as_run(tmp_path, case_file):
    path = case_file()
    result = run_isph("validate", path, "--set", "numerics.scheme=WAM", "--set", "time.end=0.2", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout == resolved_yaml(load_case(path, {"numerics.scheme": "WAM", "time.end": 0.2}))
    assert "scheme: WAM" in result.stdout and "end: 0.2" in result.stdout

    bad = run_isph("validate", path, "--set", "numerics.viscosity_ratoi=10", cwd=tmp_path)
    assert bad.returncode == 2 and bad.stdout == ""
    assert "from --set" in bad.stderr and "did you mean 'numerics.viscosity_ratio'" in bad.stderr
    cannot_run = run_isph("validate", path, "--set", "time.interval=1e-12", cwd=tmp_path)
    assert cannot_run.returncode == 2 and "time.interval" in cannot_run.stderr


def test_validate_set_applies_to_every_case_of_a_study(tmp_path, case_file):
    case_file(name="base.yaml")
    study = tmp_path / "study.yaml"
    study.write_text("base: base.yaml\nvary:\n  numerics.viscosity_ratio: [10, 100]\n")
    result = run_isph("validate", study, "--set", "numerics.scheme=WAM", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout.count("scheme: WAM") == 2 and "scheme: WHM" not in result.stdout


def test_validate_prints_its_status_after_the_yaml_on_a_line_of_its_own(tmp_path):
    # piped, standard output is block-buffered (PYTHONUNBUFFERED unset): a study's YAML spans several blocks
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    env["PYTHONPATH"] = str(REPO) + os.pathsep + env.get("PYTHONPATH", "")
    both = subprocess.run([sys.executable, "-m", "isphcli.cli", "validate", str(REPO / "studies" / "table1.yaml")],
                          cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                          timeout=HANG_GUARD_S)
    assert both.returncode == 0, both.stdout
    lines = both.stdout.splitlines()
    assert len(both.stdout) > 8192  # more than one buffer
    assert lines[-1].startswith("ok: ") and sum("ok: " in line for line in lines) == 1, lines[-3:]


def test_report_csv_creates_its_directory(tmp_path, case_file):
    run = write_run_file(synthetic_record(), load_case(case_file()), tmp_path / "r.nc")
    target = tmp_path / "new" / "deeper" / "t.csv"
    result = CliRunner().invoke(app, ["report", str(run), "--csv", str(target)])
    assert result.exit_code == 0, result.output
    assert target.read_text().splitlines()[0].startswith("case")
    (tmp_path / "plain").write_text("a file")
    blocked = CliRunner().invoke(app, ["report", str(run), "--csv", str(tmp_path / "plain" / "t.csv")])
    assert blocked.exit_code == 2
    assert "--csv" in blocked.output and "is a file; give a directory" in blocked.output


def test_the_own_case_page_shows_its_example_config_and_the_messages_validate_gives():
    page = (REPO / "docs" / "own_case.md").read_text(encoding="utf-8")
    example = REPO / "docs" / "examples" / "ellipse_shear.yaml"
    assert f"```yaml\n{example.read_text(encoding='utf-8')}```" in page
    assert CliRunner().invoke(app, ["validate", str(example)]).exit_code == 0
    for override in ("numerics.resolution=6", "bodies.0.center=[4,0.3]"):
        result = run_isph("validate", "docs/examples/ellipse_shear.yaml", "--set", override, cwd=REPO)
        assert result.returncode == 2
        assert f"--set {override}\n{result.stderr}" in page, result.stderr
    second = REPO / "docs" / "examples" / "discs_passing_shear.yaml"
    assert f"```yaml\n{second.read_text(encoding='utf-8')}```" in page
    assert CliRunner().invoke(app, ["validate", str(second)]).exit_code == 0


# -------------------------------------------------------------------- every shipped config and study

SHIPPED = sorted((REPO / "configs").glob("*.yaml")) + sorted((REPO / "studies").glob("*.yaml"))


@pytest.mark.parametrize("path", SHIPPED, ids=[str(p.relative_to(REPO)) for p in SHIPPED])
def test_every_shipped_config_and_study_validates(path):
    result = CliRunner().invoke(app, ["validate", str(path)])
    assert result.exit_code == 0, result.output
    assert result.stdout.strip()


# ----------------------------------------------------------------------- runs with a stand-in solver


def _invoke(*args):
    return CliRunner().invoke(app, list(map(str, args)))


def test_run_writes_the_run_file_and_exits_0(tmp_path, case_file, fake_solver, monkeypatch):
    monkeypatch.chdir(tmp_path)
    fake_solver()
    path = case_file()
    result = _invoke("run", path)
    assert result.exit_code == 0, result.output
    with xr.open_dataset(tmp_path / "case.nc") as ds:  # default: <config stem>.nc in the working directory
        assert ds.attrs["status"] == "completed"
        assert ds.attrs["config"] == resolved_yaml(load_case(path))
        assert ds.sizes["time"] == 20
    assert "completed" in result.stderr and "case.nc" in result.stderr


def test_set_reaches_the_simulation_and_the_run_file(tmp_path, case_file, fake_solver):
    solver = fake_solver()
    out = tmp_path / "out.nc"
    result = _invoke("run", case_file(), "-o", out, "--set", "numerics.scheme=WAM", "--set", "time.end=0.2",
                     "--set", "bodies.0.center=[2, 5]")
    assert result.exit_code == 0, result.output
    config = solver.calls[0]
    assert (config.numerics.scheme.value, config.time.end, config.bodies[0].center) == ("WAM", 0.2, (2.0, 5.0))
    with xr.open_dataset(out) as ds:
        assert "scheme: WAM" in ds.attrs["config"]


def test_output_path_from_config_is_used_and_o_wins(tmp_path, case_file, fake_solver, monkeypatch):
    monkeypatch.chdir(tmp_path)
    fake_solver()
    path = case_file(SMALL_CASE + "output:\n  path: from_config.nc\n")
    assert _invoke("run", path).exit_code == 0
    assert (tmp_path / "from_config.nc").exists()
    assert _invoke("run", path, "-o", "explicit.nc").exit_code == 0
    assert (tmp_path / "explicit.nc").exists()


def test_failed_simulation_exits_1_and_keeps_the_record(tmp_path, case_file, fake_solver):
    fake_solver(status="failed: pressure solve did not converge")
    out = tmp_path / "failed.nc"
    result = _invoke("run", case_file(), "-o", out, "--quiet")
    assert result.exit_code == 1, result.output
    with xr.open_dataset(out) as ds:
        assert ds.attrs["status"] == "failed: pressure solve did not converge"
        assert ds.sizes["time"] == 20


def test_ctrl_c_stops_the_run_writes_it_and_exits_1(tmp_path, case_file, fake_solver):
    def interrupt(step):
        if step == 5:
            os.kill(os.getpid(), signal.SIGINT)

    fake_solver(before_step=interrupt)
    out = tmp_path / "stopped.nc"
    handler_before = signal.getsignal(signal.SIGINT)
    result = _invoke("run", case_file(), "-o", out)
    assert result.exit_code == 1, result.output
    assert signal.getsignal(signal.SIGINT) is handler_before  # handlers restored
    with xr.open_dataset(out) as ds:
        assert ds.attrs["status"] == "interrupted"
        assert ds.sizes["time"] == 5  # everything up to the stop is kept
    assert "stop requested" in result.stderr


def test_second_ctrl_c_abandons_the_run_and_names_the_checkpoint_left(tmp_path, case_file, fake_solver):
    def interrupt_twice(step):
        if step == 3:
            os.kill(os.getpid(), signal.SIGINT)
            os.kill(os.getpid(), signal.SIGINT)

    fake_solver(before_step=interrupt_twice)
    out = tmp_path / "abandoned.nc"
    checkpoint = tmp_path / "abandoned.ckpt.npz"
    checkpoint.write_bytes(b"the last periodic checkpoint")
    handler_before = signal.getsignal(signal.SIGINT)
    result = _invoke("run", case_file(), "-o", out, "--quiet")
    assert result.exit_code == 130, result.output
    assert signal.getsignal(signal.SIGINT) is handler_before
    assert not out.exists()
    assert checkpoint.read_bytes() == b"the last periodic checkpoint"
    assert "abandoned by a second Ctrl-C" in result.stderr
    assert f"the last periodic checkpoint {checkpoint} is still there" in result.stderr
    assert f"isph run --resume {checkpoint}" in result.stderr

    checkpoint.unlink()
    result = _invoke("run", case_file(), "-o", out, "--quiet")
    assert result.exit_code == 130
    assert "no checkpoint" in result.stderr and "--checkpoint-every" in result.stderr


def test_rerun_refuses_to_overwrite_a_completed_run_unless_asked(tmp_path, case_file, fake_solver):
    solver = fake_solver()
    out = tmp_path / "run.nc"
    assert _invoke("run", case_file(), "-o", out, "--quiet").exit_code == 0
    before = out.read_bytes()

    again = _invoke("run", case_file(), "-o", out, "--quiet", "--set", "time.end=0.3")
    assert again.exit_code == 2
    assert "holds a completed run (20 steps)" in again.stderr and "--overwrite" in again.stderr
    assert out.read_bytes() == before and len(solver.calls) == 1  # refused before the solver ran

    forced = _invoke("run", case_file(), "-o", out, "--quiet", "--set", "time.end=0.3", "--overwrite")
    assert forced.exit_code == 0, forced.output
    with xr.open_dataset(out) as ds:
        assert "end: 0.3" in ds.attrs["config"]


def test_rerun_replaces_an_interrupted_or_failed_run_file(tmp_path, case_file, fake_solver):
    out = tmp_path / "run.nc"
    fake_solver(status="failed: pressure solve did not converge")
    assert _invoke("run", case_file(), "-o", out, "--quiet").exit_code == 1
    fake_solver()
    assert _invoke("run", case_file(), "-o", out, "--quiet").exit_code == 0
    with xr.open_dataset(out) as ds:
        assert ds.attrs["status"] == "completed"


def test_quiet_prints_only_a_start_and_an_end_line(tmp_path, case_file, fake_solver):
    fake_solver()
    result = _invoke("run", case_file(), "-o", tmp_path / "q.nc", "--quiet")
    assert result.exit_code == 0
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 2, result.stderr
    assert lines[0].startswith("isph run: sdd") and "55 particles" in lines[0]
    assert lines[1].startswith("isph run: completed") and "disc (" in lines[1] and "q.nc" in lines[1]
    assert result.stdout == ""


def test_threads_sets_numba_threads(tmp_path, case_file, fake_solver, monkeypatch):
    import numba

    fake_solver()
    seen = []
    monkeypatch.setattr(numba, "set_num_threads", seen.append)
    assert _invoke("run", case_file(), "-o", tmp_path / "t.nc", "--threads", "1").exit_code == 0
    assert seen == [1]


def test_not_implemented_case_is_bad_input(tmp_path, case_file, fake_solver):
    solver = fake_solver()

    def not_yet(config, setup=None):
        raise NotImplementedError("case 'sdd' has no builder yet")

    solver.build_setup = not_yet
    result = _invoke("run", case_file(), "-o", tmp_path / "n.nc")
    assert result.exit_code == 2
    assert "no builder yet" in result.stderr
    assert not (tmp_path / "n.nc").exists()


def test_module_entry_point_shows_help(tmp_path):
    result = run_isph("--help", cwd=tmp_path)
    assert result.returncode == 0
    assert "run" in result.stdout and "validate" in result.stdout
