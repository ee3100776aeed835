"""The mutation check: deliberate faults in the solver, applied one at a time to a copy of the package, each run
against the physics tests chosen for it, the pins (tests that only fix numbers of an earlier run) left out;
prints the first test that catches each fault.

    python tests/faults/check.py [--only NAME ...] [--list] [--markdown]

A fault that no physics test catches makes the check exit 1. The faults and the tests run for each are
``FAULTS`` below; the tests are chosen by the physics the fault breaks, so that the check takes minutes, not the
whole suite for each fault. Each fault's text must occur exactly once in its file (else the check stops: the
code moved and the fault must be rewritten).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

# tests that pin numbers of an earlier run rather than checking physics: catching a fault with them alone says
# that something moved, not what
PINS = {"tests/bodies/test_sdd.py::test_wam_falls_slower_than_whm_at_a_viscosity_contrast_and_equally_without_one"}

CHANNEL = "tests/validation/test_channel_flows.py"
STATIC = "tests/validation/test_periodic_and_static.py"
OPERATORS = "tests/sph/test_operators.py"
SDD = "tests/bodies/test_sdd.py"
ROTATION = "tests/bodies/test_rotation.py"
RIGID = "tests/bodies/test_rigid_projection.py"
CREEPING = "tests/validation/test_creeping_settling.py"
CONTACT = "tests/bodies/test_contact.py"
RATE = "tests/validation/test_rotation_rate.py"
IMPLICIT = "tests/validation/test_implicit_viscosity.py"


@dataclass(frozen=True)
class Fault:
    name: str
    path: str
    old: str
    new: str
    tests: tuple[str, ...]


FAULTS = (
    Fault("penalty viscosity halved where λ_μ > 1", "isphcli/step/settings.py",
          "mu_fluid=1.0, mu_solid=num.viscosity_ratio,",
          "mu_fluid=1.0, mu_solid=(0.5 * num.viscosity_ratio if num.viscosity_ratio > 1 else 1.0),",
          (CREEPING, RATE, SDD)),
    Fault("Eq. (25) with the fluid's density for every phase", "isphcli/sph/integration.py",
          "            u[i] = us[i] - dt * gpx[i] / rho_star[i]\n            v[i] = vs[i] - dt * gpy[i] / rho_star[i]",
          "            u[i] = us[i] - dt * gpx[i]\n            v[i] = vs[i] - dt * gpy[i]",
          (SDD, CREEPING, STATIC)),
    Fault("the explicit viscous limit of Eq. (18) dropped", "isphcli/step/viscous.py",
          "        return float(F.rho.min()) * s.h * s.h * s.reynolds / mu_max",
          "        return None",
          (CHANNEL, STATIC, SDD)),
    Fault("a sign in the corrected gradient (Eq. 13)", "isphcli/sph/pairs.py",
          "c = volume[j] * (f[j] - f[i]) * dwr[k]", "c = volume[j] * (f[i] - f[j]) * dwr[k]",
          (STATIC, CHANNEL, SDD)),
    Fault("the correction tensor left out (Eq. 17)", "isphcli/sph/operators.py",
          "if tr > 0.0 and det > SINGULAR_DETERMINANT * (0.5 * tr) ** 2:", "if False:",
          (OPERATORS, STATIC, CHANNEL)),
    Fault("the rigid projection's angular part dropped (Eq. 10)", "isphcli/sph/rigid.py",
          "        W = ang / inertia if inertia > 0.0 else 0.0\n", "        W = 0.0\n",
          (RIGID, ROTATION, RATE)),
    Fault("WHM swapped for WAM (Eqs. 7, 8)", "isphcli/step/settings.py",
          "scheme=properties.WHM if num.scheme is Scheme.WHM else properties.WAM,",
          "scheme=properties.WAM if num.scheme is Scheme.WHM else properties.WHM,",
          (CREEPING, RATE, SDD)),
    Fault("the harmonic pair mean made arithmetic (Eq. 16)", "isphcli/sph/operators.py",
          "    return 2.0 * a * b / (a + b)", "    return 0.5 * (a + b)",
          (OPERATORS, CREEPING, RATE)),
    Fault("the shifting coefficient doubled (Eq. 20)", "isphcli/sph/shifting.py",
          "c = coefficient * rbar * rbar * speed_max * dt", "c = 2.0 * coefficient * rbar * rbar * speed_max * dt",
          ("tests/sph/test_shifting.py", CHANNEL, SDD)),
    Fault("a wall's no-slip extrapolation lost", "isphcli/sph/operators.py",
          "    return min(beta_max, 1.0 + dj / di)", "    return 1.0",
          (CHANNEL, RATE)),
    Fault("the bodies' particle masses off by 10 %", "isphcli/step/fields.py",
          "        self.body_mass = np.array(",
          "        self.mass[P.phase == SOLID] *= 1.1\n        self.body_mass = np.array(",
          (SDD, CREEPING)),
    Fault("the lubrication force's sign", "isphcli/sph/contact.py",
          "                impulse = -c * dt * w / (1.0 + c * dt * (wi + wj))",
          "                impulse = c * dt * w / (1.0 + c * dt * (wi + wj))",
          (CONTACT,)),
    Fault("the body-relative form's rotation term dropped", "isphcli/sph/operators.py",
          "            q = volume_j * excess * lap_k * omega_ij", "            q = 0.0",
          ("tests/sph/test_viscous_form.py", ROTATION)),
)


def _copy_tree(dest: Path) -> None:
    for name in ("isphcli", "tests", "configs", "studies", "docs", "benchmarks"):
        shutil.copytree(ROOT / name, dest / name, ignore=shutil.ignore_patterns("__pycache__", "*.nc", "out"))
    shutil.copy2(ROOT / "pyproject.toml", dest / "pyproject.toml")


def _apply(tree: Path, fault: Fault) -> None:
    path = tree / fault.path
    text = path.read_text(encoding="utf-8")
    found = text.count(fault.old)
    if found != 1:
        raise SystemExit(f"fault {fault.name!r}: its text occurs {found} times in {fault.path}; rewrite it")
    path.write_text(text.replace(fault.old, fault.new), encoding="utf-8")


def _failed(output: str) -> list[str]:
    return sorted(set(re.findall(r"^FAILED (\S+?)(?: - |$)", output, re.M))
                  | set(re.findall(r"^ERROR (\S+?)(?: - |$)", output, re.M)))


def run_fault(fault: Fault, work: Path) -> dict:
    tree = work / "tree"
    if tree.exists():
        shutil.rmtree(tree)
    _copy_tree(tree)
    _apply(tree, fault)
    # a fresh numba cache for each fault: a kernel's cache entry is keyed by its own file, not by the files of the
    # inlined pair formulas it was compiled with (sph/operators.py), so a shared cache would run an earlier fault
    cache = work / "numba-cache"
    if cache.exists():
        shutil.rmtree(cache)
    env = dict(os.environ, PYTHONPATH=str(tree), NUMBA_CACHE_DIR=str(cache))
    t0 = time.perf_counter()
    # the pins are left out and the run stops at its first failure: the test named is then the first physics
    # test, in the order of ``fault.tests``, that the fault breaks
    deselect = [arg for pin in sorted(PINS) for arg in ("--deselect", pin)]
    proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:randomly", "-p", "no:cacheprovider",
                           "-rfE", *deselect, *fault.tests], cwd=tree, env=env, capture_output=True, text=True)
    failed = _failed(proc.stdout)
    physics = [f for f in failed if f.split("[")[0] not in PINS]
    return {"fault": fault.name, "failed": failed, "physics": physics, "seconds": time.perf_counter() - t0,
            "returncode": proc.returncode}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--only", nargs="*", default=None, help="faults whose name contains one of these words")
    ap.add_argument("--list", action="store_true", help="list the faults and their tests, run nothing")
    ap.add_argument("--markdown", action="store_true", help="the result as a Markdown table")
    args = ap.parse_args(argv)
    faults = [f for f in FAULTS if not args.only or any(w.lower() in f.name.lower() for w in args.only)]
    if args.list:
        for f in faults:
            print(f"{f.name}: {f.path}; tests {', '.join(f.tests)}")
        return 0
    for f in faults:  # every fault must still apply before any is run
        text = (ROOT / f.path).read_text(encoding="utf-8")
        if text.count(f.old) != 1:
            raise SystemExit(f"fault {f.name!r}: its text occurs {text.count(f.old)} times in {f.path}")
    results = []
    with tempfile.TemporaryDirectory(prefix="isph-faults-") as tmp:
        for f in faults:
            r = run_fault(f, Path(tmp))
            results.append(r)
            verdict = "caught" if r["physics"] else "NOT CAUGHT"
            print(f"{verdict:10s} {f.name} ({r['seconds']:.0f} s): {', '.join(r['failed']) or '-'}", flush=True)
    if args.markdown:
        print("\n| fault | caught first by | time |\n|---|---|---|")
        for r in results:
            first = f"`{r['physics'][0]}`" if r["physics"] else "**none**"
            print(f"| {r['fault']} | {first} | {r['seconds']:.0f} s |")
    return 0 if all(r["physics"] for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
