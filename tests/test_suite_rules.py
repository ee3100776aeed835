"""Rules of the suite itself: no test is skipped because the project or a declared dependency fails to
import, and no test waits on the clock (``time.sleep``) for a process to reach a point (docs/changelog.md).

The skip rule at run time is in tests/conftest.py (``ALLOWED_SKIPS``); this one reads the source, so that a
guarded import is caught even where the import succeeds.
"""

from __future__ import annotations

import ast
import re
import tomllib
from pathlib import Path

TESTS = Path(__file__).resolve().parent
REPO = TESTS.parent

# distribution name -> the module it installs, where they differ
_MODULE_OF = {"pyyaml": "yaml", "netcdf4": "netCDF4", "salib": "SALib", "dask[distributed]": "dask"}


def declared_modules() -> set[str]:
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    names = list(project["dependencies"]) + [d for ds in project.get("optional-dependencies", {}).values()
                                             for d in ds]
    modules = {"isphcli"}
    for spec in names:
        name = re.split(r"[<>=!~ ;]", spec, maxsplit=1)[0].lower()
        modules.add(_MODULE_OF.get(name, name))
        if "[distributed]" in name:
            modules.add("distributed")
    return modules


def _calls(tree, attribute: str):
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            f = node.func
            if ((isinstance(f, ast.Attribute) and f.attr == attribute)
                    or (isinstance(f, ast.Name) and f.id == attribute)):
                yield node


def _test_sources():
    for path in sorted(TESTS.rglob("*.py")):
        yield path, ast.parse(path.read_text(), filename=str(path))


def test_the_declared_modules_are_read_from_pyproject():
    assert {"isphcli", "numba", "netCDF4", "yaml", "distributed", "SALib", "pytest"} <= declared_modules()


def test_no_test_skips_when_the_project_or_a_declared_dependency_fails_to_import():
    declared = declared_modules()
    guarded = []
    for path, tree in _test_sources():
        for call in _calls(tree, "importorskip"):
            arg = call.args[0] if call.args else None
            name = arg.value if isinstance(arg, ast.Constant) and isinstance(arg.value, str) else "?"
            if name == "?" or name.split(".")[0] in declared:
                guarded.append(f"{path.relative_to(REPO)}:{call.lineno}: importorskip({name!r})")
    assert not guarded, "import these normally (a failed import must fail):\n" + "\n".join(guarded)


def test_no_test_sleeps():
    sleeping = [f"{path.relative_to(REPO)}:{call.lineno}" for path, tree in _test_sources()
                for call in _calls(tree, "sleep")]
    assert not sleeping, "wait on an event, a hook or a step count instead:\n" + "\n".join(sleeping)
