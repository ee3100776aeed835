"""A tiny real run file for the render and info tests: the small falling disc, a dozen implicit steps."""

from __future__ import annotations

import pytest

from tests.isph_testing import SMALL_CASE, run_isph

TINY_RUN_ARGS = ["--set", "numerics.viscous=implicit", "--set", "time.end=0.4", "--set", "time.frame_interval=0.2",
                 "--quiet", "--threads", "1"]


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory):
    """Path of a run file of SMALL_CASE (a disc of density 1.25 released at (2, 6) in a 4 × 8 box, D/Δx = 8)
    run to t = 0.4 with frames at t = 0, 0.2 and 0.4: the disc has started to fall."""
    where = tmp_path_factory.mktemp("tiny_run")
    (where / "case.yaml").write_text(SMALL_CASE)
    result = run_isph("run", "case.yaml", "-o", "tiny.nc", *TINY_RUN_ARGS, cwd=where)
    assert result.returncode == 0, result.stderr
    return where / "tiny.nc"
