"""The package's import graph: no cycle, and the layers in one direction (cli → studies → simulation →
step → solvers → sph), counting imports inside functions as well as those at the top of a module. Also: the
linear solvers take nothing from the configs but their enums, the benchmarks do not import from tests/, and
the command line loads the solver in one place.

``python tests/test_import_graph.py`` prints the graph.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PACKAGE = REPO / "isphcli"

# Rank of each layer: a module may import only from its own rank or below. Modules outside these layers
# (config, output, cases, record, particles, progress, analytic) are support modules: they may import
# each other and sph, never a layer above sph.
LAYERS = [("isphcli.cli", 6), ("isphcli.studies", 5), ("isphcli.simulation", 4), ("isphcli.step", 3),
          ("isphcli.solvers", 2), ("isphcli.sph", 1)]


def module_name(path: Path) -> str:
    parts = list(path.relative_to(REPO).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def imports_of(path: Path, modules: set[str]) -> set[str]:
    """Modules of the package that ``path`` imports anywhere (top level, functions, ``import_module("…")``)."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            candidates = [target] + [f"{target}.{alias.name}" for alias in node.names]
        elif isinstance(node, ast.Import):
            candidates = [alias.name for alias in node.names]
        elif (isinstance(node, ast.Call) and getattr(node.func, "attr", getattr(node.func, "id", "")) == "import_module"
              and node.args and isinstance(node.args[0], ast.Constant)):
            candidates = [node.args[0].value]
        else:
            continue
        found |= {c for c in candidates if c in modules and c != name}
    return found


def import_graph() -> dict[str, set[str]]:
    paths = sorted(PACKAGE.rglob("*.py"))
    modules = {module_name(p) for p in paths}
    # a package's __init__ is run by importing any module in it; only its own imports count as its edges
    return {module_name(p): imports_of(p, modules) for p in paths}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state:
                cycle = visit(nxt)
                if cycle:
                    return cycle
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state:
            cycle = visit(node)
            if cycle:
                return cycle
    return None


def rank(module: str) -> int | None:
    for prefix, r in LAYERS:
        if module == prefix or module.startswith(prefix + "."):
            return r
    return None


def test_the_package_has_no_import_cycle():
    assert find_cycle(import_graph()) is None, " -> ".join(find_cycle(import_graph()))


def test_imports_go_down_the_layers():
    wrong = []
    for module, targets in import_graph().items():
        r = rank(module)
        for target in targets:
            t = rank(target)
            if t is None:
                continue
            if (r is None and t > 1) or (r is not None and t > r):
                wrong.append(f"{module} -> {target}")
    assert not wrong, ("imports against the direction cli → studies → simulation → step → solvers → sph: "
                       + ", ".join(wrong))


def test_the_kernels_know_nothing_of_configs_files_or_the_command_line():
    graph = import_graph()
    outside = {f"{m} -> {t}" for m, ts in graph.items() if rank(m) == 1 for t in ts
               if rank(t) != 1 and t not in ("isphcli", "isphcli.particles")}
    assert not outside, ", ".join(sorted(outside))


def test_the_solvers_take_only_enums_from_the_configs():
    """The linear solvers are chosen by the config's enums; they read no other part of the config models (a
    solver is built from the values the factory passes it)."""
    import enum
    import importlib

    graph = import_graph()
    outside = {f"{m} -> {t}" for m, ts in graph.items() if rank(m) == 2 for t in ts
               if rank(t) not in (1, 2) and t not in ("isphcli", "isphcli.config", "isphcli.config.models")}
    assert not outside, ", ".join(sorted(outside))
    models = importlib.import_module("isphcli.config.models")
    not_enums = []
    for path in sorted((PACKAGE / "solvers").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and (node.module or "").endswith("config.models"):
                not_enums += [f"{path.name}: {a.name}" for a in node.names
                              if not (isinstance(getattr(models, a.name, None), type)
                                      and issubclass(getattr(models, a.name), enum.Enum))]
    assert not not_enums, not_enums


def test_the_import_graph_sees_imports_inside_functions():
    graph = import_graph()
    assert "isphcli.simulation" in graph["isphcli.studies.sweep"]  # imported inside run_case
    assert "isphcli.simulation" in graph["isphcli.cli"]  # importlib.import_module in load_solver


def test_benchmarks_do_not_import_from_tests():
    offenders = []
    for path in sorted((REPO / "benchmarks").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            offenders += [f"{path.name}: {n}" for n in names if n == "tests" or n.startswith("tests.")]
    assert not offenders, offenders


def test_the_command_line_loads_the_solver_in_one_place():
    tree = ast.parse((PACKAGE / "cli.py").read_text(encoding="utf-8"))
    places = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.lstrip(".") in ("simulation", "step"):
            places.append(node.lineno)
        if isinstance(node, ast.Constant) and node.value in ("isphcli.simulation", "isphcli.step"):
            places.append(node.lineno)
    assert len(places) == 1, f"the solver is loaded at lines {places} of isphcli/cli.py"
    load_solver = next((n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "load_solver"), None)
    assert load_solver is not None, "isphcli/cli.py has no load_solver()"
    assert load_solver.lineno <= places[0] <= load_solver.end_lineno


if __name__ == "__main__":
    graph = import_graph()
    for module in sorted(graph):
        print(f"{module} -> {', '.join(sorted(graph[module])) or '(nothing of the package)'}")
    cycle = find_cycle(graph)
    print("cycle: " + " -> ".join(cycle) if cycle else "no cycle", file=sys.stderr)
