"""Fixtures shared by the frame's tests (config files, a stand-in solver), and the rule on skips.

A skipped test hides whatever it would have caught, so the run fails when any test is skipped (or
xfailed) for a reason not in ``ALLOWED_SKIPS``: a missing module, a broken install or a new ``skip``
cannot turn into a green run. To allow a skip, add its reason there with why it cannot be run instead.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from tests.isph_testing import SMALL_CASE, fake_simulation_module

# reason given to pytest.skip -> why the test cannot run there (the only skips a passing run may have)
ALLOWED_SKIPS = {
    "no directory this user cannot write in":
        "tests/test_cli.py: as root, with /sys writable, no directory refuses a file, so the unwritable-output "
        "case cannot be set up",
}

_unexplained: list[tuple[str, str]] = []


def _skip_reason(report) -> str:
    if hasattr(report, "wasxfail"):
        return f"xfail: {report.wasxfail}"
    longrepr = report.longrepr
    message = longrepr[2] if isinstance(longrepr, tuple) and len(longrepr) == 3 else str(longrepr)
    return message.removeprefix("Skipped: ")


def pytest_runtest_logreport(report):
    if report.skipped:
        reason = _skip_reason(report)
        if reason not in ALLOWED_SKIPS:
            _unexplained.append((report.nodeid, reason))


pytest_collectreport = pytest_runtest_logreport  # a module-level skip skips the whole file at collection


def pytest_sessionfinish(session, exitstatus):
    if _unexplained and exitstatus in (pytest.ExitCode.OK, pytest.ExitCode.NO_TESTS_COLLECTED):
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


def pytest_terminal_summary(terminalreporter):
    if _unexplained:
        terminalreporter.section("skips not in ALLOWED_SKIPS (tests/conftest.py): the run fails", red=True)
        for nodeid, reason in _unexplained:
            terminalreporter.line(f"{nodeid}: {reason}")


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
