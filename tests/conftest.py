"""Fixtures shared by the frame's tests (config files, a stand-in solver)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from tests.isph_testing import SMALL_CASE, fake_simulation_module


@pytest.fixture
def case_file(tmp_path):
    """Write a config text (default: SMALL_CASE) into the test's directory and return its path."""

    def write(text: str = SMALL_CASE, name: str = "case.yaml") -> Path:
        path = tmp_path / name
        path.write_text(text)
        return path

    return write


@pytest.fixture
def fake_solver(monkeypatch):
    """Install a stand-in solver for in-process CLI tests; returns a function to make and install one."""

    def install(**kw):
        module = fake_simulation_module(**kw)
        monkeypatch.setitem(sys.modules, "isphcli.simulation", module)
        return module

    return install
