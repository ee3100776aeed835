"""Test helpers: a small valid case config, a runner for the real ``isph`` command, a stand-in solver.

(A module of its own with a unique name, so that tests import it unambiguously beside other conftest files.)
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
import types
from pathlib import Path

import numpy as np

from isphcli.record import ProgressInfo, RunRecord

REPO = Path(__file__).resolve().parents[1]

# A coarse single-disc descent: valid, and quick to load.
SMALL_CASE = """\
case: sdd
title: small test case
physics:
  reynolds: 39.15
  density_ratio: 1.25
  gravity: [0, -1]
domain:
  width: 4
  height: 8
bodies:
  - name: disc
    diameter: 1
    center: [2, 6]
numerics:
  scheme: WHM
  viscosity_ratio: 100
  resolution: 8
time:
  end: 0.5
  interval: 0.1
"""


# A limit only against a hang (a deadlock, a wait on something that never comes), far above any test's run time
# on a loaded machine: no test depends on how long a command takes.
HANG_GUARD_S = 3600.0


def run_isph(*args, cwd: Path, timeout: float = HANG_GUARD_S) -> subprocess.CompletedProcess:
    """The real command, in a fresh interpreter, with standard error not a terminal (as in a batch job)."""
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.run([sys.executable, "-m", "isphcli.cli", *map(str, args)], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout, env=env)


def synthetic_record(n_samples: int = 5, n_frames: int = 2, bodies=("disc",), n_particles: int = 50,
                     status: str = "completed") -> RunRecord:
    """A record shaped like the solver's, with recognisable values."""
    rng = np.random.default_rng(0)
    phase = np.zeros(n_particles, dtype=np.int8)
    body = -np.ones(n_particles, dtype=np.int32)
    phase[:10], body[:10] = 1, 0
    phase[-5:] = 2
    record = RunRecord(list(bodies), phase, body, attrs={"solver_neighbour_rebuilds": 3})
    nb = len(bodies)
    for k in range(n_samples):
        record.time.append(0.1 * k)
        for name in ("body_x", "body_y", "body_u", "body_v", "body_omega", "body_theta", "body_fx", "body_fy"):
            getattr(record, name).append(np.full(nb, float(k)))
        record.dt.append(1e-3)
        record.pressure_iterations.append(12)
        record.pressure_residual.append(5e-7)
        record.viscous_iterations.append(0)
        record.kinetic_energy.append(0.01 * k)
        record.max_divergence.append(1e-6)
        record.mean_divergence.append(2e-7)
    for k in range(n_frames):
        record.frame_time.append(0.2 * k)
        for name in ("particle_x", "particle_y", "particle_u", "particle_v", "particle_p"):
            getattr(record, name).append(rng.random(n_particles))
    record.status = status
    record.steps = 10 * n_samples
    record.wall_time_s = 2.0
    record.compile_time_s = 0.5
    record.phase_times_s = {"pressure": 0.8, "neighbours": 0.2}
    return record


def fake_simulation_module(status: str = "completed", before_step=None) -> types.ModuleType:
    """Stands in for ``isphcli.simulation``: same three functions, no physics, runs in a blink.

    ``before_step(step)`` is called before each step (a test sends itself a signal there).
    """
    module = types.ModuleType("isphcli.simulation")
    module.calls = []

    def build_setup(config):
        return None

    def describe_setup(config, setup=None):
        return {"particles": {"fluid": 40, "solid": 10, "wall": 5}, "dx": config.numerics.dx, "h": config.numerics.h}

    def run_simulation(config, *, progress=None, progress_interval_s=0.5, should_stop=None, checkpoint_path=None,
                       checkpoint_every_s=None, resume_from=None, setup=None, sink=None, final_checkpoint=False):
        module.calls.append(config)
        record = synthetic_record(n_samples=0, n_frames=0, bodies=[b.name for b in config.bodies])
        record.status = "running"
        start = time.perf_counter()
        for step in range(20):
            if before_step:
                before_step(step)
            if should_stop is not None and should_stop():
                record.status = "interrupted"
                break
            record.time.append(0.01 * step)
            for name in ("body_x", "body_y", "body_u", "body_v", "body_omega", "body_theta"):
                getattr(record, name).append(np.full(len(config.bodies), 1.0 + step))
            record.dt.append(0.01)
            record.pressure_iterations.append(3)
            record.pressure_residual.append(1e-7)
            record.steps = step + 1
            if progress is not None:
                progress(ProgressInfo(0.01 * step, config.time.end, step, 0.01, record.particles,
                                      time.perf_counter() - start, 1e5, 3))
        else:
            record.status = status
        record.wall_time_s = time.perf_counter() - start
        return record

    module.build_setup = build_setup
    module.describe_setup = describe_setup
    module.run_simulation = run_simulation
    return module
