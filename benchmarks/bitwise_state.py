"""The state after the first steps of the benchmark configs, for checking that a restructuring of the step
leaves results bitwise equal.

    python benchmarks/bitwise_state.py TREE --save state.npz [--steps 200]     # record a tree's states
    python benchmarks/bitwise_state.py TREE --compare state.npz [--steps 200]  # compare another tree's

Each config runs ``--steps`` steps of its own solver (``StepSolver(config, build(config))``, ``time_step`` and
``advance``) in a process of its own, single-threaded, and keeps the particles' positions, velocities and
pressure and the bodies' positions, angles and velocities. ``--compare`` prints, for each config and array, the
largest difference relative to the array's largest magnitude (0 is bitwise equal) and exits 1 above
``--tolerance`` (default 0: bitwise).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

# the benchmark configs, and the options the defaults leave out (the body-relative form, the explicit predictor
# with contact); each entry: label, config file, overrides
CASES = (
    ("sdd", "sdd.yaml", {}),
    ("sdd_body_relative_implicit", "sdd.yaml", {"numerics": {"viscous_form": "body_relative",
                                                              "viscous": "implicit", "resolution": 10}}),
    ("ddd_contact", "ddd.yaml", {}),
    ("ddd_explicit_stress", "ddd.yaml", {"numerics": {"viscous": "explicit", "viscous_form": "stress"}}),
    ("sdr", "sdr.yaml", {}),
    ("sed", "sed.yaml", {"numerics": {"resolution": 10}}),
    ("poiseuille", "poiseuille.yaml", {}),
)
PARTICLE_ARRAYS = ("x", "y", "u", "v", "p")
BODY_ARRAYS = ("ref_x", "ref_y", "theta", "u", "v", "omega")


def _merge(base: dict, extra: dict) -> dict:
    for key, value in extra.items():
        if isinstance(value, dict):
            base[key] = _merge(base.get(key) or {}, value)
        else:
            base[key] = value
    return base


def child(tree: str, config_file: str, overrides: dict, steps: int, out: str) -> None:
    import numba
    import yaml

    sys.path.insert(0, tree)
    from isphcli.cases.builders import build
    from isphcli.config.models import CaseConfig
    from isphcli.step import StepSolver

    numba.set_num_threads(1)
    raw = _merge(yaml.safe_load((Path(tree) / "configs" / config_file).read_text()), overrides)
    config = CaseConfig.model_validate(raw)
    solver = StepSolver(config, build(config))
    for _ in range(steps):
        solver.advance(solver.time_step())
    particles = getattr(solver, "particles", None) or solver.p
    state = {f"particles.{name}": getattr(particles, name) for name in PARTICLE_ARRAYS}
    state.update({f"bodies.{name}": getattr(solver.bodies, name) for name in BODY_ARRAYS})
    np.savez(out, **state)


def run_tree(tree: Path, steps: int, workdir: Path) -> dict[str, dict[str, np.ndarray]]:
    states = {}
    for label, config_file, overrides in CASES:
        out = workdir / f"{label}.npz"
        subprocess.run([sys.executable, __file__, str(tree), "--child", config_file, json.dumps(overrides),
                        "--steps", str(steps), "--child-out", str(out)], check=True)
        with np.load(out) as data:
            states[label] = {k: data[k] for k in data.files}
    return states


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("tree")
    parser.add_argument("--save")
    parser.add_argument("--compare")
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--tolerance", type=float, default=0.0)
    parser.add_argument("--child", nargs=2)
    parser.add_argument("--child-out")
    args = parser.parse_args()
    if args.child:
        child(args.tree, args.child[0], json.loads(args.child[1]), args.steps, args.child_out)
        return 0
    import tempfile

    with tempfile.TemporaryDirectory() as work:
        states = run_tree(Path(args.tree).resolve(), args.steps, Path(work))
    if args.save:
        np.savez(args.save, **{f"{label}/{k}": v for label, arrays in states.items() for k, v in arrays.items()})
        print(f"saved {len(states)} cases, {args.steps} steps each, to {args.save}")
    worst = 0.0
    if args.compare:
        with np.load(args.compare) as data:
            reference = {k: data[k] for k in data.files}
        print(f"{'case':28s} {'array':18s} {'max |new − old| / max |old|':>28s}")
        for label, arrays in states.items():
            for name, new in arrays.items():
                old = reference[f"{label}/{name}"]
                scale = float(np.max(np.abs(old))) if old.size else 0.0
                diff = float(np.max(np.abs(new - old))) if old.size else 0.0
                relative = diff / scale if scale > 0.0 else diff
                worst = max(worst, relative)
                print(f"{label:28s} {name:18s} {relative:28.3e}")
        print(f"largest relative difference {worst:.3e} (tolerance {args.tolerance:g})")
    return 1 if worst > args.tolerance else 0


if __name__ == "__main__":
    sys.exit(main())
