"""Run a config from configs/ with dotted overrides, straight through the simulation API."""

from pathlib import Path

import yaml

from isphcli import analytic
from isphcli.analytic import frame_at, observed_order  # noqa: F401  (the tests import them from here)
from isphcli.config.models import CaseConfig
from isphcli.simulation import run_simulation

CONFIGS = Path(__file__).resolve().parents[2] / "configs"


def load(name: str, **overrides) -> CaseConfig:
    raw = yaml.safe_load((CONFIGS / f"{name}.yaml").read_text())
    for dotted, value in overrides.items():
        node = raw
        keys = [int(k) if k.isdigit() else k for k in dotted.split("__")]
        for k in keys[:-1]:
            node = node[k] if isinstance(k, int) else node.setdefault(k, {})
        node[keys[-1]] = value
    return CaseConfig.model_validate(raw)


def run(name: str, **overrides):
    record = run_simulation(load(name, **overrides))
    assert record.status == "completed", record.status
    return record


# the explicit predictor's own step in the channel start-ups of ``startup_errors`` (D/Δx = 20), so that every
# projection is compared at the same time error
STARTUP_STEP = {"numerics__dt_max": 3.125e-4}


def startup_errors(case: str, **overrides) -> tuple[list[float], float]:
    """The channel start-up (``poiseuille`` or ``couette``) at 20 particles across, 0.7 wide, to t = 0.1: relative L2
    errors of u over the fluid against the series solution at t = 0.02, 0.05, 0.1, and the largest |v| at the end."""
    exact = {"poiseuille": analytic.poiseuille, "couette": analytic.couette}[case]
    rec = run(case, numerics__resolution=20, domain__width=0.7, time__end=0.1, time__frame_interval=0.01, **overrides)
    fluid = rec.particle_phase == 0
    errors = []
    for t in (0.02, 0.05, 0.1):
        k = frame_at(rec, t)
        errors.append(analytic.relative_l2(rec.particle_u[k][fluid], exact(rec.particle_y[k][fluid], t)))
    return errors, float(abs(rec.particle_v[-1]).max())
