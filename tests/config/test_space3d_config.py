"""The 3-D keys of a case config (``domain.depth``, three-component ``physics.gravity``, a ``sphere`` with a 3-D
centre): the shipped ten Cate configs load, and a key of the other dimension or an option the 3-D step lacks is
refused by name with what is allowed (docs/cases.md, ten Cate)."""

from __future__ import annotations

import math

import pytest
import yaml

from isphcli.config.errors import ConfigError
from isphcli.config.loading import config_from_mapping, load_case, load_study
from isphcli.config.models import SHAPES_2D
from tests.isph_testing import REPO, SMALL_CASE

TENCATE = REPO / "configs" / "tencate_quick.yaml"


def _tencate(**overrides):
    return config_from_mapping(yaml.safe_load(TENCATE.read_text()), overrides, file="tencate.yaml")


def _small(**overrides):
    return config_from_mapping(yaml.safe_load(SMALL_CASE), overrides, file="small.yaml")


def _refused(build, **overrides) -> str:
    with pytest.raises(ConfigError) as info:
        build(**overrides)
    return str(info.value)


@pytest.mark.parametrize("name", ["tencate_e1", "tencate_e2", "tencate_e3", "tencate_e4", "tencate_quick"])
def test_the_ten_cate_configs_are_3d_with_the_paper_s_groups(name):
    from isphcli.studies.comparisons import ten_cate as tc

    config = load_case(REPO / "configs" / f"{name}.yaml")
    assert config.dimension == 3 and config.domain.depth == pytest.approx(100 / 15)
    fluid = tc.FLUIDS["E1" if name == "tencate_quick" else name[-2:].upper()]
    u = math.sqrt(9.81 * tc.SPHERE_DIAMETER)  # the configs' reference velocity √(g d)
    assert config.physics.reynolds == pytest.approx(fluid.density * u * tc.SPHERE_DIAMETER / fluid.viscosity,
                                                    rel=1e-5)
    assert config.physics.density_ratio == pytest.approx(tc.SPHERE_DENSITY / fluid.density, rel=1e-6)
    assert config.bodies[0].center[2] * tc.SPHERE_DIAMETER == pytest.approx(tc.RELEASE_CENTRE_HEIGHT)


def test_the_resolution_study_expands_to_three_3d_cases():
    study = load_study(REPO / "studies" / "tencate_resolution.yaml")
    assert [c.config.numerics.resolution for c in study.cases] == [6, 8, 10]
    assert all(c.config.dimension == 3 for c in study.cases)


def test_a_2d_case_is_unchanged_and_refuses_the_3d_keys():
    assert _small().dimension == 2
    text = _refused(_small, **{"physics.gravity": [0, 0, -1]})
    assert "physics.gravity" in text and "domain.depth" in text and "two components" in text
    text = _refused(_small, **{"bodies.0.shape": "sphere"})
    assert "bodies.0.shape" in text and all(s.value in text for s in SHAPES_2D)
    text = _refused(_small, **{"bodies.0.center": [2, 6, 1]})
    assert "bodies.0.center" in text and "domain.depth" in text
    text = _refused(_small, **{"physics.gravity": [0, 0, -1, 0]})
    assert "physics.gravity" in text and "4 components" in text


@pytest.mark.parametrize("key, value, allowed", [
    ("physics.gravity", [0, -1], "three components"),
    ("bodies.0.shape", "disc", "allowed in 3-D: sphere"),
    ("bodies.0.center", [3.3, 3.3], "three components"),
    ("domain.periodic_x", True, "allowed: false"),
    ("physics.wall_velocity_top", 1.0, "allowed: 0"),
    ("initial_flow.kind", "uniform", "allowed: rest"),
    ("bodies.0.motion", "fixed", "allowed: free"),
    ("numerics.viscous_form", "stress", "'laplacian' only"),
    ("numerics.viscous_preconditioner", "stiff_block", "'diagonal' and 'amg'"),
    ("numerics.pressure_projection", "incremental", "'total'"),
    ("numerics.divergence_relaxation", 1.0, "allowed: null"),
    ("numerics.particle_motion", "frozen", "allowed: 'moving'"),
])
def test_a_3d_case_refuses_what_it_lacks_by_name(key, value, allowed):
    text = _refused(_tencate, **{key: value})
    assert key in text and allowed in text, text


def test_a_3d_case_takes_the_contact_models_and_the_no_overlap_constraint():
    """Against the six walls (docs/space3d.md, Near contact); the lengths resolved from Δx as in 2-D."""
    from isphcli.simulation import build_setup, make_solver
    from isphcli.step.settings import CONTACT_LUBRICATION

    config = _tencate(**{"contact.model": "lubrication", "contact.no_overlap": True})
    settings = make_solver(config, build_setup(config)).settings
    assert settings.contact_model == CONTACT_LUBRICATION
    assert settings.lubrication_cutoff == config.numerics.dx == 0.25
    assert settings.no_overlap_gap == settings.lubrication_min_gap == 0.01 * 0.25
    assert _tencate(**{"contact.model": "repulsion", "contact.particle_stiffness": 1.0}).contact.wall_stiffness == 2.0


def test_the_sphere_must_clear_the_walls_and_be_resolved():
    text = _refused(_tencate, **{"bodies.0.center": [3.3, 3.3, 0.6]})
    assert "bodies.0 (sphere)" in text and "domain.height" in text and "allowed: z from" in text
    text = _refused(_tencate, **{"bodies.0.diameter": 0.5})
    assert "particles across" in text and "numerics.resolution ≥ 8" in text


def test_no_side_of_the_3d_box_must_be_a_whole_number_of_particles():
    # 2-D refuses a width that is no whole number of Δx; the 3-D lattice rounds each side (cases/space3d.py)
    config = _tencate(**{"numerics.resolution": 8})
    assert config.domain.width * 8 == pytest.approx(53.333, abs=1e-3)


def test_a_3d_case_takes_particle_frames():
    config = _tencate(**{"output.particle_frames": True, "time.frame_interval": 1.0})
    assert config.dimension == 3 and config.output.particle_frames and config.time.frame_interval == 1.0
