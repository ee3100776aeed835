"""`isph run` with the real solver, a few steps of a small case, through the real command."""

from __future__ import annotations

import pytest
import yaml

from tests.isph_testing import run_isph
from isphcli.output.runfile import read_run_file

pytest.importorskip("isphcli.simulation", reason="the solver is not in this tree")

# A small plane Poiseuille start-up (no bodies) and a small settling disc, a handful of steps each.
POISEUILLE = {
    "case": "poiseuille",
    "physics": {"reynolds": 1.0, "gravity": [8.0, 0.0]},
    "domain": {"width": 0.75, "height": 1.0, "periodic_x": True},
    "numerics": {"resolution": 12, "shifting": 0.0},
    "time": {"end": 1.0, "interval": 0.001, "max_steps": 5},
}


def test_run_writes_a_complete_run_file(tmp_path):
    (tmp_path / "poiseuille.yaml").write_text(yaml.safe_dump(POISEUILLE))
    result = run_isph("run", "poiseuille.yaml", "--quiet", "--threads", "1", cwd=tmp_path, timeout=300)
    assert result.returncode in (0, 1), result.stderr
    assert "Traceback" not in result.stderr
    with read_run_file(tmp_path / "poiseuille.nc") as ds:
        assert ds.attrs["steps"] >= 1
        assert ds.attrs["status"] in ("completed", "interrupted") or ds.attrs["status"].startswith("failed")
        assert ds.sizes["particle"] == ds.attrs["particles"] > 0
        assert ds.sizes["time"] >= 1
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 2 and lines[-1].startswith(f"isph run: {ds.attrs['status']}")
