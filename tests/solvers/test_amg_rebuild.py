"""When the AMG-preconditioned conjugate gradients rebuild their kept hierarchy (isphcli/solvers/amg_cg.py,
``AmgCG._count_iterations``): kept while the iterations stay at the fewest since the set-up, rebuilt once the
iterations above that fewest add up to ``rebuild_excess``, and the same solutions as a fresh hierarchy at every
solve to the solve's tolerance."""

import numpy as np

from isphcli.solvers.amg_cg import AmgCG

from .matrices import viscous_like_matrix

TOL = 1e-8


def _solve(solver, A, b):
    x = np.zeros_like(b)
    stats = solver.solve(A, (b,), (x,))
    assert stats.residual <= TOL
    return x, stats.iterations


def test_the_hierarchy_is_kept_while_the_iterations_stay_at_the_fewest():
    A, _ = viscous_like_matrix(30, 100.0)
    rng = np.random.default_rng(11)
    solver = AmgCG("test", TOL, 500, singular=False, rebuild_excess=5)
    counts = [_solve(solver, A, rng.standard_normal(A.shape[0]))[1] for _ in range(6)]
    # the same matrix: each solve takes about as many iterations as the first, so the excess stays below 5
    assert sum(c - min(counts) for c in counts) < 5
    assert solver.setups == 1


def test_the_hierarchy_is_rebuilt_once_the_excess_iterations_add_up():
    """A hierarchy built for a nearly uniform viscosity preconditions the high-contrast matrix badly: the excess
    over the first solve's count grows by tens of iterations per solve, and the hierarchy is rebuilt (for the
    matrix of that solve) as soon as the sum reaches ``rebuild_excess``, after which the count drops back."""
    mild, _ = viscous_like_matrix(30, 1.0, mass=0.01)
    stiff, _ = viscous_like_matrix(30, 10.0, mass=0.01)
    rng = np.random.default_rng(12)
    solver = AmgCG("test", TOL, 500, singular=False, rebuild_excess=60)
    _, first = _solve(solver, mild, rng.standard_normal(mild.shape[0]))
    counts = []
    while solver._cycle is not None and len(counts) < 20:
        counts.append(_solve(solver, stiff, rng.standard_normal(stiff.shape[0]))[1])
    assert solver.setups == 1 and solver._cycle is None  # dropped after the solve that reached the excess
    assert solver.full_matrix_fallbacks == 0
    assert len(counts) > 1  # the excess adds up over several solves
    assert sum(c - first for c in counts) >= 60 and sum(c - first for c in counts[:-1]) < 60
    _, rebuilt = _solve(solver, stiff, rng.standard_normal(stiff.shape[0]))
    assert solver.setups == 2 and rebuilt < counts[-1]


def test_zero_excess_rebuilds_at_every_solve():
    A, _ = viscous_like_matrix(20, 10.0)
    rng = np.random.default_rng(13)
    solver = AmgCG("test", TOL, 500, singular=False, rebuild_excess=0)
    for _ in range(3):
        _solve(solver, A, rng.standard_normal(A.shape[0]))
    assert solver.setups == 3


def test_a_kept_hierarchy_solves_to_the_tolerance_of_a_fresh_one():
    """Over a sequence of changing matrices (the viscosity contrast growing), the kept hierarchy's solutions
    equal those of a hierarchy rebuilt for every solve to within what the tolerance on the relative residual
    allows, and the kept one needs fewer set-ups."""
    rng = np.random.default_rng(14)
    kept = AmgCG("test", TOL, 500, singular=False, rebuild_excess=30)
    fresh = AmgCG("test", TOL, 500, singular=False, rebuild_excess=0)
    for stiffness in (1.0, 2.0, 4.0, 8.0, 16.0, 32.0):
        A, _ = viscous_like_matrix(24, stiffness, mass=0.1)
        b = rng.standard_normal(A.shape[0])
        x_kept, _ = _solve(kept, A, b)
        x_fresh, _ = _solve(fresh, A, b)
        # both residuals are below TOL ‖b‖: the solutions differ by at most ‖A⁻¹‖ 2 TOL ‖b‖
        bound = 2 * TOL * np.linalg.norm(b) / 0.1
        assert np.linalg.norm(x_kept - x_fresh) <= bound
    assert fresh.setups == 6 and kept.setups < 6


def test_the_rule_s_counters_survive_a_checkpoint():
    A, _ = viscous_like_matrix(20, 10.0)
    rng = np.random.default_rng(15)
    solver = AmgCG("test", TOL, 500, singular=False, rebuild_excess=1000)
    for _ in range(3):
        _solve(solver, A, rng.standard_normal(A.shape[0]))
    solver._excess_since_setup = 7  # as after solves above the fewest
    scalars, arrays = solver.checkpoint_state()
    restored = AmgCG("test", TOL, 500, singular=False, rebuild_excess=1000)
    restored.restore_checkpoint_state(scalars, arrays)
    assert restored._fewest_since_setup == solver._fewest_since_setup
    assert restored._excess_since_setup == 7 and restored.setups == solver.setups
    b = rng.standard_normal(A.shape[0])
    x_a, its_a = _solve(solver, A, b)
    x_b, its_b = _solve(restored, A, b)
    assert its_a == its_b and np.array_equal(x_a, x_b) and restored.setups == solver.setups
