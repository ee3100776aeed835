"""The run's progress lines: the ETA and the rate leave out the first step, which compiles the solver."""

from __future__ import annotations

import io
import math

from rich.console import Console

from isphcli.progress import RunReporter
from isphcli.record import ProgressInfo


def _info(time: float, step: int, elapsed: float) -> ProgressInfo:
    return ProgressInfo(time, 10.0, step, 0.01, 1000, elapsed, 1000 * step / elapsed, 5)


def test_the_first_eta_does_not_count_the_compile_time():
    out = io.StringIO()
    reporter = RunReporter(console=Console(file=out, force_terminal=False, width=200))
    assert reporter.lines
    # first step: 60 s of compiling; then 1 s per 1 % of the run (100 steps of 0.001 each)
    reporter.update(_info(0.01, 1, 60.0))
    reporter.update(_info(0.5, 50, 60.0 + 4.9))
    line = out.getvalue().strip().splitlines()[-1]
    # 4.9 s for 4.9 % of the run: 95 % left, 95 s; counting the compile time it would be 20:33
    assert "  5 %" in line and "ETA 1:35" in line, line
    assert "1e+04 particle-steps/s" in line, line  # 49 steps × 1000 particles in 4.9 s


def test_eta_is_unknown_at_the_first_report_and_zero_at_the_end():
    reporter = RunReporter(quiet=True, console=Console(file=io.StringIO()))
    assert math.isnan(reporter.eta_s(_info(0.01, 1, 60.0)))
    assert reporter.eta_s(_info(10.0, 1000, 160.0)) == 0.0


def test_the_start_line_names_an_ellipse_s_major_axis(case_file, tmp_path):
    from isphcli.config.loading import load_case
    from tests.isph_testing import SMALL_CASE

    config = load_case(case_file(SMALL_CASE.replace("    diameter: 1\n",
                                                    "    diameter: 1\n    shape: ellipse\n    aspect_ratio: 2\n")))
    out = io.StringIO()
    RunReporter(console=Console(file=out, width=300)).start(config_path=tmp_path / "case.yaml", config=config,
                                                            setup={"particles": 10}, output_path=tmp_path / "x.nc")
    assert "A/Δx = 8" in out.getvalue() and "D/Δx" not in out.getvalue()


def test_the_end_line_reports_the_divergence_and_warns(case_file, tmp_path):
    from isphcli.config.loading import load_case
    from tests.isph_testing import SMALL_CASE, synthetic_record

    config = load_case(case_file(SMALL_CASE))
    for divergence, warned in (([0.0, 0.2, 0.04], True), ([0.0, 0.02, 0.04], False)):
        record = synthetic_record(n_samples=3)
        record.max_divergence = divergence
        out = io.StringIO()
        reporter = RunReporter(console=Console(file=out, width=300))
        reporter.start(config_path=tmp_path / "case.yaml", config=config, setup={}, output_path=tmp_path / "x.nc")
        reporter.finish(record, tmp_path / "x.nc")
        line = out.getvalue().strip().splitlines()[-1]
        assert line.startswith("isph run: ∇·u: max |∇·u| ") and "of U/L = 1" in line, line
        assert ("WARNING: above 5 %" in line) is warned, line
