"""Where the memory of a step goes: numpy's allocations traced through the phases of the first steps, and the
arrays the solver holds afterwards, summed by owner (SDD box, implicit viscous predictor by default).

    python benchmarks/memory.py [--resolution 18] [--steps 2] [--viscous implicit] [--threads 1] [--shown-steps 2]

numpy reports every array's buffer to ``tracemalloc``; the run records the traced total at the end of each
phase and the peak within it (bytes per particle). The phases are the solver's own (set-up, the viscous
predictor, the pressure solve's AMG set-up, the flattening of its hierarchy into the compiled V-cycle, the rest
of the step), for the first ``--shown-steps`` steps in full and then as the highest peak of all the steps (the
support holds more pairs as the particles leave their lattice: about 11 % more by t = 30 in the SDD at D/Δx = 8,
so a long run's peak is higher than its first steps'); the set-up's transient, Python and the compiled kernels
are not numpy's and are not traced, so the peak resident memory (printed last, whole process) is higher by the
interpreter's fixed cost (about 150 MiB). The owners' sum walks the solver's attributes (one level into its helper
objects) and counts each array buffer once.
"""

from __future__ import annotations

import argparse
import sys
import tracemalloc
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]


class PhaseTrace:
    """Traced bytes at the end of each phase and the peak within it."""

    def __init__(self, n: int):
        self.n = n
        self.rows: list[tuple[str, int, int]] = []

    def mark(self, name: str) -> None:
        current, peak = tracemalloc.get_traced_memory()
        self.rows.append((name, current, peak))
        tracemalloc.reset_peak()

    def wrap(self, owner, attr: str, name: str) -> None:
        """Mark the phase before ``owner.attr`` as ``name``'s predecessor and the call itself as ``name``."""
        inner = getattr(owner, attr)

        def traced(*args, **kwargs):
            self.mark(f"before {name}")
            out = inner(*args, **kwargs)
            self.mark(name)
            return out

        setattr(owner, attr, traced)

    def report(self, shown: int) -> None:
        print(f"{'phase':58s} {'traced B/particle':>18s} {'peak within':>12s}")
        for name, current, peak in self.rows[:shown]:
            print(f"{name:58s} {current / self.n:18,.0f} {peak / self.n:12,.0f}")
        worst = max(self.rows, key=lambda r: r[2])
        print(f"highest traced peak: {worst[2] / self.n:,.0f} B/particle, in '{worst[0]}'")
        last = self.rows[-1]
        print(f"traced at the end ('{last[0]}'): {last[1] / self.n:,.0f} B/particle")


def _arrays(obj, depth: int, seen: set[int]):
    """(attribute path, bytes) of the distinct array buffers reachable from obj's attributes."""
    items = vars(obj).items() if hasattr(obj, "__dict__") else ()
    for key, value in items:
        values = value if isinstance(value, (tuple, list)) else (value,)
        for k, v in enumerate(values):
            tag = key if len(values) == 1 else f"{key}[{k}]"
            if isinstance(v, np.ndarray):
                base = v if v.base is None else v.base
                if isinstance(base, np.ndarray) and id(base) not in seen:
                    seen.add(id(base))
                    yield tag, base.nbytes
            elif depth > 0 and hasattr(v, "__dict__") and not isinstance(v, type) and type(v).__module__.startswith(
                    ("isphcli", "scipy")):
                for sub, nbytes in _arrays(v, depth - 1, seen):
                    yield f"{tag}.{sub}", nbytes


def held_by_owner(solver, n: int) -> None:
    owners: dict[str, int] = {}
    for path, nbytes in _arrays(solver, 2, set()):
        owner = path.split(".")[0] if "." in path else "step fields"
        owners[owner] = owners.get(owner, 0) + nbytes
    total = sum(owners.values())
    print(f"arrays held by the solver after the steps: {total / n:,.0f} B/particle")
    for owner, nbytes in sorted(owners.items(), key=lambda kv: -kv[1]):
        if nbytes / n >= 1.0:
            print(f"  {owner:28s} {nbytes / n:8,.0f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--resolution", type=float, default=18)
    ap.add_argument("--steps", type=int, default=2)
    ap.add_argument("--viscous", default="implicit", choices=["explicit", "implicit"])
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--shown-steps", type=int, default=2, help="steps whose phases are listed one by one")
    args = ap.parse_args(argv)
    import resource

    import numba

    numba.set_num_threads(args.threads)
    from isphcli.cases.builders import build
    from isphcli.config.models import CaseConfig
    from isphcli.solvers import amg_cg, multigrid
    from isphcli.step import StepSolver

    raw = yaml.safe_load((ROOT / "configs" / "sdd.yaml").read_text())
    raw["numerics"].update(resolution=args.resolution, viscous=args.viscous)
    config = CaseConfig.model_validate(raw)
    tracemalloc.start()
    solver = StepSolver(config, build(config))
    n = solver.n
    trace = PhaseTrace(n)
    trace.mark("set-up")
    trace.wrap(solver.viscous, "predict", "viscous predictor")
    trace.wrap(amg_cg.AmgCG, "amg_hierarchy", "AMG set-up (pyamg)")
    multigrid_init = multigrid.VCycle.__init__

    def vcycle_init(self, hierarchy):
        trace.mark("before flattening into the V-cycle")
        multigrid_init(self, hierarchy)
        trace.mark("flattening into the V-cycle")

    multigrid.VCycle.__init__ = vcycle_init
    shown = 0
    t = 0.0
    for step in range(args.steps):
        dt = solver.time_step()
        solver.advance(dt)
        t += dt
        trace.mark(f"rest of step {step + 1} (t = {t:.4g})")
        if step + 1 == args.shown_steps:
            shown = len(trace.rows)
    print(f"D/dx {args.resolution:g}  particles {n:,d}  steps {args.steps}  viscous {args.viscous}  "
          f"support pairs per particle {solver.pairs.pairs / n:.2f}")
    trace.report(shown or len(trace.rows))
    held_by_owner(solver, n)
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    print(f"peak resident memory: {rss / n:,.0f} B/particle ({rss / 2 ** 20:,.0f} MiB, whole process)")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    sys.exit(main())
