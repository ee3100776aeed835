"""Loading case configs, --set overrides, errors as ConfigError, resolved YAML and its hash."""

from __future__ import annotations

import pytest
import yaml

from tests.isph_testing import SMALL_CASE
from isphcli.config.errors import ConfigError
from isphcli.config.identity import config_hash, resolved_yaml
from isphcli.config.loading import load_case
from isphcli.config.overrides import apply_overrides, parse_set_options
from isphcli.config.models import CaseConfig


def test_small_case_loads_with_defaults_filled(case_file):
    config = load_case(case_file())
    assert config.numerics.viscosity_ratio == 100
    assert config.numerics.cfl == 0.125  # a default
    assert config.bodies[0].center == (2.0, 6.0)


def test_set_values_are_parsed_as_yaml():
    assert parse_set_options(["numerics.scheme=WAM", "time.end=0.05", "bodies.0.center=[4, 16]",
                              "output.particle_frames=false", "numerics.dt_max=", "title=a=b"]) == {
        "numerics.scheme": "WAM", "time.end": 0.05, "bodies.0.center": [4, 16],
        "output.particle_frames": False, "numerics.dt_max": None, "title": "a=b"}


@pytest.mark.parametrize("option", ["numerics.scheme", "=3", ""])
def test_set_without_key_and_value_is_an_error(option):
    with pytest.raises(ConfigError, match="expected KEY=VALUE"):
        parse_set_options([option])


def test_overrides_reach_nested_keys_list_items_and_missing_sections(case_file):
    config = load_case(case_file(), {"numerics.viscosity_ratio": 3, "bodies.0.center": [2, 5],
                                     "physics.gravity.1": -2, "output.path": "x.nc"})
    assert config.numerics.viscosity_ratio == 3
    assert config.bodies[0].center == (2.0, 5.0)
    assert config.physics.gravity == (0.0, -2.0)
    assert config.output.path == "x.nc"  # the file has no output section


def test_overrides_do_not_change_the_input_mapping():
    data = {"case": "sdd", "numerics": {"scheme": "WHM"}}
    apply_overrides(data, {"numerics.scheme": "WAM"})
    assert data["numerics"]["scheme"] == "WHM"


@pytest.mark.parametrize("key, suggestion", [
    ("numerics.viscosity_ratoi", "numerics.viscosity_ratio"),
    ("viscosity_ratio", "numerics.viscosity_ratio"),
    ("numerix.scheme", "numerics"),
    ("bodies.0.centre", "bodies.0.center"),
    ("time.ends", "time.end"),
])
def test_unknown_key_names_the_closest_valid_key(case_file, key, suggestion):
    with pytest.raises(ConfigError) as info:
        load_case(case_file(), {key: 1})
    assert f"did you mean '{suggestion}" in str(info.value)
    assert info.value.key.startswith(key.split(".")[0])


def test_unknown_key_without_a_close_match_lists_the_valid_keys(case_file):
    with pytest.raises(ConfigError) as info:
        load_case(case_file(), {"time.qqqqqqq": 1})
    assert "valid keys of time: end, interval" in str(info.value)


def test_error_is_one_or_two_lines_naming_file_key_and_allowed_values(case_file):
    path = case_file(SMALL_CASE.replace("scheme: WHM", "scheme: XYZ"))
    with pytest.raises(ConfigError) as info:
        load_case(path)
    error = info.value
    assert (error.file, error.key, error.line) == (str(path), "numerics.scheme", 15)
    lines = str(error).splitlines()
    assert len(lines) == 2
    assert lines[0] == f"{path}:15: numerics.scheme: 'XYZ' is not an allowed value"
    assert lines[1].strip() == "allowed values: WHM, WAM"


def test_several_problems_are_counted(case_file):
    path = case_file(SMALL_CASE.replace("scheme: WHM", "scheme: XYZ")
                     .replace("viscosity_ratio: 100", "viscosity_ratio: -1"))
    with pytest.raises(ConfigError, match="1 more problem"):
        load_case(path)


def test_bounds_are_reported(case_file):
    with pytest.raises(ConfigError, match=r"must be ≥ 0.8 and ≤ 2"):
        load_case(case_file(), {"numerics.h_ratio": 3})


def test_an_empty_section_means_its_defaults(case_file):
    config = load_case(case_file(SMALL_CASE + "output:\n"))
    assert config.output.compression is True


def test_top_level_must_be_a_mapping(case_file):
    with pytest.raises(ConfigError, match="must be a mapping"):
        load_case(case_file("- 1\n- 2\n"))


def test_resolved_yaml_round_trips_and_its_hash_is_stable(case_file):
    config = load_case(case_file())
    text = resolved_yaml(config)
    again = CaseConfig.model_validate(yaml.safe_load(text))
    assert again == config
    assert resolved_yaml(again) == text
    assert config_hash(again) == config_hash(config)
    assert len(config_hash(config)) == 64
    assert list(yaml.safe_load(text)) == list(CaseConfig.model_fields)  # the models' order, not sorted
    assert config_hash(load_case(case_file(), {"numerics.cfl": 0.25})) != config_hash(config)
