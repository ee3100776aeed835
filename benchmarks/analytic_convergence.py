"""Errors of the analytic validation cases (isphcli/analytic.py) at three resolutions, with the observed order.

    python benchmarks/analytic_convergence.py [--viscous explicit|implicit] [--resolutions 10 20 40]

Poiseuille and Couette: relative L2 error of u over the fluid particles at t = 0.02, 0.05, 0.1 and at the
steady state (t = 1, Poiseuille); Taylor–Green: the kinetic-energy decay rate against 16π²/Re.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def run(name: str, **overrides):
    """Run ``configs/<name>.yaml`` with ``section__key=value`` overrides; the record of a completed run."""
    from isphcli.config.loading import load_case
    from isphcli.simulation import run_simulation

    config = load_case(ROOT / "configs" / f"{name}.yaml", {k.replace("__", "."): v for k, v in overrides.items()})
    record = run_simulation(config)
    assert record.status == "completed", record.status
    return record


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--resolutions", type=int, nargs="+", default=[10, 20, 40])
    ap.add_argument("--viscous", default="explicit", choices=["explicit", "implicit"])
    ap.add_argument("--tg-resolutions", type=int, nargs="+", default=[25, 50, 100])
    args = ap.parse_args(argv)
    from isphcli import analytic
    from isphcli.analytic import frame_at, observed_order

    times = (0.02, 0.05, 0.1)
    for case, exact in (("poiseuille", analytic.poiseuille), ("couette", analytic.couette)):
        table = []
        for n in args.resolutions:
            t0 = time.perf_counter()
            end = 1.0 if case == "poiseuille" else 0.1
            rec = run(case, numerics__resolution=n, domain__width=0.7, time__end=end, time__frame_interval=0.01,
                      numerics__viscous=args.viscous)
            fluid = rec.particle_phase == 0
            row = []
            for t in times + ((1.0,) if case == "poiseuille" else ()):
                k = frame_at(rec, t)
                row.append(analytic.relative_l2(rec.particle_u[k][fluid], exact(rec.particle_y[k][fluid], t)))
            table.append(row)
            print(f"{case:10s} n={n:3d} steps={rec.steps:6d} wall={time.perf_counter() - t0:6.1f}s  "
                  + "  ".join(f"{e:.3e}" for e in row), flush=True)
        table = np.array(table)
        labels = [f"t={t}" for t in times] + (["steady"] if case == "poiseuille" else [])
        for k, label in enumerate(labels):
            orders = observed_order(table[:, k], args.resolutions)
            print(f"{case:10s} {label:8s} errors " + " ".join(f"{e:.3e}" for e in table[:, k])
                  + "  observed order " + " ".join(f"{o:.2f}" for o in orders))
    exact_rate = 16 * np.pi ** 2 / 100.0
    for n in args.tg_resolutions:
        t0 = time.perf_counter()
        rec = run("taylor_green", numerics__resolution=n, numerics__viscous=args.viscous)
        t = np.asarray(rec.time)
        rate = -np.polyfit(t, np.log(np.asarray(rec.kinetic_energy)), 1)[0]
        print(f"taylor_green n={n:3d} steps={rec.steps:5d} wall={time.perf_counter() - t0:6.1f}s  "
              f"decay rate {rate:.5f} exact {exact_rate:.5f}  rel {rate / exact_rate - 1:+.3%}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
