"""Cost of one ISPH step on the SDD domain at D/Δx = 18 (144 × 432 fluid sites plus walls, a disc making
the viscosity field non-uniform), for each pressure solver.

    python benchmarks/step_cost.py [--steps 200] [--jacobi-steps N] [--resolution 18] [--viscous implicit]
                                   [--viscous-form laplacian] [--checkpoint RUN.ckpt.npz]
                                   [--threads N] [--clock wall|cpu] [--set KEY=VALUE ...] [--json]

Prints particles, steps, wall time per step, particle-steps per second, pair interactions per second of
the two heaviest neighbour passes (the pair-geometry pass and the cached viscous sum), the share of each
phase, numba compile time and peak memory per particle. It also times, on the same particles and in the same
process, the fused-pass bound: one plain pass over the neighbour list that evaluates the kernel and its
gradient for every listed pair and sums ψ_i and ∇ψ_i (what any SPH step needs at least once), and the
plainest pass, ψ_i alone. The step's cost in such passes ("pass equivalents") is comparable across machines
and loads where milliseconds are not.

With ``--checkpoint`` the steps are timed from a checkpoint taken mid-run (``isph run --checkpoint-every``, or
the one a stopped run leaves), on that run's own config: the cost of the steps a run takes there, with the
disc moving and the particles behind it disordered, rather than of the first steps from rest. The resolution,
viscous and form options are then the run's. ``--set`` overrides config keys (the YAML value, as ``isph run
--set``) of either; an override of ``numerics.neighbor_skin`` on a checkpoint rebuilds the list there, since the
stored one was built with the run's reach.
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
import time
from pathlib import Path

import math

import numpy as np
import yaml
from numba import njit, prange

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from isphcli.sph.kernels import quintic_dwdr, quintic_w  # noqa: E402
from isphcli.sph.neighbors import minimum_image  # noqa: E402


@njit(cache=True, parallel=True)
def fused_pass(x, y, box, start, index, h, psi, gx, gy):
    """The reference pass: for each particle, over its listed neighbours, r, W(r) and W'(r), summed into ψ_i
    and ∇ψ_i (no pair cache, no branch on the support beyond the kernel's own)."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        s = 0.0
        sx = 0.0
        sy = 0.0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx = minimum_image(x[i] - x[j], len_x, per_x)
            dy = minimum_image(y[i] - y[j], len_y, per_y)
            r = math.sqrt(dx * dx + dy * dy)
            s += quintic_w(r, h)
            if r > 0.0:
                f = quintic_dwdr(r, h) / r
                sx += f * dx
                sy += f * dy
        psi[i] = s
        gx[i] = sx
        gy[i] = sy


@njit(cache=True, parallel=True)
def density_pass(x, y, box, start, index, h, psi):
    """The plainest pass: ψ_i = Σ_j W(r_ij) over the listed neighbours."""
    lo_x, lo_y, len_x, len_y, per_x, per_y = box
    for i in prange(x.shape[0]):
        s = 0.0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx = minimum_image(x[i] - x[j], len_x, per_x)
            dy = minimum_image(y[i] - y[j], len_y, per_y)
            s += quintic_w(math.sqrt(dx * dx + dy * dy), h)
        psi[i] = s


# the clock of every timing here: the wall clock, or with --clock cpu the process's CPU time, which other jobs'
# time slices do not inflate (one thread only, where CPU time is the step's own)
CLOCK = time.perf_counter


def seconds_per_call(fn, reps=20) -> float:
    """Mean time of ``fn()`` over ``reps`` calls after one untimed call."""
    fn()
    t1 = CLOCK()
    for _ in range(reps):
        fn()
    return (CLOCK() - t1) / reps


def _peak_rss_bytes() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def measure(solver_name: str, steps: int, resolution: float, viscous: str, threads: int | None,
            warm_steps: int = 3, viscous_form: str = "stress", checkpoint: Path | None = None,
            overrides: dict | None = None) -> dict:
    import numba

    from isphcli.cases.builders import build
    from isphcli.config.models import CaseConfig
    from isphcli.config.validation import config_from_mapping
    from isphcli.output import checkpoint as ckpt
    from isphcli.sph import pairs as pv
    from isphcli.step import StepSolver

    if threads:
        numba.set_num_threads(threads)
    state = None
    if checkpoint is not None:
        state = ckpt.load_checkpoint(checkpoint)
        stored = ckpt.config_of(state)
        config = config_from_mapping(yaml.safe_load(state.config_yaml),
                                     {"numerics.pressure_solver": solver_name, **(overrides or {})}, file=checkpoint)
    else:
        raw = yaml.safe_load((ROOT / "configs" / "sdd.yaml").read_text())
        raw["numerics"].update(resolution=resolution, pressure_solver=solver_name, viscous=viscous,
                               viscous_form=viscous_form, pressure_max_iterations=200000)
        config = config_from_mapping(raw, overrides or {}, file="configs/sdd.yaml") if overrides else \
            CaseConfig.model_validate(raw)
    rss_before = _peak_rss_bytes()
    setup = build(config)
    solver = StepSolver(config, setup)
    if state is not None:
        ckpt.restore_solver(solver, state)
        if config.numerics.neighbor_skin != stored.numerics.neighbor_skin:
            # the stored cell table is sized by the run's reach
            solver.nl.cell_start = np.zeros(solver.nl.nx * solver.nl.ny + 1, np.int64)
            solver.nl.build(solver.particles.x, solver.particles.y)
    n = solver.n

    solver.timer.clock = CLOCK
    t0 = CLOCK()
    solver.advance(solver.time_step())  # compiles (or loads from the cache) every kernel
    first = CLOCK() - t0
    for _ in range(max(0, warm_steps - 1)):  # the disc starts moving, the solvers' warm starts settle
        solver.advance(solver.time_step())
    solver.timer.totals.clear()
    builds_before = solver.nl.builds
    iterations = []
    t0 = CLOCK()
    for _ in range(steps):
        solver.advance(solver.time_step())
        iterations.append(solver.projection.iterations)
    wall = CLOCK() - t0
    per_step = wall / steps
    builds_timed = solver.nl.builds - builds_before
    B = solver.bodies
    body_state = {"x": B.ref_x.tolist(), "y": B.ref_y.tolist(), "u": B.u.tolist(), "v": B.v.tolist(),
                  "omega": B.omega.tolist()}
    compile_s = max(0.0, first - per_step)

    # the two heaviest neighbour passes of the step: the pair-geometry pass (kernel gradient and Laplacian
    # factor of every listed pair, Eq. 15) and the viscous sum over the cached pairs (Eq. 14)
    P, F, V, R, settings = solver.particles, solver.fields, solver.viscous, solver.roles, solver.settings
    C = solver.pairs
    s, ix = solver.nl.start, solver.nl.index

    def geometry_pass():
        C.fill(P.x, P.y, solver.box, s, ix, settings.h, F.colour, F.psi, F.chat)

    def viscous_pass():
        pv.viscous_force(P.x, P.y, solver.box, C.first, C.count, C.neighbour, C.dwr, settings.eta2, F.vol, F.a_tr,
                         F.mu, settings.mu_base, settings.viscous_form, V.band_omega, R.body_of, P.u, P.v,
                         R.wall_axis, R.wall_plane, settings.beta_max, V.visc_x, V.visc_y)

    work = (np.zeros(n), np.zeros(n), np.zeros(n))

    def reference_pass():
        fused_pass(P.x, P.y, solver.box, s, ix, settings.h, *work)

    pass_s = seconds_per_call(reference_pass, reps=50)
    density_s = seconds_per_call(lambda: density_pass(P.x, P.y, solver.box, s, ix, settings.h, work[0]), reps=50)
    geometry_s = seconds_per_call(geometry_pass)
    viscous_s = seconds_per_call(viscous_pass)
    listed_pairs = solver.nl.pairs
    support_pairs = C.pairs

    totals = dict(solver.timer.totals)
    total = sum(totals.values())
    return {
        "solver": solver_name,
        "viscous": config.numerics.viscous.value,
        "viscous_form": config.numerics.viscous_form.value,
        "from": (f"checkpoint {checkpoint} (t = {state.loop.t:g}, step {state.loop.step})" if state is not None
                 else "rest"),
        "threads": numba.get_num_threads(),
        "clock": "cpu" if CLOCK is time.process_time else "wall",
        "particles": n,
        "pairs": listed_pairs,
        "support_pairs": support_pairs,
        "steps": steps,
        "wall_time_s": wall,
        "ms_per_step": 1e3 * per_step,
        "particle_steps_per_s": n / per_step,
        "pair_interactions_per_s": support_pairs / viscous_s,
        "geometry_pairs_per_s": listed_pairs / geometry_s,
        "pressure_iterations_mean": float(np.mean(iterations)),
        "pressure_preconditioner_setups": solver.projection.solver.setups,
        "neighbour_builds": builds_timed,
        "neighbour_builds_per_step": builds_timed / steps,
        "neighbour_skin_h": config.numerics.neighbor_skin,
        "body_state": body_state,
        "compile_time_s": compile_s,
        "fused_pass_ms": 1e3 * pass_s,
        "pass_equivalents": per_step / pass_s,
        "density_pass_ms": 1e3 * density_s,
        "density_pass_equivalents": per_step / density_s,
        "phases": {k: v / total for k, v in sorted(totals.items(), key=lambda kv: -kv[1])},
        "peak_rss_bytes": _peak_rss_bytes(),
        "peak_rss_bytes_per_particle": (_peak_rss_bytes() - rss_before) / n,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=200, help="timed steps with the Krylov solver")
    ap.add_argument("--jacobi-steps", type=int, default=None,
                    help="timed steps with the paper's Jacobi pressure iteration (0 skips it; default 10 with the "
                         "explicit predictor, 0 with the implicit one, whose longer step Jacobi does not converge "
                         "within its cap at D/Δx = 18)")
    ap.add_argument("--resolution", type=float, default=18.0, help="particles per disc diameter")
    ap.add_argument("--viscous", default="explicit", choices=["explicit", "implicit"])
    ap.add_argument("--viscous-form", default="stress", choices=["stress", "laplacian", "body_relative"],
                    help="form of the viscous term (numerics.viscous_form)")
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--warm-steps", type=int, default=3, help="untimed steps first (compile, the disc starting)")
    ap.add_argument("--checkpoint", type=Path, default=None,
                    help="time the steps from this checkpoint of a run, on the run's config")
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                    help="override a config key (repeatable), e.g. --set numerics.neighbor_skin=0.5")
    ap.add_argument("--json", action="store_true", help="one JSON object per solver")
    ap.add_argument("--clock", choices=["wall", "cpu"], default="wall",
                    help="time with the wall clock or the process's CPU time (needs --threads 1)")
    args = ap.parse_args(argv)
    if args.clock == "cpu":
        if args.threads != 1:
            ap.error("--clock cpu needs --threads 1: with more threads the CPU time is theirs summed")
        global CLOCK
        CLOCK = time.process_time
    from isphcli.config.overrides import parse_set_options

    overrides = parse_set_options(args.overrides)
    if args.jacobi_steps is None:  # a run's checkpoint is timed with the run's own solvers
        args.jacobi_steps = 10 if args.viscous == "explicit" and args.checkpoint is None else 0
    runs = [("amg_cg", args.steps)]
    if args.jacobi_steps > 0:
        runs.append(("jacobi", args.jacobi_steps))
    for name, steps in runs:
        r = measure(name, steps, args.resolution, args.viscous, args.threads, args.warm_steps, args.viscous_form,
                    args.checkpoint, overrides)
        if args.json:
            print(json.dumps(r))
            continue
        print(f"pressure solver {r['solver']} (viscous {r['viscous']}, {r['viscous_form']} form, "
              f"{r['threads']} threads, {r['clock']} clock, from {r['from']})")
        print(f"  particles                {r['particles']:>12,d}")
        print(f"  neighbour pairs          {r['pairs']:>12,d}  (listed, skin included)")
        print(f"  pairs in support         {r['support_pairs']:>12,d}  (cached)")
        print(f"  steps                    {r['steps']:>12d}")
        print(f"  wall time                {r['wall_time_s']:>12.2f} s")
        print(f"  per step                 {r['ms_per_step']:>12.1f} ms")
        print(f"  particle-steps / s       {r['particle_steps_per_s']:>12.3e}")
        print(f"  pair interactions / s    {r['pair_interactions_per_s']:>12.3e}  (cached viscous pass)")
        print(f"  pair geometry / s        {r['geometry_pairs_per_s']:>12.3e}  (listed pairs, kernel evaluated)")
        print(f"  pressure iterations      {r['pressure_iterations_mean']:>12.1f}  (mean per step)")
        print(f"  AMG set-ups              {r['pressure_preconditioner_setups']:>12d}")
        print(f"  neighbour builds         {r['neighbour_builds']:>12d}  "
              f"({r['neighbour_builds_per_step']:.2f} per timed step, skin {r['neighbour_skin_h']:g} h)")
        print(f"  fused pass               {r['fused_pass_ms']:>12.2f} ms  (the reference pass, same particles)")
        print(f"  step / fused pass        {r['pass_equivalents']:>12.1f}")
        print(f"  density pass             {r['density_pass_ms']:>12.2f} ms  (ψ alone, same pairs)")
        print(f"  step / density pass      {r['density_pass_equivalents']:>12.1f}")
        print(f"  numba compile / load     {r['compile_time_s']:>12.2f} s")
        print(f"  peak RSS / particle      {r['peak_rss_bytes_per_particle']:>12.0f} B  "
              f"(peak RSS {r['peak_rss_bytes'] / 2**20:.0f} MiB)")
        print("  phase shares:")
        for k, v in r["phases"].items():
            print(f"    {k:<22s} {100 * v:6.1f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
