"""A completed run continued to a later end time (``isph run --continue RUN.nc --set time.end=T``) gives the run
file of one run straight through, bitwise; what a continuation may not change is refused with exit 2."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from isphcli.cli import app
from isphcli.output import checkpoint as ckpt
from isphcli.output.runfile import read_run_file
from tests.output.test_stream import assert_same_run_file

ROOT = Path(__file__).resolve().parents[2]
# the SDD at D/Δx = 6: 8,107 particles, some 150 steps per 0.1, samples every 0.05 and frames every 0.1
SMALL = ["--set", "numerics.resolution=6", "--set", "time.interval=0.05", "--set", "time.frame_interval=0.1",
         "--threads", "1", "--quiet"]
END = 0.15


def _run(*args):
    result = CliRunner().invoke(app, ["run", *map(str, args)])
    return result


@pytest.fixture(scope="module")
def straight(tmp_path_factory):
    path = tmp_path_factory.mktemp("straight") / "straight.nc"
    result = _run(ROOT / "configs" / "sdd.yaml", "-o", path, "--set", f"time.end={END}", *SMALL)
    assert result.exit_code == 0, result.output
    return path


def _final_time(path: Path) -> float:
    with read_run_file(path) as ds:
        return float(ds.attrs["final_checkpoint_time"])


# 0.1: the steps land on the end as on a sample time, the final checkpoint holds the end itself;
# 0.07: the last steps aim at the end between two samples, the final checkpoint is the state at t = 0.05
@pytest.mark.parametrize("first_end, kept_at", [(0.1, 0.1), (0.07, 0.05)], ids=["end_on_a_sample", "end_between"])
def test_a_completed_run_continued_is_bitwise_the_run_straight_through(tmp_path, straight, first_end, kept_at):
    run = tmp_path / "run.nc"
    first = _run(ROOT / "configs" / "sdd.yaml", "-o", run, "--set", f"time.end={first_end}", *SMALL)
    assert first.exit_code == 0, first.output
    checkpoint = ckpt.checkpoint_path_for(run)
    assert checkpoint.exists() and f"final checkpoint {checkpoint}" in first.output
    assert _final_time(run) == pytest.approx(kept_at, abs=1e-12)
    with read_run_file(run) as ds:
        assert float(ds["time"].values[-1]) == pytest.approx(first_end)  # its own end sampled, as any run's
    done = _run("--continue", run, "--set", f"time.end={END}", "--threads", "1", "--quiet")
    assert done.exit_code == 0, done.output
    assert_same_run_file(straight, run, ignore=("restarts",))
    assert _final_time(run) == _final_time(straight)
    assert ckpt.checkpoint_path_for(run).exists()  # kept again, for the next continuation


def test_what_a_continuation_may_not_change_is_refused_naming_the_key(tmp_path):
    run = tmp_path / "run.nc"
    first = _run(ROOT / "configs" / "sdd.yaml", "-o", run, "--set", "time.end=0.07", *SMALL)
    assert first.exit_code == 0, first.output
    assert _final_time(run) == pytest.approx(0.05)
    before = run.read_bytes()
    for key, value in (("numerics.cfl", 0.1), ("time.interval", 0.02), ("output.particle_frames", "false")):
        refused = _run("--continue", run, "--set", f"{key}={value}", "--set", "time.end=0.1", "--quiet")
        assert refused.exit_code == 2, refused.output
        assert key in refused.output and "time.end, time.max_steps" in refused.output, refused.output
    early = _run("--continue", run, "--set", "time.end=0.03", "--quiet")
    assert early.exit_code == 2 and "time.end = 0.03 is before the checkpoint's time t = 0.05" in early.output
    shorter = _run("--continue", run, "--set", "time.end=0.06", "--quiet")  # not a continuation: a shorter run
    assert shorter.exit_code == 2 and "holds a completed run" in shorter.output, shorter.output
    # a config file given with --resume is held to the same keys
    changed = tmp_path / "changed.yaml"
    changed.write_text((ROOT / "configs" / "sdd.yaml").read_text().replace("viscosity_ratio:", "viscosity_ratio: 3 #"))
    refused = _run(changed, "--resume", ckpt.checkpoint_path_for(run), *SMALL, "--set", "time.end=0.1")
    assert refused.exit_code == 2 and "numerics.viscosity_ratio" in refused.output, refused.output
    assert run.read_bytes() == before

    bare = tmp_path / "bare.nc"
    first = _run(ROOT / "configs" / "sdd.yaml", "-o", bare, "--set", "time.end=0.02", *SMALL, "--no-final-checkpoint")
    assert first.exit_code == 0 and not ckpt.checkpoint_path_for(bare).exists(), first.output
    refused = _run("--continue", bare, "--set", "time.end=0.1", "--quiet")
    assert refused.exit_code == 2 and f"no final checkpoint {ckpt.checkpoint_path_for(bare)}" in refused.output
    missing = _run("--continue", tmp_path / "absent.nc", "--set", "time.end=0.1", "--quiet")
    assert missing.exit_code == 2 and "absent.nc" in missing.output and "no such run file" in missing.output
