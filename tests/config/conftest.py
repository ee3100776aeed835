"""Fixtures shared by the study tests (test_study.py, test_sample.py)."""

from __future__ import annotations

import pytest

from tests.isph_testing import SMALL_CASE


@pytest.fixture
def study_dir(tmp_path):
    """A directory holding configs/small.yaml and an empty studies/, for study files that name ../configs/small.yaml."""
    (tmp_path / "configs").mkdir()
    (tmp_path / "studies").mkdir()
    (tmp_path / "configs" / "small.yaml").write_text(SMALL_CASE)
    return tmp_path
