"""Taylor–Green decay and the hydrostatic box."""

import numpy as np
import pytest

from .runner import load, observed_order, run


def test_taylor_green_kinetic_energy_decay_rate():
    rec = run("taylor_green")
    t = np.asarray(rec.time)
    ke = np.asarray(rec.kinetic_energy)
    rate = -np.polyfit(t, np.log(ke), 1)[0]
    exact = 16 * np.pi ** 2 / 100.0
    print("Taylor-Green decay rate", rate, "exact", exact, "rel", rate / exact - 1)
    assert rate == pytest.approx(exact, rel=0.02)


def test_hydrostatic_box_reduced_gravity_is_exact():
    rec = run("hydrostatic", physics__gravity_form="reduced", time__end=0.1)
    fluid = rec.particle_phase == 0
    speed = np.hypot(rec.particle_u[-1], rec.particle_v[-1])
    assert speed.max() < 1e-12  # relative to √(gH) = 1
    y, p = rec.particle_y[-1][fluid], rec.particle_p[-1][fluid]
    slope = np.polyfit(y, p, 1)[0]
    assert slope == pytest.approx(-1.0, abs=1e-10)


def test_hydrostatic_box_full_gravity():
    rec = run("hydrostatic", physics__gravity_form="full", time__end=0.1)
    fluid = rec.particle_phase == 0
    speed = np.hypot(rec.particle_u[-1][fluid], rec.particle_v[-1][fluid])
    y, p = rec.particle_y[-1][fluid], rec.particle_p[-1][fluid]
    slope, intercept = np.polyfit(y, p, 1)
    print("full gravity: max speed", speed.max(), "dp/dy", slope)
    assert speed.max() < 1e-3
    assert slope == pytest.approx(-1.0, rel=1e-3)


def _full_gravity_pressure_error(resolution: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The hydrostatic box (configs/hydrostatic.yaml, unit box closed by walls, ρ_f = 1, g = (0, −1)) with the
    full gravity form at ``resolution`` particles across, to t = 0.1: x, y and p − ρ g (H − y) of every fluid
    particle, in units of ρ g H. The box is closed, so the pressure solve fixes p only up to a constant (its
    gauge is a zero mean); that one constant is taken out by comparing p − mean(p) with ρ g (H − y) less its
    mean over the same particles. Everything else is the solve's: with the full form the fluid's body force
    is ρ g and nothing adds the hydrostatic part back."""
    config = load("hydrostatic")
    g = -float(config.physics.gravity[1])
    height = float(config.domain.height)
    rec = run("hydrostatic", physics__gravity_form="full", numerics__resolution=resolution, time__end=0.1,
              time__frame_interval=0.1)
    fluid = rec.particle_phase == 0
    x, y, p = rec.particle_x[-1][fluid], rec.particle_y[-1][fluid], rec.particle_p[-1][fluid]
    expected = 1.0 * g * (height - y)  # ρ_f = 1
    error = ((p - p.mean()) - (expected - expected.mean())) / (1.0 * g * height)
    return x, y, error


@pytest.mark.validation  # an exact value (docs/results.md, Validation suite)
def test_hydrostatic_box_full_gravity_pressure_is_rho_g_depth_at_every_fluid_particle():
    """Full gravity form at 20 across (400 fluid particles): p against ρ g (H − y), H − y the depth below the
    lid, at every fluid particle. Measured (one thread): largest |p − ρ g (H − y)| = 1.076 % of ρ g H, at a
    corner's first particle (0.975, 0.025), the walls' first layer holding the largest errors; 0.333 % beyond
    the first layer; the same to 0.005 points from t = 0.05 to 0.5 (the box is at rest).
    Bands: 1.3 % over all fluid particles and 0.4 % beyond the first layer, the measured errors plus 0.22 and
    0.07 points (a fifth of each), room for rounding across platforms and thread counts, which move these by
    far less; a wrong gravity term moves them by tens of per cent (g doubled in the expected value: 49 %)."""
    x, y, error = _full_gravity_pressure_error(20)
    dx = 1.0 / 20
    interior = np.minimum.reduce([x, 1.0 - x, y, 1.0 - y]) > dx
    worst = int(np.argmax(np.abs(error)))
    print(f"full gravity, 20 across: largest |p - rho g h| {abs(error[worst]):.4%} of rho g H at "
          f"({x[worst]:.3f}, {y[worst]:.3f}); beyond the first layer {np.abs(error[interior]).max():.4%}")
    assert error.size == 400 and interior.sum() == 324
    assert np.abs(error).max() < 0.013
    assert np.abs(error[interior]).max() < 0.004


@pytest.mark.validation
def test_hydrostatic_box_full_gravity_pressure_error_falls_at_first_order():
    """The largest |p − ρ g (H − y)| over the fluid (as above) at 10, 20 and 40 across: measured 1.980 %, 1.076 %,
    0.548 % of ρ g H (orders 0.88, 0.97; at 80 across 0.276 %, order 0.99): first order, set by the first layer
    at the walls. Bands: an observed order above 0.75 at each halving and 0.65 % at 40 across (measured 0.548 %
    plus a fifth)."""
    resolutions = (10, 20, 40)
    errors = [float(np.abs(_full_gravity_pressure_error(n)[2]).max()) for n in resolutions]
    orders = observed_order(errors, resolutions)
    print("full gravity: largest |p - rho g h| / rho g H", errors, "orders", orders)
    assert min(orders) > 0.75
    assert errors[-1] < 0.0065
