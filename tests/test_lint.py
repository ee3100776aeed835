"""The linter: ``ruff check`` over the package, the tests and the benchmarks finds nothing, with the rules and the
120-character line limit of ``[tool.ruff]`` in pyproject.toml. Run it alone with ``ruff check isphcli tests
benchmarks``; ruff comes with ``pip install -e '.[test]'``.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
LINTED = ["isphcli", "tests", "benchmarks"]


def test_ruff_finds_nothing():
    command = [sys.executable, "-m", "ruff", "check", "--config", str(REPO / "pyproject.toml"), "--no-cache",
               *LINTED]
    result = subprocess.run(command, cwd=REPO, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, (f"{' '.join(command[2:])} (exit {result.returncode}):\n"
                                    f"{result.stdout}{result.stderr}")
