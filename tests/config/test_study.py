"""Expanding a study file into cases: the product of `vary`, then `cases`, with `set` on all."""

from __future__ import annotations

import pytest

from tests.isph_testing import SMALL_CASE
from isphcli.config.errors import ConfigError
from isphcli.config.loading import load_any
from isphcli.config.study import load_study


def write_study(study_dir, text: str, name: str = "table1.yaml"):
    path = study_dir / "studies" / name
    path.write_text(text)
    return path


TABLE1 = """\
base: ../configs/small.yaml
vary:
  numerics.scheme: [WHM]
  numerics.viscosity_ratio: [1, 3, 10, 30, 100, 300, 1000]
cases:
  - {numerics.scheme: WAM, numerics.viscosity_ratio: 100}
set:
  time.end: 0.2
sample_time: 30
"""


def test_table1_study_expands_to_eight_cases(study_dir):
    study = load_study(write_study(study_dir, TABLE1))
    ids = [c.case_id for c in study.cases]
    assert ids == [f"scheme=WHM,viscosity_ratio={r}" for r in (1, 3, 10, 30, 100, 300, 1000)] + [
        "scheme=WAM,viscosity_ratio=100"]
    assert [c.config.numerics.viscosity_ratio for c in study.cases] == [1, 3, 10, 30, 100, 300, 1000, 100]
    assert study.cases[-1].config.numerics.scheme.value == "WAM"
    assert all(c.config.time.end == 0.2 for c in study.cases)  # `set` applies to every case
    assert study.name == "table1"
    assert study.base_path == (study_dir / "configs" / "small.yaml").resolve()  # relative to the study file
    assert study.config.sample_time == 30
    assert study.varied_keys == ["numerics.scheme", "numerics.viscosity_ratio"]


def test_cartesian_product_of_two_lists(study_dir):
    study = load_study(write_study(study_dir, "base: ../configs/small.yaml\nvary:\n  numerics.cfl: [0.0625, 0.125]\n"
                                              "  numerics.resolution: [8, 16]\n"))
    assert [c.case_id for c in study.cases] == ["cfl=0.0625,resolution=8", "cfl=0.0625,resolution=16",
                                               "cfl=0.125,resolution=8", "cfl=0.125,resolution=16"]


def test_command_line_overrides_apply_last(study_dir):
    study = load_study(write_study(study_dir, TABLE1), {"time.end": 0.1})
    assert all(c.config.time.end == 0.1 for c in study.cases)


def test_a_study_without_vary_is_the_base_case(study_dir):
    study = load_study(write_study(study_dir, "base: ../configs/small.yaml\n"))
    assert [c.case_id for c in study.cases] == ["base"]


def test_case_ids_are_filesystem_safe_and_clashing_leaves_keep_their_section(study_dir):
    study = load_study(write_study(study_dir, """\
base: ../configs/small.yaml
vary:
  title: ["a b/c"]
  bodies.0.center: [[2, 5.5]]
  physics.wall_velocity_top: [0]
"""))
    (case,) = study.cases
    assert case.case_id == "title=a_b_c,center=2_5.5,wall_velocity_top=0"
    assert "/" not in case.case_id and " " not in case.case_id


def test_unknown_vary_key_names_the_study_file_and_the_closest_key(study_dir):
    path = write_study(study_dir, "base: ../configs/small.yaml\nvary:\n  numerics.viscosity_ratoi: [1, 3]\n")
    with pytest.raises(ConfigError) as info:
        load_study(path)
    text = str(info.value)
    assert str(path) in text and ":3:" in text
    assert "vary → numerics.viscosity_ratoi" in text and "did you mean 'numerics.viscosity_ratio'" in text


def test_bad_value_in_a_case_names_the_case(study_dir):
    path = write_study(study_dir, TABLE1.replace("[1, 3,", "[-1, 3,"))
    with pytest.raises(ConfigError) as info:
        load_study(path)
    assert "case scheme=WHM,viscosity_ratio=-1 → numerics.viscosity_ratio" in str(info.value)
    assert "must be > 0" in str(info.value)


def test_duplicate_case_is_an_error(study_dir):
    path = write_study(study_dir, TABLE1.replace("scheme: WAM", "scheme: WHM"))
    with pytest.raises(ConfigError, match="appears twice"):
        load_study(path)


def test_missing_base_names_the_study_file(study_dir):
    path = write_study(study_dir, "base: ../configs/nope.yaml\n")
    with pytest.raises(ConfigError) as info:
        load_study(path)
    assert str(path) in str(info.value) and "no such file" in str(info.value)


def test_invalid_base_names_the_base_file(study_dir):
    (study_dir / "configs" / "small.yaml").write_text(SMALL_CASE.replace("scheme: WHM", "scheme: XYZ"))
    with pytest.raises(ConfigError) as info:
        load_study(write_study(study_dir, TABLE1))
    assert "small.yaml:15" in str(info.value)


def test_unknown_study_key(study_dir):
    with pytest.raises(ConfigError, match="did you mean 'vary'"):
        load_study(write_study(study_dir, "base: ../configs/small.yaml\nvaryy: {}\n"))


def test_empty_value_list_is_an_error(study_dir):
    with pytest.raises(ConfigError, match="empty"):
        load_study(write_study(study_dir, "base: ../configs/small.yaml\nvary:\n  numerics.cfl: []\n"))


def test_load_any_tells_studies_from_cases(study_dir):
    assert hasattr(load_any(write_study(study_dir, TABLE1)), "cases")
    assert hasattr(load_any(study_dir / "configs" / "small.yaml"), "numerics")
